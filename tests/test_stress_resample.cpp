// The area filter keeps a lone source texel's flux (issue 6): one texel of 1e30 on a black map at
// many places (the latlong's poles and seam, cube edges and corners, the sphere map's rim). The source texel is smaller
// than an output texel except into the cube of 96² faces (0.0245 rad against at most 0.016),
// kept because the issue measured it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sphmap/resample.h"

using namespace sphmap;

namespace {

struct Pair {
    Layout from;
    int fromN;
    Layout to;
    int toN;
    double bound;  // worst |flux out / flux in − 1| allowed over the positions
};

double flux(const Image& img, const Projection& p) {
    double f = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) f += double(img.at(x, y)[0]) * p.texelSolidAngle(x, y);
    return f;
}

// A map that is black but for texel q (1e30) through the area filter: flux out / flux in. Every
// output value must be finite and non-negative (a fatal failure otherwise).
double loneFluxRatio(const Projection& src, const Projection& dst, glm::ivec2 q) {
    Image img(src.width(), src.height(), 3, 0.0f);
    for (int c = 0; c < 3; ++c) img.at(q.x, q.y)[c] = 1e30f;
    ResampleOptions ro;
    ro.filter = Filter::Area;
    auto r = resample(img, src, dst, ro);
    EXPECT_TRUE(r.ok()) << r.message();
    if (!r.ok()) return 1e300;
    for (float v : r->pixels)
        if (!(std::isfinite(v) && v >= 0)) {
            ADD_FAILURE() << "a value " << v << " in the output";
            return 1e300;
        }
    return flux(*r, dst) / (1e30 * src.texelSolidAngle(q.x, q.y));
}

// Texel positions of a source layout at the places where the area filter's footprint is hard to
// sub-sample, plus a spread of ordinary ones (a fixed pseudo-random sequence).
std::vector<glm::ivec2> positions(const Projection& p) {
    const int W = p.width(), H = p.height();
    std::vector<glm::ivec2> v;
    switch (p.layout()) {
    case Layout::LatLong:
        // Poles (rows 0, 1, H−2, H−1), the seam (columns 0, W−1), both at once.
        for (int y : {0, 1, 2, H / 8, H / 2, H - 3, H - 2, H - 1})
            for (int x : {0, W - 1, W / 4 + 1, 77}) v.push_back({x, y});
        break;
    case Layout::CubeStrip: {
        // Faces are W×W, stacked: edges and corners of every face.
        const int n = W;
        for (int f = 0; f < 6; ++f)
            for (glm::ivec2 q : {glm::ivec2(0, 0), glm::ivec2(n - 1, 0), glm::ivec2(0, n - 1), glm::ivec2(n - 1, n - 1),
                                 glm::ivec2(n / 2, 0), glm::ivec2(0, n / 2), glm::ivec2(n - 1, n / 3), glm::ivec2(n / 3, n - 1)})
                v.push_back({q.x, f * n + q.y});
        break;
    }
    default:
        // Sphere map: texels on the rim (the outermost valid texel along 16 rays), the centre.
        for (int k = 0; k < 16; ++k) {
            const double a = 2 * 3.14159265358979 * (k + 0.3) / 16;
            glm::ivec2 last(W / 2, H / 2);
            for (double r = 0; r < W; r += 0.25) {
                const int x = int(W / 2 + r * std::cos(a)), y = int(H / 2 + r * std::sin(a));
                if (x < 0 || y < 0 || x >= W || y >= H) break;
                if (p.texelValid(x, y)) last = {x, y};
            }
            v.push_back(last);
        }
        v.push_back({W / 2, H / 2});
        v.push_back({W / 2 - 1, H / 2 - 1});
        break;
    }
    unsigned s = 12345;
    for (int k = 0; k < 16; ++k) {
        s = s * 1103515245u + 12345u;
        const int x = int((s >> 8) % unsigned(W));
        s = s * 1103515245u + 12345u;
        const int y = int((s >> 8) % unsigned(H));
        if (p.texelValid(x, y)) v.push_back({x, y});
    }
    return v;
}

// Each pair's worst |flux out / flux in − 1| over the lone-texel positions at(source, pair), asserted below the pair's bound and printed with `label`; at least minPositions of them
// on the map. Returns the worst of all.
template <class Positions>
double checkLoneTexels(const std::vector<Pair>& pairs, Positions at, const char* label, int minPositions) {
    double worstAll = 0;
    for (const Pair& pr : pairs) {
        const glm::ivec2 ss = layoutSizeFor(pr.from, pr.fromN), ds = layoutSizeFor(pr.to, pr.toN);
        auto src = makeProjection(pr.from, ss.x, ss.y);
        auto dst = makeProjection(pr.to, ds.x, ds.y);
        EXPECT_TRUE(src.ok() && dst.ok());
        if (!src.ok() || !dst.ok()) continue;
        double worst = 0;
        glm::ivec2 worstAt(0);
        int n = 0;
        for (const glm::ivec2 q : at(**src, pr)) {
            if (!(**src).texelValid(q.x, q.y)) continue;
            const double err = std::abs(loneFluxRatio(**src, **dst, q) - 1);
            if (err > worst) worst = err, worstAt = q;
            ++n;
        }
        std::printf("%s %s %d → %s %d: %d positions, worst flux error %.3g at (%d, %d)\n", label,
                    std::string(layoutName(pr.from)).c_str(), pr.fromN, std::string(layoutName(pr.to)).c_str(), pr.toN, n,
                    worst, worstAt.x, worstAt.y);
        worstAll = std::max(worstAll, worst);
        EXPECT_LT(worst, pr.bound) << layoutName(pr.from) << " " << pr.fromN << " → " << layoutName(pr.to) << " " << pr.toN
                                   << ": worst at (" << worstAt.x << ", " << worstAt.y << ")";
        EXPECT_GE(n, minPositions);  // the positions are on the map
    }
    std::printf("%s: worst flux error %.3g\n", label, worstAll);
    return worstAll;
}

} // namespace

TEST(StressResample, AreaFilterKeepsALoneTexelsFlux) {
    // Bounds: the worst measured over these positions (printed), about 1.25× for margin.
    // Latlong 256×128 → 128×64 integrates every footprint as a quad or a traced polyline, and
    // keeps the flux to 3.6e-8 (bound 1e-4). Into the other layouts some footprints round the
    // lone texel are sub-sampled (outputs under about 1.7 source texels across), and the
    // reconstruction moves flux: bicubic sub-samples clamp a lone texel's negative lobes to 0
    // (adding their flux: Catmull–Rom's lobes hold ~18 % of its mass in 2-D), 21–27 % at
    // ordinary places; a sphere map's rim texels (49.9 % into a sphere map 48²) are read across
    // the rim as whole texels though only part of each is on the disc.
    const std::vector<Pair> pairs = {
        {Layout::LatLong, 128, Layout::Sphere, 96, 0.28},     // latlong 256×128 → sphere 96²
        {Layout::LatLong, 128, Layout::CubeStrip, 96, 0.27},  // → cube of 96² faces
        {Layout::LatLong, 128, Layout::CubeStrip, 48, 0.34},  // → cube of 48² faces
        {Layout::LatLong, 128, Layout::LatLong, 64, 1e-4},    // → latlong 128×64 (every footprint a quad)
        {Layout::CubeStrip, 64, Layout::LatLong, 64, 0.29},   // cube 64² faces → latlong 128×64
        {Layout::Sphere, 192, Layout::LatLong, 64, 0.34},     // sphere 192² → latlong 128×64
        {Layout::Sphere, 192, Layout::Sphere, 48, 0.62},      // sphere 192² → 48²: rim texels, see above
    };
    checkLoneTexels(pairs, [](const Projection& p, const Pair&) { return positions(p); }, "lone texel", 21);
}

// The footprint quads keep a lone texel's flux exactly where every footprint around it is a quad:
// reductions of 4:1 and more per axis, at positions away from a latlong's poles, a sphere map's
// rim and a cube's edges (where sub-samples take over: the test above). Bound: the batch path's
// corner positions carry the float kernels' error (dirsToPixelsWithin, 1e-3 px at most; ~1e-5
// px at these sizes), which moves a quad's area and so the ratio of a texel's flux to its
// footprint's solid angle by about that much over ~4 px: 1e-4 leaves room above the worst
// measured (printed). Between layouts the map bends across footprints this large (7° texels):
// latlong → sphere 32² and cube → latlong 64×32 send many to the sub-samples (fairQuadArea's
// bend test) and keep a lone texel's flux to 6.7 % and 4.9 % only, so they are not here.
TEST(StressResample, AreaQuadsKeepALoneTexelsFluxExactly) {
    const std::vector<Pair> pairs = {
        {Layout::LatLong, 128, Layout::LatLong, 32, 1e-4},  // 256×128 → 64×32
        {Layout::CubeStrip, 64, Layout::CubeStrip, 16, 1e-4},
        {Layout::Sphere, 192, Layout::Sphere, 48, 1e-4},
    };
    // Positions on a grid, kept where the direction is away from the special places.
    const auto ordinary = [](const Projection& src, const Pair& pr) {
        std::vector<glm::ivec2> at;
        const int W = src.width(), H = src.height();
        for (int y = 3; y < H; y += H / 9)
            for (int x = 5; x < W; x += W / 7) {
                const auto d = src.pixelToDir(Vec2(x + 0.5, y + 0.5));
                if (!d || std::abs(d->y) > 0.8) continue;  // latlong poles
                if (pr.from == Layout::Sphere && std::hypot(x + 0.5 - W / 2.0, y + 0.5 - H / 2.0) > 0.8 * W / 2)
                    continue;  // the disc's rim
                if (pr.from == Layout::CubeStrip || pr.to == Layout::CubeStrip) {  // cube edges
                    const double m = std::max({std::abs(d->x), std::abs(d->y), std::abs(d->z)});
                    int near = 0;
                    for (double c : {d->x, d->y, d->z}) near += std::abs(c) > 0.8 * m;
                    if (near > 1) continue;
                }
                if (pr.to == Layout::Sphere && d->z < -0.6) continue;  // the destination's rim
                at.push_back({x, y});
            }
        return at;
    };
    checkLoneTexels(pairs, ordinary, "quads: lone texel", 11);
}

// A lone texel in a latlong's first and last rows (the poles) through the area filter. There the
// destination texels around the pole are traced through the map (polyTexel in resample.cpp: a
// texel holding the pole winds round it; its neighbours' sides bend round it), and the rows'
// solid angles differ 3:1, which the interpolated sub-samples did not follow. Measured over
// every x of rows 0–3 and 127 (256×128) before the traced footprints: sphere 96²
// +133 %, cube of 96² faces +43 %, 48² −88 %, angular 48² +293 %, cube of 16² faces +349 %.
// Bounds: the worst measured here (printed) × about 1.25. What is left sits where traced texels
// meet sub-sampled ones a few rows from the pole.
TEST(StressResample, AreaFilterKeepsAPoleTexelsFlux) {
    const std::vector<Pair> pairs = {
        {Layout::LatLong, 128, Layout::Sphere, 96, 0.12},
        {Layout::LatLong, 128, Layout::CubeStrip, 96, 0.18},
        {Layout::LatLong, 128, Layout::CubeStrip, 48, 0.06},
        {Layout::LatLong, 128, Layout::Angular, 48, 0.03},
        {Layout::LatLong, 128, Layout::CubeStrip, 16, 0.018},
    };
    const auto poleRows = [](const Projection& p, const Pair&) {
        std::vector<glm::ivec2> v;
        for (int y : {0, 1, 2, 3, p.height() - 1})
            for (int x = 3; x < p.width(); x += 37) v.push_back({x, y});
        return v;
    };
    checkLoneTexels(pairs, poleRows, "pole texel", 35);
}

// A lone texel on a cube source's face edges and corners, under footprints of several source
// texels (4:1 reductions): the output texels around it have corners on different faces, or sides
// that bend into the next face. They are integrated in each face's plane (facesTexel in
// resample.cpp). Measured before that (sub-samples): 5.1 % into the latlong, 20.6 % into the
// cube, 10.7 % into the sphere map. Bounds: into the cube every footprint round the texel is
// integrated exactly, so the quads' 1e-4 (test above; measured 2.5e-5); elsewhere the worst
// measured (printed) × about 1.25, where a sub-sampled texel (a sphere map's rim, footprints
// under 3 source texels) meets the exact ones.
TEST(StressResample, AreaFilterKeepsACubeEdgeTexelsFlux) {
    const std::vector<Pair> pairs = {
        {Layout::CubeStrip, 64, Layout::LatLong, 32, 1.25e-3},  // measured 9.9e-4
        {Layout::CubeStrip, 64, Layout::CubeStrip, 16, 1e-4},
        {Layout::CubeStrip, 64, Layout::Sphere, 48, 0.037},     // measured 2.9e-2
    };
    const auto edges = [](const Projection& p, const Pair&) {
        std::vector<glm::ivec2> v = positions(p);
        v.resize(48);  // the faces' edges and corners (8 per face)
        return v;
    };
    checkLoneTexels(pairs, edges, "cube edge texel", 48);
}
