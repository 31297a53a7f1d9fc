#pragma once
// Error between two maps, integrated over the sphere with solid-angle weights.
#include <string>

#include "sphmap/image.h"
#include "sphmap/projection.h"

namespace sphmap {

/// Error figures over one region of the sphere.
struct RegionError {
    double solidAngle = 0;    ///< sr covered by the compared texels
    double relRmse = 0;       ///< sqrt(∫|a−b|² dω / ∫|b|² dω), over colour channels
    double fluxA = 0, fluxB = 0;
    double fluxError = 0;     ///< (∫a − ∫b) / ∫b
    double maxAbs = 0;        ///< max |a − b| over texels and channels
    double p99Abs = 0;        ///< 99th percentile of the per-texel max |a − b|
    double psnr = 0;          ///< dB, after the fixed tonemap x/(1+x) then sRGB-like 1/2.2
    size_t texels = 0;
};

/// Whose texels the figures were integrated over.
enum class CompareGrid {
    TexelByTexel,   ///< same layout and size: texel against texel, no resampling
    OnA,            ///< b sampled at the texel centres of a (a is the finer map)
    OnB,            ///< a sampled at the texel centres of b (b is the finer map, or as fine)
    CommonLatLong,  ///< both sampled on a latlong grid of CompareOptions::gridHeight
};

struct CompareResult {
    RegionError all;          ///< the whole sphere
    RegionError front;        ///< the +z hemisphere
    RegionError rim;          ///< more than 150° from +z
    CompareGrid grid = CompareGrid::TexelByTexel;
    int gridWidth = 0, gridHeight = 0;  ///< size of the grid integrated over
};

/// "texel by texel", "on a's grid", "on b's grid", "common latlong grid".
const char* compareGridName(CompareGrid grid);

struct CompareOptions {
    /// 0 (default): texel by texel when both maps have one layout and size, else the coarser map
    /// is sampled (bilinear, seam-aware) at the texel centres of the finer one and the finer
    /// one's texel solid angles weigh them. > 0: both are sampled on a latlong grid 2h × h.
    int gridHeight = 0;
    int threads = 0;
    /// Texels where either map has alpha < 0.5 are left out (blind cone, outside the ball).
    bool useAlpha = true;
};

/// Compares map `a` against reference `b` on the grid CompareOptions::gridHeight chooses,
/// weighted by that grid's texel solid angles; the result says which grid it used.
CompareResult compareMaps(const Image& a, const Projection& projA, const Image& b,
                          const Projection& projB, const CompareOptions& options = {});

/// Compares two images of the same layout and size texel by texel, weighted by `proj`'s texel
/// solid angles (the tests' exact comparison, without resampling). Images of another size than
/// `proj` give relRmse = 1e300.
CompareResult compareSameLayout(const Image& a, const Image& b, const Projection& proj);

} // namespace sphmap
