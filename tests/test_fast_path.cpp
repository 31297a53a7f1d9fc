// The resampler's batch path (Projection::rowToDirs / dirsToPixels, vectorised kernels with
// polynomial atan2/sin/cos, direct bilinear reads) against the exact scalar projection methods,
// for every layout the batch path serves, with the AVX2 and the portable kernels: positions,
// directions, interior flags; and whole resamples against brute-force references written here
// (the point filters texel by texel through pixelToDir, dirToPixel and sampleAt; the area filter
// as a dense sub-sampled integral), with and without rotation, at seams, poles and rims.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "../lib/src/fast_kernels.h"
#include "../lib/src/projection_impl.h"
#include "sphmap/analytic.h"
#include "sphmap/metrics.h"
#include "sphmap/resample.h"

using namespace sphmap;

namespace {

const std::vector<Layout> kFastLayouts = {Layout::Sphere, Layout::LatLong, Layout::Angular, Layout::CubeStrip, Layout::CrossH, Layout::CrossV};

std::unique_ptr<Projection> makeN(Layout l, int n) {
    const glm::ivec2 s = layoutSizeFor(l, n);
    return std::move(makeProjection(l, s.x, s.y).value());
}

// resample's alpha rule: added to a 3-channel source when asked.
int outputChannels(const Image& src, const ResampleOptions& o) {
    return o.addAlpha && !src.hasAlpha() && src.channels == 3 ? 4 : src.channels;
}

// A destination position's source position, as the resampler defines it: none off the source
// image (a mirror ball partly out of the photo has no data there).
std::optional<Vec2> sourcePosition(const Projection& srcProj, const Image& src, const Mat3& R, const Vec3& d) {
    const auto p = srcProj.dirToPixel(R * d);
    if (!p || !(p->x >= 0 && p->y >= 0 && p->x <= src.width && p->y <= src.height)) return std::nullopt;
    return p;
}

// The point filters by brute force: each destination texel's centre through the scalar
// pixelToDir, the rotation, dirToPixel and sampleAt. Off the destination map 0; on it but
// without source data 0 and counted in stats.emptyTexels.
Image referencePoint(const Image& src, const Projection& srcProj, const Projection& dstProj, const ResampleOptions& o,
                     ResampleStats& stats) {
    const int onc = outputChannels(src, o);
    Image out(dstProj.width(), dstProj.height(), onc, 0.0f);
    stats = {};
    float v[4];
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            const auto d = dstProj.pixelToDir(Vec2(x + 0.5, y + 0.5));
            if (!d) continue;
            const auto p = sourcePosition(srcProj, src, o.sourceFromDest, *d);
            if (!p) {
                ++stats.emptyTexels;
                continue;
            }
            sampleAt(src, srcProj, *p, o.filter, v);
            for (int c = 0; c < src.channels; ++c) out.at(x, y)[c] = v[c];
            if (onc > src.channels) out.at(x, y)[3] = 1.0f;
        }
    return out;
}

// The area filter by brute force: each destination texel's mean of the source's bilinear
// reconstruction from m × m sub-samples weighted by the destination's solid-angle density, over
// the sub-samples that have source data (alpha: their share of the texel's solid angle). It shares
// nothing with the filter but the projections and the bilinear read.
Image referenceArea(const Image& src, const Projection& srcProj, const Projection& dstProj, const ResampleOptions& o,
                    int m) {
    const int onc = outputChannels(src, o);
    Image out(dstProj.width(), dstProj.height(), onc, 0.0f);
    float v[4];
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            double acc[4] = {0, 0, 0, 0}, wSum = 0, wCovered = 0;
            for (int j = 0; j < m; ++j)
                for (int i = 0; i < m; ++i) {
                    const Vec2 q(x + (i + 0.5) / m, y + (j + 0.5) / m);
                    const auto d = dstProj.pixelToDir(q);
                    if (!d) continue;
                    const double w = dstProj.solidAngleDensity(q);
                    if (!(w > 0)) continue;
                    wSum += w;
                    const auto p = sourcePosition(srcProj, src, o.sourceFromDest, *d);
                    if (!p) continue;
                    sampleAt(src, srcProj, *p, Filter::Bilinear, v);
                    for (int c = 0; c < src.channels; ++c) acc[c] += w * v[c];
                    wCovered += w;
                }
            if (!(wCovered > 0)) continue;
            for (int c = 0; c < src.channels; ++c) out.at(x, y)[c] = float(acc[c] / wCovered);
            if (onc > src.channels) out.at(x, y)[3] = float(wCovered / wSum);
        }
    return out;
}

// Random unit directions plus the places where the layouts are singular or have seams: the
// axes, the latlong seam (x = 0, z < 0) and poles, the sphere map's rim (−z and near it), cube
// edges and corners, and tiny or huge lengths.
std::vector<Vec3> testDirections(int randomCount) {
    std::vector<Vec3> d;
    std::mt19937_64 rng(5);
    std::normal_distribution<double> g;
    for (int i = 0; i < randomCount; ++i) d.push_back(glm::normalize(Vec3(g(rng), g(rng), g(rng))));
    for (int a = 0; a < 3; ++a)
        for (double s : {1.0, -1.0}) {
            Vec3 v(0.0);
            v[a] = s;
            d.push_back(v);
        }
    for (double e : {1e-3, 1e-6, 1e-9, 1e-12, 0.0}) {
        d.push_back(glm::normalize(Vec3(e, 0, -1)));   // the sphere map's rim, the latlong seam
        d.push_back(glm::normalize(Vec3(-e, 0.3, -1)));
        d.push_back(glm::normalize(Vec3(e, 1, e)));    // near the poles
        d.push_back(glm::normalize(Vec3(-e, -1, 0)));
        d.push_back(glm::normalize(Vec3(1, 1, e)));    // cube edges and a corner
        d.push_back(glm::normalize(Vec3(1 + e, -1, 1)));
        d.push_back(glm::normalize(Vec3(-1, 1 - e, -1)));
    }
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 2000; ++i) {  // on cube edges: two components of equal magnitude
        const double a = u(rng), s1 = u(rng) < 0 ? -1 : 1, s2 = u(rng) < 0 ? -1 : 1;
        d.push_back(glm::normalize(Vec3(s1, s2, a)));
        d.push_back(glm::normalize(Vec3(a, s1, s2)));
        d.push_back(glm::normalize(Vec3(s2, a, s1)));
    }
    d.push_back(Vec3(3e-200, -2e-200, 1e-200));  // lengths for safeNormalize's slow path
    d.push_back(Vec3(1e200, 1e200, -1e200));
    return d;
}

// Positions: dirsToPixels against dirToPixel at 16384 texels per layout unit (a latlong 32768
// wide), where the issue asks for agreement well under 1e-3 of a texel. Bound 1e-6 px: the
// polynomials are good to 3e-13 rad, 6e-10 px at this size, and the rest is rounding.
void checkPositions(bool avx2) {
    const bool on = fast::useAvx2(avx2);
    const std::vector<Vec3> dirs = testDirections(100000);
    const int n = int(dirs.size());
    std::vector<double> dx(n), dy(n), dz(n), px(n), py(n);
    std::vector<std::uint8_t> flags(n);
    for (int i = 0; i < n; ++i) {
        dx[i] = dirs[i].x;
        dy[i] = dirs[i].y;
        dz[i] = dirs[i].z;
    }
    for (Layout l : kFastLayouts)
        for (int size : {16384, 97}) {
            auto proj = makeN(l, l == Layout::CubeStrip || l == Layout::CrossH || l == Layout::CrossV ? size / 4 : size);
            proj->dirsToPixels(n, dx.data(), dy.data(), dz.data(), px.data(), py.data(), flags.data());
            double worst = 0;
            int interiorWrong = 0;
            for (int i = 0; i < n; ++i) {
                const auto p = proj->dirToPixel(dirs[i]);
                ASSERT_EQ(p.has_value(), flags[i] != 0) << layoutName(l) << " direction " << i;
                if (!p) continue;
                double ex = std::abs(p->x - px[i]);
                if (l == Layout::LatLong) ex = std::min(ex, proj->width() - ex);  // the u seam: 0 ≡ W
                const double e = std::max(ex, std::abs(p->y - py[i]));
                worst = std::max(worst, e);
                // An interior flag promises four valid texels in the chart of the position.
                if (flags[i] == 2) {
                    const int x0 = int(std::floor(px[i] - 0.5)), y0 = int(std::floor(py[i] - 0.5));
                    const Chart c = proj->chartAt(Vec2(px[i], py[i]));
                    for (int k = 0; k < 4; ++k) {
                        const int x = x0 + (k & 1), y = y0 + (k >> 1);
                        if (!c.contains(x, y) || !proj->texelValid(x, y)) ++interiorWrong;
                    }
                }
            }
            std::printf("%s %s %dpx: max position difference %.3g px\n", on ? "avx2" : "portable",
                        std::string(layoutName(l)).c_str(), proj->width(), worst);
            EXPECT_LT(worst, 1e-6) << layoutName(l) << " " << proj->width();
            EXPECT_EQ(interiorWrong, 0) << layoutName(l);
        }
    fast::useAvx2(true);
}

TEST(FastPath, PositionsAgreeWithTheExactPathAvx2) { checkPositions(true); }
TEST(FastPath, PositionsAgreeWithTheExactPathPortable) { checkPositions(false); }

// The latlong's two regimes of dirsToPixelsWithin(1e-3 px), the point filters' call: float atan2
// where fast::latlongFloatErrorPx(w, h) ≤ 1e-3 (4096 and 8192 wide: about 2.6e-4 and 5.2e-4 px),
// doubles above it (32768 wide: the 1e-6 px bound of checkPositions). In the float regime the
// angle error must stay below the stated kLatlongFloatAngleError (so the position bound holds at
// every width that uses it), the positions below latlongFloatErrorPx and 1e-3 px, and the flags
// must be exact for the positions written. Same directions as checkPositions.
void checkLatlongRegimes(bool avx2) {
    const bool on = fast::useAvx2(avx2);
    const std::vector<Vec3> dirs = testDirections(100000);
    const int n = int(dirs.size());
    std::vector<double> dx(n), dy(n), dz(n), px(n), py(n);
    std::vector<std::uint8_t> flags(n);
    for (int i = 0; i < n; ++i) {
        dx[i] = dirs[i].x;
        dy[i] = dirs[i].y;
        dz[i] = dirs[i].z;
    }
    constexpr double kPi = 3.14159265358979323846;
    for (int w : {4096, 8192, 32768}) {
        const int h = w / 2;
        auto proj = std::move(makeProjection(Layout::LatLong, w, h).value());
        const bool useFloat = fast::latlongFloatErrorPx(w, h) <= 1e-3;
        EXPECT_EQ(useFloat, w <= 8192) << w;  // the regimes this test means to cover
        proj->dirsToPixelsWithin(1e-3, n, dx.data(), dy.data(), dz.data(), px.data(), py.data(), flags.data());
        double worstPx = 0, worstAngle = 0;
        int interiorWrong = 0, flagWrong = 0;
        for (int i = 0; i < n; ++i) {
            const auto p = proj->dirToPixel(dirs[i]);
            ASSERT_EQ(p.has_value(), flags[i] != 0) << w << " direction " << i;
            double ex = std::abs(p->x - px[i]);
            ex = std::min(ex, w - ex);  // the u seam: 0 ≡ W
            const double ey = std::abs(p->y - py[i]);
            worstPx = std::max(worstPx, std::max(ex, ey));
            worstAngle = std::max(worstAngle, std::max(ex * 2 * kPi / w, ey * kPi / h));
            // The flag must be the one of the position written (interior: the 2×2 neighbourhood
            // floor(p − 0.5) + {0,1}² inside the image), except for the last two directions (the
            // tiny and huge lengths, done by the exact method, which flags 1 only).
            const double fx = px[i] - 0.5, fy = py[i] - 0.5;
            const bool interior = fx >= 0 && fy >= 0 && fx < w - 1 && fy < h - 1;
            if (i < n - 2) flagWrong += flags[i] != (interior ? 2 : 1);
            else flagWrong += flags[i] != 1;
            if (flags[i] == 2) {
                const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
                for (int k = 0; k < 4; ++k)
                    if (!proj->texelValid(x0 + (k & 1), y0 + (k >> 1))) ++interiorWrong;
            }
        }
        std::printf("%s latlong %d×%d, %s: max position difference %.3g px, angle %.3g rad\n", on ? "avx2" : "portable", w, h,
                    useFloat ? "float" : "double", worstPx, worstAngle);
        if (useFloat) {
            EXPECT_LE(worstAngle, fast::kLatlongFloatAngleError) << w;
            EXPECT_LE(worstPx, fast::latlongFloatErrorPx(w, h)) << w;
            EXPECT_LE(worstPx, 1e-3) << w;
            EXPECT_GT(worstPx, 1e-6) << w << ": the float kernel is expected to be less exact than doubles";
        } else {
            EXPECT_LT(worstPx, 1e-6) << w;
        }
        EXPECT_EQ(flagWrong, 0) << w;
        EXPECT_EQ(interiorWrong, 0) << w;
    }
    fast::useAvx2(true);
}

TEST(FastPath, LatlongFloatAndDoubleRegimesAvx2) { checkLatlongRegimes(true); }
TEST(FastPath, LatlongFloatAndDoubleRegimesPortable) { checkLatlongRegimes(false); }

// Directions: rowToDirs against pixelToDir on every row of odd and even sizes, at texel centres
// and at a sub-texel lattice (the area filter's sub-samples). Bound 1e-12 rad: the sin/cos
// polynomials are good to 1e-13, the rest is rounding of unit vectors (1e-16 each).
void checkDirections(bool avx2) {
    const bool on = fast::useAvx2(avx2);
    for (Layout l : kFastLayouts)
        for (int size : {33, 64}) {
            auto proj = makeN(l, size);
            const int W = proj->width(), H = proj->height();
            double worst = 0;
            std::vector<double> rows = {0.0, H * 0.25 + 0.3, double(H)};
            for (int yi = 0; yi < H; ++yi) rows.push_back(yi + 0.5);
            for (auto [x0, step] : {std::pair{0.5, 1.0}, std::pair{0.125, 0.25}, std::pair{1.0 / 6, 1.0 / 3}}) {
                int m = 0;
                while (x0 + m * step <= W - 1e-9) ++m;
                std::vector<double> dx(m), dy(m), dz(m);
                std::vector<std::uint8_t> valid(m);
                for (double y : rows) {
                    proj->rowToDirs(x0, step, y, m, dx.data(), dy.data(), dz.data(), valid.data());
                    for (int i = 0; i < m; ++i) {
                        const Vec2 p(x0 + i * step, y);
                        const auto d = proj->pixelToDir(p);
                        ASSERT_EQ(d.has_value(), valid[i] != 0) << layoutName(l) << " at " << p.x << ", " << p.y;
                        if (!d) continue;
                        worst = std::max(worst, glm::length(*d - Vec3(dx[i], dy[i], dz[i])));
                    }
                }
            }
            std::printf("%s %s %d: max direction difference %.3g\n", on ? "avx2" : "portable", std::string(layoutName(l)).c_str(),
                        W, worst);
            EXPECT_LT(worst, 1e-12) << layoutName(l);
        }
    fast::useAvx2(true);
}

// Densities: rowDensities (the area filter's sub-sample weights, one call per row) against
// solidAngleDensity per position, on every layout, at texel centres, a sub-texel lattice, rows
// and columns past the image's edges (density 0 there) and a zero step. The cube's is its own
// (runs of one face), the others the per-position default: the same expression, so equal to
// rounding (1e-15 relative).
TEST(FastPath, RowDensitiesAgreeWithSolidAngleDensity) {
    for (Layout l : kFastLayouts)
        for (int size : {33, 64}) {
            auto proj = makeN(l, size);
            const int W = proj->width(), H = proj->height();
            std::vector<double> rows = {-0.5, 0.0, H * 0.25 + 0.3, double(H), H + 0.5};
            for (int yi = 0; yi < H; ++yi) rows.push_back(yi + 0.5);
            double worst = 0;
            size_t checked = 0;
            for (auto [x0, step] : {std::pair{0.5, 1.0}, std::pair{-1.125, 0.25}, std::pair{1.0 / 6, 1.0 / 3}, std::pair{7.25, 0.0}}) {
                const int m = int((W + 2 - x0) / (step > 0 ? step : 1.0));
                std::vector<double> w(size_t(m), -1.0);
                for (double y : rows) {
                    proj->rowDensities(x0, step, y, m, w.data());
                    for (int i = 0; i < m; ++i) {
                        const double want = proj->solidAngleDensity(Vec2(x0 + i * step, y));
                        ASSERT_TRUE(std::isfinite(w[size_t(i)])) << layoutName(l) << " at " << x0 + i * step << ", " << y;
                        worst = std::max(worst, std::abs(w[size_t(i)] - want) / std::max(want, 1e-300));
                        if (want == 0) ASSERT_EQ(w[size_t(i)], 0.0) << layoutName(l) << " at " << x0 + i * step << ", " << y;
                        ++checked;
                    }
                }
            }
            EXPECT_LT(worst, 1e-15) << layoutName(l) << " " << size;
            std::printf("%s %d: %zu densities, worst relative difference %.3g\n", std::string(layoutName(l)).c_str(), W,
                        checked, worst);
        }
}

TEST(FastPath, DirectionsAgreeWithTheExactPathAvx2) { checkDirections(true); }
TEST(FastPath, DirectionsAgreeWithTheExactPathPortable) { checkDirections(false); }

// Whole resamples of a random map (values in [0, 1), every texel independent: the worst case for
// a position error) through every layout pair, with and without a rotation: bilinear and
// bicubic agree with referencePoint to 1e-5 (position differences of 1e-9 texel move a value
// by 1e-9; the rest is float rounding of the same formula); nearest may pick the other texel
// only where the position lies within rounding of a texel edge (frequent between sizes of
// rational ratio: 80 → 72 texels puts every ninth centre on an edge). A latlong source takes
// the float kernel (its position bound δ = latlongFloatErrorPx, 5e-6 px at 80×40): a value then
// moves by at most 2δ·(largest slope per texel along an axis): 1 for bilinear on values in
// [0, 1), 3/2 · 1.25 for Catmull–Rom (Σ|w′| ≤ 3 on differences of at most 1, halved as the
// weights' slopes sum to 0, times Σ|w| ≤ 1.25 of the other axis): 4δ covers both; nearest may
// differ where the exact position lies within δ of an edge.
TEST(FastPath, ResampleAgreesWithThePointReference) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0, 1);
    for (Layout from : kFastLayouts) {
        auto src = makeN(from, 40);
        const double delta = from == Layout::LatLong && fast::latlongFloatErrorPx(src->width(), src->height()) <= 1e-3
                                 ? fast::latlongFloatErrorPx(src->width(), src->height())
                                 : 0.0;
        Image img(src->width(), src->height(), 3);
        for (float& v : img.pixels) v = u(rng);
        for (Layout to : kFastLayouts)
            for (bool rotate : {false, true}) {
                auto dst = makeN(to, 36);
                ResampleOptions o;
                if (rotate) o.sourceFromDest = rotationFromYawPitchRoll(37, -21, 12);
                for (Filter f : {Filter::Bilinear, Filter::Nearest, Filter::Bicubic}) {
                    o.filter = f;
                    ResampleStats sf, se;
                    auto fast = resample(img, *src, *dst, o, &sf);
                    const Image exact = referencePoint(img, *src, *dst, o, se);
                    ASSERT_TRUE(fast.ok());
                    double worst = 0;
                    size_t unexplained = 0;
                    for (int y = 0; y < dst->height(); ++y)
                        for (int x = 0; x < dst->width(); ++x)
                            for (int c = 0; c < 3; ++c) {
                                const double d = std::abs(double(fast->at(x, y)[c]) - exact.at(x, y)[c]);
                                if (f != Filter::Nearest) {
                                    worst = std::max(worst, d);
                                    continue;
                                }
                                if (d == 0) continue;
                                // Nearest may differ only where the exact position lies within
                                // rounding (1e-9 px) of a texel edge: the choice there is arbitrary.
                                const auto dir = dst->pixelToDir(Vec2(x + 0.5, y + 0.5));
                                const auto p = src->dirToPixel(o.sourceFromDest * *dir);
                                const double ex = std::abs(p->x - std::round(p->x)), ey = std::abs(p->y - std::round(p->y));
                                if (std::min(ex, ey) > 1e-9 + delta) ++unexplained;
                            }
                    const std::string what = std::string(layoutName(from)) + " → " + std::string(layoutName(to)) + " " +
                                             std::string(filterName(f)) + (rotate ? " rotated" : "");
                    EXPECT_EQ(sf.emptyTexels, se.emptyTexels) << what;
                    if (f == Filter::Nearest) EXPECT_EQ(unexplained, 0u) << what;
                    else EXPECT_LT(worst, 1e-5 + 4 * delta) << what;
                }
            }
    }
}

// The point path's other channel layouts (the SSE reads of 4 channels, 3 channels with an alpha
// added, the any-count path of 1 and 2 channels) against referencePoint, bilinear and bicubic,
// with the bound of ResampleAgreesWithThePointReference (1e-5 + 4δ, δ the source's position bound).
TEST(FastPath, ResampleChannelLayoutsAgreeWithThePointReference) {
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> u(0, 1);
    for (Layout from : {Layout::LatLong, Layout::Sphere, Layout::CrossH}) {
        auto src = makeN(from, 40);
        const double delta = from == Layout::LatLong && fast::latlongFloatErrorPx(src->width(), src->height()) <= 1e-3
                                 ? fast::latlongFloatErrorPx(src->width(), src->height())
                                 : 0.0;
        for (auto [channels, addAlpha] : {std::pair{4, false}, std::pair{3, true}, std::pair{2, false}, std::pair{1, true}}) {
            Image img(src->width(), src->height(), channels);
            for (float& v : img.pixels) v = u(rng);
            for (Layout to : {Layout::Sphere, Layout::LatLong, Layout::Angular})
                for (Filter f : {Filter::Bilinear, Filter::Bicubic}) {
                    auto dst = makeN(to, 37);
                    ResampleOptions o;
                    o.filter = f;
                    o.addAlpha = addAlpha;
                    o.sourceFromDest = rotationFromYawPitchRoll(11, 32, -7);
                    ResampleStats sf, se;
                    auto fast = resample(img, *src, *dst, o, &sf);
                    const Image exact = referencePoint(img, *src, *dst, o, se);
                    ASSERT_TRUE(fast.ok());
                    ASSERT_EQ(fast->channels, exact.channels);
                    double worst = 0;
                    for (size_t k = 0; k < fast->pixels.size(); ++k)
                        worst = std::max(worst, std::abs(double(fast->pixels[k]) - exact.pixels[k]));
                    const std::string what = std::string(layoutName(from)) + " → " + std::string(layoutName(to)) + " " +
                                             std::string(filterName(f)) + " " + std::to_string(channels) + " channel(s)" +
                                             (addAlpha ? " + alpha" : "");
                    EXPECT_EQ(sf.emptyTexels, se.emptyTexels) << what;
                    EXPECT_LT(worst, 1e-5 + 4 * delta) << what;
                }
        }
    }
}

// The area filter against referenceArea for every layout pair, with and without rotation, with
// an alpha channel added (coverage), into a destination of 29 (2.2× fewer texels per axis than
// the source of 64: footprint quads; 12 × 12 reference sub-samples) and of 96 (1.5× more:
// sub-samples; 8 × 8). The source is smooth (lobes of sharpness ≤ 30, σ ≥ 10°, ≥ 3.5 source
// texels), so that the filter's box over its quads and bicubic reads in small footprints and the
// reference's bilinear reconstruction integrate to nearly the same means: they differ by about
// f''·h²/12 relative where a lobe peaks (1/σ² ≈ 8 % per texel², so ~7e-3). Bounds, solid-angle
// weighted relative RMSE: the +z hemisphere 1e-2 (measured ≤ 5.6e-3); the whole sphere 1e-2 from
// a latlong or a cube (measured ≤ 3.6e-3) and 6e-2 from a disc, whose rim texels span many
// degrees, so that the two reconstructions part there (measured ≤ 4.2e-2). Coverage (alpha) on
// the destination's valid texels 1e-3 (measured 0). A lost face, a flipped seam or a missing
// rotation gives errors of order 1.
TEST(FastPath, AreaAgreesWithABruteForceReference) {
    const AnalyticEnvironment env = AnalyticEnvironment::random(17, 8, 5, 30);
    double worstAll = 0, worstAlpha = 0;
    for (Layout from : kFastLayouts) {
        auto src = makeN(from, 64);
        const Image img = renderAnalytic(env, *src, 2);
        for (Layout to : kFastLayouts)
            for (int n : {29, 96})
                for (bool rotate : {false, true}) {
                    if (n == 96 && rotate) continue;
                    auto dst = makeN(to, n);
                    ResampleOptions o;
                    o.filter = Filter::Area;
                    o.addAlpha = true;
                    if (rotate) o.sourceFromDest = rotationFromYawPitchRoll(37, -21, 12);
                    auto fast = resample(img, *src, *dst, o);
                    ASSERT_TRUE(fast.ok());
                    const Image ref = referenceArea(img, *src, *dst, o, n == 29 ? 12 : 8);
                    ASSERT_EQ(fast->channels, 4);
                    ASSERT_EQ(ref.channels, 4);
                    Image a(ref.width, ref.height, 3), b(ref.width, ref.height, 3);
                    double alpha = 0;
                    for (size_t t = 0; t < ref.pixelCount(); ++t) {
                        for (int c = 0; c < 3; ++c) a.pixels[t * 3 + c] = fast->pixels[t * 4 + c], b.pixels[t * 3 + c] = ref.pixels[t * 4 + c];
                        if (dst->texelValid(int(t % size_t(ref.width)), int(t / size_t(ref.width))))
                            alpha = std::max(alpha, std::abs(double(fast->pixels[t * 4 + 3]) - ref.pixels[t * 4 + 3]));
                    }
                    const CompareResult e = compareSameLayout(a, b, *dst);
                    const std::string what = std::string(layoutName(from)) + " → " + std::string(layoutName(to)) + " " +
                                             std::to_string(n) + (rotate ? " rotated" : "");
                    std::printf("%s: rel RMSE %.3g (front %.3g), alpha %.3g\n", what.c_str(), e.all.relRmse, e.front.relRmse, alpha);
                    const bool disc = from == Layout::Sphere || from == Layout::Angular;
                    EXPECT_LT(e.front.relRmse, 1e-2) << what;
                    EXPECT_LT(e.all.relRmse, disc ? 6e-2 : 1e-2) << what;
                    EXPECT_LT(alpha, 1e-3) << what;
                    worstAll = std::max(worstAll, e.all.relRmse);
                    worstAlpha = std::max(worstAlpha, alpha);
                }
    }
    std::printf("area vs brute force: worst rel RMSE %.3g, alpha %.3g\n", worstAll, worstAlpha);
}

// The area filter's tables of source texel sizes against texelLongerSide, which they stand
// for: longerSidesTable at every texel of the sphere and angular maps (one cell: the image) and
// of every face of each cube layout (faces of 2, 3, 16 and 17 texels; none for faces of 1), and
// a latlong's closed form per row at every texel. A cube's table rests on the faces' cells
// holding the same grid of texels up to a rotation or flip; a face whose cell held its texels
// differently (or an inward step taken in the wrong grid) gives differences of order 10 %.
// Bound 1e-12 relative: the same corners reached by other arithmetic (measured 3.8e-15).
TEST(FastPath, TexelSizeTablesMatchTheTexels) {
    double worst = 0;
    for (Layout l : {Layout::Sphere, Layout::Angular, Layout::CubeStrip, Layout::CrossH, Layout::CrossV})
        for (int n : {1, 2, 3, 16, 17}) {
            auto p = makeN(l, n);
            const LongerSides table = longerSidesTable(*p, 2);
            if (n == 1) {  // no table: a cell of one texel
                EXPECT_TRUE(table.sides.empty()) << layoutName(l);
                continue;
            }
            const glm::ivec2 cell = l == Layout::Sphere || l == Layout::Angular ? glm::ivec2(p->width(), p->height()) : glm::ivec2(n);
            ASSERT_EQ(table.w, cell.x);
            ASSERT_EQ(table.h, cell.y);
            ASSERT_EQ(table.sides.size(), size_t(cell.x) * size_t(cell.y));
            for (int y = 0; y < p->height(); ++y)
                for (int x = 0; x < p->width(); ++x) {
                    // Every texel of a disc (sourceTexelSize is asked for the texel under a
                    // position on the map, whose centre may be off it); a cube's faces.
                    if (!p->texelValid(x, y) && !(l == Layout::Sphere || l == Layout::Angular)) continue;
                    const double want = texelLongerSide(*p, x, y), got = table.at(x, y);
                    ASSERT_GE(want, 0);
                    const double rel = want > 0 ? std::abs(got - want) / want : std::abs(got);
                    worst = std::max(worst, rel);
                    ASSERT_LT(rel, 1e-12) << layoutName(l) << " " << n << " texel " << x << "," << y;
                }
        }
    // Not 2:1, so that the rows' sides differ (at 2:1 the meridian's side is every row's).
    auto ll = std::move(makeProjection(Layout::LatLong, 150, 37).value());
    const std::vector<double> rows = latlongLongerSides(*ll);
    for (int y = 0; y < ll->height(); ++y)
        for (int x = 0; x < ll->width(); ++x) {
            const double want = texelLongerSide(*ll, x, y), rel = std::abs(rows[size_t(inwardTexel(*ll, x, y).y)] - want) / want;
            worst = std::max(worst, rel);
            ASSERT_LT(rel, 1e-12) << "latlong texel " << x << "," << y;
        }
    std::printf("texel size tables: worst relative difference %.3g\n", worst);
}

// The reused-destination form writes every texel (the fast path skips the initial fill).
TEST(FastPath, ReusedDestinationIsOverwritten) {
    auto src = makeN(Layout::LatLong, 32);
    auto dst = makeN(Layout::Sphere, 30);
    Image img(src->width(), src->height(), 3, 0.5f);
    Image out(dst->width(), dst->height(), 3, 7.0f);
    ASSERT_TRUE(resampleInto(out, img, *src, *dst));
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 30; ++x) EXPECT_EQ(out.at(x, y)[0], dst->texelValid(x, y) ? 0.5f : 0.0f) << x << ", " << y;
}

} // namespace
