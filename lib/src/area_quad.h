#pragma once
// The area filter's exact box integral: the source, read as constant over each texel, integrated
// over a destination texel's footprint taken as the quadrilateral of its four corners' source
// positions. By Green's theorem the integral over a quad is a sum over its edges of ∫ F dy, where
// F(x, y) = ∫₀ˣ f(t, y) dt is a row's running sum (exact for a piecewise-constant f, and linear in
// x inside a texel): per edge, one term per texel the edge passes through, however many texels
// the quad covers. Neighbouring footprints share their corners, so the quads tile the source:
// every source texel's flux goes to the destination texels once, in parts that add up to one
// (a lone bright texel keeps its flux).
#include <cstdint>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/projection.h"

namespace sphmap::area {

/// The source texels' solid angles, fast for the common layouts: a latlong's per row, a cube's
/// per face position (all faces alike), the sphere map's uniform density inside the disc; the
/// layout's texelSolidAngle elsewhere (the angular map: a table made once). Texels that hold no
/// sample (texelValid false) have 0.
class SourceOmega {
public:
    SourceOmega(const Projection& p, int threads);
    double at(int x, int y) const {
        switch (kind_) {
        case Kind::Rows: return rows_[size_t(y)];
        case Kind::Face:
            return valid(x, y) ? face_[size_t(y % n_) * size_t(n_) + size_t(x % n_)] : 0.0;
        case Kind::Disc: return discAt(x, y);
        default: return table_[size_t(y) * size_t(w_) + size_t(x)];
        }
    }

    /// at(x, y) for the n texels x0 ≤ x < x0 + n of row y (inside the image).
    void row(int y, int x0, int n, double* out) const;

private:
    enum class Kind { Rows, Face, Disc, Table };
    bool valid(int x, int y) const { return p_.texelValid(x, y); }
    double discAt(int x, int y) const;
    const Projection& p_;
    Kind kind_;
    int w_, h_, n_ = 0;
    double uniform_ = 0;
    std::vector<double> rows_, face_, table_;
};

/// Running sums F per row over a window [x0, x0 + w) × [y0, y0 + h) of source pixels, for each
/// channel and for the solid angle: P[(r·(w+1) + k)·S + c] = Σ_{i<k} value_c · Ω at (x0 + i,
/// y0 + r), with S = channels + 1 and c = channels the solid angle itself. x may run past the
/// image's sides where the source wraps (a latlong: x taken modulo the width).
struct QuadTable {
    int x0 = 0, y0 = 0, w = 0, h = 0, S = 0;
    std::vector<double> P;
    // The smallest and largest value per channel in the window (texels without a sample
    // included, which only widens them): a quad's mean lies between them
    // (its weights are positive), which clamps the rounding of differences of running sums (a
    // texel of 1e30 to the left of a black quad in the same row leaves ~1e-16 of it there, of
    // either sign).
    float lo[4] = {0, 0, 0, 0}, hi[4] = {0, 0, 0, 0};
    std::vector<double> omega;  // scratch: one row's solid angles
};

/// Fills t over the window [x0, x1) × [y0, y1) (rows clamped to the image; columns wrapped when
/// wrapX, else clamped).
void buildTable(QuadTable& t, const Image& src, const SourceOmega& omega, int x0, int x1, int y0, int y1, bool wrapX);

/// The quad's integral per channel and of the solid angle (out[0..S)), signed by its orientation
/// (the ratio out[c] / out[S−1] is the footprint's mean). Corners in order 00, 10, 11, 01, in
/// source pixels, inside t's window.
void quadIntegral(const QuadTable& t, const double qx[4], const double qy[4], double* out);

/// One edge's ∫ F dy from a to b, added to acc[0..S).
void edgeIntegral(const QuadTable& t, double xa, double ya, double xb, double yb, double* acc);

/// A destination texel's footprint, as four corner positions and the centre's, in the source's
/// pixels (a latlong's seam already unwrapped): is the quad a fair stand-in for the footprint?
/// Convex with one orientation; at least 3 source texels of area and 1 across (below that the
/// box over constant texels is a poor estimate, and the caller's interpolated sub-samples
/// serve better); no side longer than maxExtent; and the centre's true position near the
/// corners' mean (where the map bends across the texel, near a latlong's pole, the straight sides
/// would misplace its edges). Returns the signed area (0: not fair).
/// Why a quad is or is not fair: Small (under 3 source texels), Thin (under 1 across), Bent
/// (large and wide enough, but not convex, longer than maxExtent, or bent across), Fair.
enum class QuadVerdict { Small, Thin, Bent, Fair };
double fairQuadArea(const double qx[4], const double qy[4], double cx, double cy, double maxExtent,
                    QuadVerdict* verdict = nullptr);

/// The cube layouts (strip, crosses, six faces): several charts of n × n texels.
inline bool isCubeLayout(Layout l) {
    return l == Layout::CubeStrip || l == Layout::CrossH || l == Layout::CrossV || l == Layout::CubeFaces;
}

/// Unwraps a latlong's x positions so that all lie within half a width of ref.
inline double unwrapNear(double x, double ref, double width) {
    if (width <= 0) return x;
    while (x - ref > 0.5 * width) x -= width;
    while (ref - x > 0.5 * width) x += width;
    return x;
}

} // namespace sphmap::area
