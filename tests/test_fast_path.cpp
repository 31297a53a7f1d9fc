// The resampler's batch path (Projection::rowToDirs / dirsToPixels, vectorised kernels with
// polynomial atan2/sin/cos, direct bilinear reads) against the exact scalar path, for every
// layout the batch path serves, with the AVX2 and the portable kernels: positions, directions,
// interior flags, and whole resamples of a random map with and without rotation, at seams,
// poles and rims.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "../lib/src/fast_kernels.h"
#include "sphmap/resample.h"

using namespace sphmap;

namespace {

const std::vector<Layout> kFastLayouts = {Layout::Sphere, Layout::LatLong, Layout::Angular, Layout::CubeStrip, Layout::CrossH, Layout::CrossV};

std::unique_ptr<Projection> makeN(Layout l, int n) {
    const glm::ivec2 s = layoutSizeFor(l, n);
    return std::move(makeProjection(l, s.x, s.y).value());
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
// bicubic agree with the exact path to 1e-5 (position differences of 1e-9 texel move a value
// by 1e-9; the rest is float rounding of the same formula); nearest may pick the other texel
// only where the position lies within rounding of a texel edge (frequent between sizes of
// rational ratio: 80 → 72 texels puts every ninth centre on an edge). A latlong source takes
// the float kernel (its position bound δ = latlongFloatErrorPx, 5e-6 px at 80×40): a value then
// moves by at most 2δ·(largest slope per texel along an axis): 1 for bilinear on values in
// [0, 1), 3/2 · 1.25 for Catmull–Rom (Σ|w′| ≤ 3 on differences of at most 1, halved as the
// weights' slopes sum to 0, times Σ|w| ≤ 1.25 of the other axis): 4δ covers both; nearest may
// differ where the exact position lies within δ of an edge.
TEST(FastPath, ResampleAgreesWithTheExactPath) {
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
                    o.exact = false;
                    ResampleStats sf, se;
                    auto fast = resample(img, *src, *dst, o, &sf);
                    o.exact = true;
                    auto exact = resample(img, *src, *dst, o, &se);
                    ASSERT_TRUE(fast.ok() && exact.ok());
                    double worst = 0;
                    size_t unexplained = 0;
                    for (int y = 0; y < dst->height(); ++y)
                        for (int x = 0; x < dst->width(); ++x)
                            for (int c = 0; c < 3; ++c) {
                                const double d = std::abs(double(fast->at(x, y)[c]) - exact->at(x, y)[c]);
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
// added, the any-count path of 1 and 2 channels) against the exact path, bilinear and bicubic,
// with the bound of ResampleAgreesWithTheExactPath (1e-5 + 4δ, δ the source's position bound).
TEST(FastPath, ResampleChannelLayoutsAgreeWithTheExactPath) {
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
                    o.exact = true;
                    auto exact = resample(img, *src, *dst, o, &se);
                    ASSERT_TRUE(fast.ok() && exact.ok());
                    ASSERT_EQ(fast->channels, exact->channels);
                    double worst = 0;
                    for (size_t k = 0; k < fast->pixels.size(); ++k)
                        worst = std::max(worst, std::abs(double(fast->pixels[k]) - exact->pixels[k]));
                    const std::string what = std::string(layoutName(from)) + " → " + std::string(layoutName(to)) + " " +
                                             std::string(filterName(f)) + " " + std::to_string(channels) + " channel(s)" +
                                             (addAlpha ? " + alpha" : "");
                    EXPECT_EQ(sf.emptyTexels, se.emptyTexels) << what;
                    EXPECT_LT(worst, 1e-5 + 4 * delta) << what;
                }
        }
    }
}

// The area filter's batch path (footprint counts from shared corner directions and the quarter-
// texel lattice, sub-samples mapped in runs, a float bicubic for interior 4×4 neighbourhoods, off-
// map texels skipped) against the exact one, for every layout pair with and without rotation, into
// a small destination (37: no off-map skip) and one of 73 (the skip applies), with an alpha channel
// added (coverage) and, for one source, a single channel. Sizes 37 and 73 (primes, source 40):
// no sub-sample or centre lands within rounding (1e-12 px) of a source texel's edge or centre,
// where the two paths may legitimately differ (the source texel whose resolution sets the counts,
// the window of bicubic's undershoot clamp; 36 → 40 puts many there and gave differences up to
// 0.06 on this random map). Bound: float bicubic sums (≈ 6e-8 relative per tap, values < 1,
// |weights| summing to ≤ 1.6) and float output: 1e-5 leaves room above the measured worst
// (printed).
TEST(FastPath, AreaAgreesWithTheExactPath) {
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> u(0, 1);
    double worstAll = 0, worstTieFraction = 0;
    for (Layout from : kFastLayouts) {
        auto src = makeN(from, 40);
        for (int channels : {3, 1}) {
            if (channels == 1 && from != Layout::Sphere) continue;
            Image img(src->width(), src->height(), channels);
            for (float& v : img.pixels) v = u(rng);
            for (Layout to : kFastLayouts)
                for (int n : {37, 73})
                    for (bool rotate : {false, true}) {
                        auto dst = makeN(to, n);
                        ResampleOptions o;
                        o.filter = Filter::Area;
                        o.addAlpha = true;
                        if (rotate) o.sourceFromDest = rotationFromYawPitchRoll(37, -21, 12);
                        ResampleStats sf, se;
                        auto fast = resample(img, *src, *dst, o, &sf);
                        o.exact = true;
                        auto exact = resample(img, *src, *dst, o, &se);
                        ASSERT_TRUE(fast.ok() && exact.ok());
                        ASSERT_EQ(fast->channels, exact->channels);
                        double worst = 0;
                        size_t differing = 0;  // texels with any channel off by more than the bound
                        const int onc = fast->channels;
                        for (size_t t = 0; t < fast->pixels.size() / onc; ++t) {
                            double d = 0;
                            for (int c = 0; c < onc; ++c)
                                d = std::max(d, std::abs(double(fast->pixels[t * onc + c]) - exact->pixels[t * onc + c]));
                            worst = std::max(worst, d);
                            differing += d >= 1e-5;
                        }
                        const std::string what = std::string(layoutName(from)) + " → " + std::string(layoutName(to)) + " " +
                                                 std::to_string(n) + (rotate ? " rotated" : "") + " " +
                                                 std::to_string(channels) + " channel(s)";
                        EXPECT_EQ(sf.emptyTexels, se.emptyTexels) << what;
                        // A cube source without rotation: destination sub-samples land exactly on
                        // the cube's face boundaries (a latlong's sub-samples at ¼ texel meet the
                        // 45° meridians at every size), where the face chosen follows the last
                        // bit of the direction (batch sin/cos against libm) and the seam-aware
                        // bicubic of either face is right but not the same value: at most 1 % of
                        // the texels may differ there (measured worst printed); elsewhere 1e-5.
                        const bool cubeTies = !rotate && from != Layout::Sphere && from != Layout::LatLong && from != Layout::Angular;
                        if (cubeTies) {
                            EXPECT_LE(differing, fast->pixels.size() / onc / 100) << what;
                            worstTieFraction = std::max(worstTieFraction, double(differing) / (fast->pixels.size() / onc));
                        } else {
                            EXPECT_LT(worst, 1e-5) << what;
                            worstAll = std::max(worstAll, worst);
                        }
                    }
        }
    }
    std::printf("area fast vs exact: worst |difference| %.3g; cube sources unrotated: at most %.2f %% of texels differ\n",
                worstAll, 100 * worstTieFraction);
}

// The same at a size where the latlong's float kernel would matter (≤ 1.3e-4 px at 1024 wide):
// a random latlong 1024×512 into a sphere map 512² rotated and a cube of 256² faces. With the
// float kernel for the footprints' corners and centres (the build before) this failed: 12 and 74
// values off by more than 1e-5, the worst by 0.022 and 0.050, texels that chose another method
// (quad or sub-samples, or other counts) than on the exact path. Bound: as above (float sums,
// float output), 1e-5.
TEST(FastPath, AreaAgreesWithTheExactPathAtFullSize) {
    std::mt19937 rng(29);
    std::uniform_real_distribution<float> u(0, 1);
    auto src = makeProjection(Layout::LatLong, 1024, 512).value();
    Image img(1024, 512, 3);
    for (float& v : img.pixels) v = u(rng);
    for (bool cube : {false, true}) {
        auto dst = (cube ? makeProjection(Layout::CubeStrip, 256, 6 * 256) : makeProjection(Layout::Sphere, 512, 512)).value();
        ResampleOptions o;
        o.filter = Filter::Area;
        if (!cube) o.sourceFromDest = rotationFromYawPitchRoll(37, -21, 12);
        auto fast = resample(img, *src, *dst, o);
        o.exact = true;
        auto exact = resample(img, *src, *dst, o);
        ASSERT_TRUE(fast.ok() && exact.ok());
        double worst = 0;
        size_t over = 0;
        for (size_t k = 0; k < fast->pixels.size(); ++k) {
            const double d = std::abs(double(fast->pixels[k]) - exact->pixels[k]);
            worst = std::max(worst, d);
            over += d > 1e-5;
        }
        std::printf("area fast vs exact, latlong 1024 → %s: worst %.3g, %zu values over 1e-5\n", cube ? "cube 256" : "sphere 512 rotated",
                    worst, over);
        EXPECT_EQ(over, 0u) << (cube ? "cube" : "sphere");
    }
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
