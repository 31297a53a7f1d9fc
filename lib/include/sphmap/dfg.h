#pragma once
// The split-sum DFG table (Karis 2013) for GGX with Smith height-correlated visibility, in the
// form Filament defines it (docs/engine.md, "DFG table").
//
// For a view at n·v = μ and perceptual roughness r (GGX α = r², as Filament's cmgen):
//   x = ∫ D·V·(1 − Fc)·(n·l) dω_l,   y = ∫ D·V·Fc·(n·l) dω_l,   Fc = (1 − v·h)⁵,
// D the GGX distribution α²/(π((n·h)²(α² − 1) + 1)²), V = G₂/(4(n·v)(n·l)) with G₂ Smith's
// height-correlated masking–shadowing (Heitz 2014). The specular of an IBL texel is then
// prefiltered·(f0·x + f90·y). The multiscatter form stores (∫ D·V·Fc·(n·l), ∫ D·V·(n·l)), for
// mix(x, y, f0) and the energy compensation 1 + f0·(1/y − 1).
#include <glm/glm.hpp>

#include "sphmap/image.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphmap {

/// The two integrals at one (n·v, perceptual roughness), both in [0, 1] (n·v is clamped to
/// [1e-4, 1], roughness to [0, 1]). A deterministic quadrature over the half vector: composite
/// Gauss–Legendre over its polar angle θh on cells that grow geometrically from α/4 (so D's
/// peak and its tail both are resolved), Gauss–Legendre over the azimuths where n·l > 0 (that
/// range found in closed form, so the integrand is smooth on it).
struct DfgQuadrature {
    int cellsU = 2;       ///< cells of the half vector's polar angle per doubling of it
    int pointsU = 4;      ///< Gauss–Legendre points per cell
    int pointsPhi = 16;   ///< Gauss–Legendre points over the visible azimuths
};
glm::dvec2 dfgIntegral(double nDotV, double perceptualRoughness, bool multiscatter = false,
                       const DfgQuadrature& rule = {});

/// The table: size × size texels, RGB (B = 0). Column x holds n·v = (x + 0.5)/size; row y (row 0
/// at the top of the image) holds perceptual roughness 1 − (y + 0.5)/size, so roughness grows
/// upward and the image, uploaded bottom row first as GL does, is sampled at
/// (n·v, perceptual roughness) on texel centres.
/// size 1 to 1024 (128 takes about 1.7 s of CPU; the time grows with size²). Progress goes to
/// the reporter ("dfg").
Result<Image> dfgTable(int size, bool multiscatter = false, int threads = 0, const Reporter& reporter = {});

} // namespace sphmap
