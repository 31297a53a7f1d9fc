#pragma once
// Point reads of a map at a pixel position, one edge and seam rule for every filter: a texel off
// its chart (a cube face's edge, a latlong's seam or pole, a disc's rim) is read where the
// projection puts it (Projection::resolveTexel). Used by resample (every filter), blur (the
// working map back to the output) and the public sampleAt.
#include "sphere_math.h"
#include "sphmap/image.h"
#include "sphmap/projection.h"

namespace sphmap {

/// Texel (x, y) of `src`, or the texel the projection resolves it to when it leaves `chart`.
inline const float* fetchTexel(const Image& src, const Projection& proj, const Chart& chart, int x, int y) {
    if (chart.contains(x, y) && proj.texelValid(x, y)) return src.at(x, y);
    const glm::ivec2 t = proj.resolveTexel(x, y, chart);
    return src.at(t.x, t.y);
}

/// Catmull–Rom (Keys, a = −0.5) weights for offsets −1, 0, 1, 2 at fraction t.
inline void cubicWeights(double t, double w[4]) {
    const double t2 = t * t, t3 = t2 * t;
    w[0] = -0.5 * t3 + t2 - 0.5 * t;
    w[1] = 1.5 * t3 - 2.5 * t2 + 1.0;
    w[2] = -1.5 * t3 + 2.0 * t2 + 0.5 * t;
    w[3] = 0.5 * t3 - 0.5 * t2;
}

/// The texel under pixel position p (texel centres at half-integers); out gets src.channels values.
void sampleNearest(const Image& src, const Projection& proj, const Vec2& p, float* out);
/// Bilinear between the four texel centres around p.
void sampleBilinear(const Image& src, const Projection& proj, const Vec2& p, float* out);
/// Catmull–Rom over the 4×4 texels around p. Its undershoot never goes below the smallest of the
/// 16 taps where it goes below 0 (non-negative data stays non-negative); true when that clamp
/// acted. Finite taps give finite values.
bool sampleBicubic(const Image& src, const Projection& proj, const Vec2& p, float* out);

} // namespace sphmap
