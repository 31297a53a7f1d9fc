// The resampler against analytic ground truth, the white furnace, rotations and OpenEXR's own
// sample maps.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sphmap/analytic.h"
#include "sphmap/io.h"
#include "sphmap/metrics.h"
#include "sphmap/resample.h"
#include "test_support.h"

using namespace sphmap;

namespace {

constexpr double kPi = std::numbers::pi;

std::unique_ptr<Projection> make(Layout l, int w, int h) {
    auto p = makeProjection(l, w, h);
    EXPECT_TRUE(p.ok()) << p.message();
    return std::move(p.value());
}
std::unique_ptr<Projection> makeN(Layout l, int n) {
    const glm::ivec2 s = layoutSizeFor(l, n);
    return make(l, s.x, s.y);
}

// A constant plus a dozen lobes of sharpness 20..2000, with lobes placed on the places where
// seams and singular points are: the latlong seam and the sphere map's rim (−z), a pole, a
// cube edge and a cube corner.
AnalyticEnvironment testEnvironment() {
    AnalyticEnvironment env = AnalyticEnvironment::random(7, 8, 20, 2000);
    const auto add = [&](Vec3 axis, double sharpness, double amp) {
        env.lobes.push_back({glm::normalize(axis), sharpness, glm::dvec3(amp, 0.8 * amp, 0.6 * amp)});
    };
    add({0, 0, -1}, 200, 1.0);
    add({0, 1, 0}, 500, 1.5);
    add({1, 1, 0}, 1000, 1.0);
    add({-1, 1, 1}, 300, 0.7);
    return env;
}

const std::vector<Layout> kLayouts = {Layout::Sphere, Layout::LatLong, Layout::Angular, Layout::CubeStrip, Layout::CrossH, Layout::CrossV};
const std::vector<Filter> kFilters = {Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Area};

// White furnace: a constant map stays constant within 1e-5 through every layout pair and filter
// (float storage: a few ulp of 1.0 ≈ 1e-7; the bound leaves room for summation order).
TEST(Resample, WhiteFurnaceEveryPairAndFilter) {
    for (Layout from : kLayouts) {
        auto src = makeN(from, 48);
        Image img(src->width(), src->height(), 3, 0.0f);
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x)
                if (src->texelValid(x, y))
                    for (int c = 0; c < 3; ++c) img.at(x, y)[c] = 0.75f;
        for (Layout to : kLayouts)
            for (Filter f : kFilters) {
                auto dst = makeN(to, 40);
                auto out = resample(img, *src, *dst, ResampleOptions{.filter = f});
                ASSERT_TRUE(out.ok());
                double worst = 0;
                for (int y = 0; y < dst->height(); ++y)
                    for (int x = 0; x < dst->width(); ++x) {
                        if (!dst->texelValid(x, y)) continue;
                        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(double(out->at(x, y)[c]) - 0.75));
                    }
                EXPECT_LT(worst, 1e-5) << layoutName(from) << " → " << layoutName(to) << " " << filterName(f);
            }
    }
}

// Latlong 2048×1024 → sphere map 1024² with `area`, against the texel-averaged analytic sphere
// map. Tolerance 1e-3 from the foundation issue; docs/design.md (error budgets) measured 2.6e-3
// for a 4×4 area filter on a different environment, this one is smoother per texel (sharpness
// ≤ 2000, σ ≥ 1.3° = 6 texels).
TEST(Resample, AnalyticLatLongToSphereArea) {
    const AnalyticEnvironment env = testEnvironment();
    auto src = make(Layout::LatLong, 2048, 1024);
    auto dst = make(Layout::Sphere, 1024, 1024);
    const Image srcImg = renderAnalytic(env, *src, 2);
    const Image truth = renderAnalytic(env, *dst, 2);
    auto out = resample(srcImg, *src, *dst, ResampleOptions{.filter = Filter::Area});
    ASSERT_TRUE(out.ok());
    const CompareResult e = compareSameLayout(*out, truth, *dst);
    std::printf("latlong→sphere area: rel RMSE %.3g (front %.3g, rim %.3g), flux %.2e\n", e.all.relRmse, e.front.relRmse,
                e.rim.relRmse, e.all.fluxError);
    EXPECT_LT(e.all.relRmse, 1e-3);
    EXPECT_LT(std::abs(e.all.fluxError), 1e-3);
}

// The same with a small sun: σ 0.4° (λ = 1/σ²), peak 10⁴× the mean, on the analytic environment;
// the error of latlong 2048×1024 → sphere 1024² `area` against the texel-averaged sphere map
// (renderAnalytic refines its nodes where a texel is wider than half the sun, so the truth is
// converged there too: 8×8 nodes change the figures below by < 0.1 %).
CompareResult sunThroughArea(const Vec3& sunAxis) {
    AnalyticEnvironment env = testEnvironment();
    const double sigma = 0.4 * kPi / 180;
    const double mean = glm::dot(env.flux(), glm::dvec3(1.0 / 3)) / (4 * kPi);
    env.lobes.push_back({glm::normalize(sunAxis), 1.0 / (sigma * sigma), glm::dvec3(1e4 * mean)});
    auto src = make(Layout::LatLong, 2048, 1024);
    auto dst = make(Layout::Sphere, 1024, 1024);
    const Image srcImg = renderAnalytic(env, *src, 2);
    const Image truth = renderAnalytic(env, *dst, 2);
    auto out = resample(srcImg, *src, *dst, ResampleOptions{.filter = Filter::Area});
    EXPECT_TRUE(out.ok());
    return out.ok() ? compareSameLayout(*out, truth, *dst) : CompareResult{};
}

// The sun 45° from the view axis: 2e-2 relative RMSE and 1e-3 flux from the issue. The sun covers
// ~2 latlong texels, so point-sampled bilinear lookups cannot reproduce its texel averages better
// than a few per cent; the flux must still be kept.
TEST(Resample, AnalyticWithSun) {
    const CompareResult e = sunThroughArea(Vec3(0.3, 0.5, 0.6));
    std::printf("latlong→sphere area with sun: rel RMSE %.3g, flux %.2e\n", e.all.relRmse, e.all.fluxError);
    EXPECT_LT(e.all.relRmse, 2e-2);
    EXPECT_LT(std::abs(e.all.fluxError), 1e-3);
}

// The sun 138° from the view axis, near the sphere map's rim: 2e-2 relative RMSE and 1e-3 flux
// from the issue. There a destination texel is 0.63° long radially and 0.08° wide (under half a
// source texel), so the footprint is a sliver, sub-sampled along its own axes with bicubic reads
// (ownAxisPoints in resample.cpp; measured 1.02e-2). A grid of sub-samples along the
// destination's axes with bilinear reads gave 2.21e-2: their reads of the 2.3-texel sun miss
// its peak by a few per cent.
TEST(Resample, AnalyticWithSunNearTheRim) {
    const double t = 138 * kPi / 180;
    const CompareResult e = sunThroughArea(Vec3(0.6 * std::sin(t), 0.8 * std::sin(t), std::cos(t)));
    std::printf("latlong→sphere area with sun 138° off axis: rel RMSE %.3g, flux %.2e\n", e.all.relRmse,
                e.all.fluxError);
    EXPECT_LT(e.all.relRmse, 2e-2);
    EXPECT_LT(std::abs(e.all.fluxError), 1e-3);
}

// Sphere map 1024² → latlong 2048×1024 with bicubic: 2e-3 over the +z hemisphere (issue). The
// rim band is reported, not bounded: near −z the sphere map holds less than the latlong asks for.
TEST(Resample, AnalyticSphereToLatLongBicubic) {
    const AnalyticEnvironment env = testEnvironment();
    auto src = make(Layout::Sphere, 1024, 1024);
    auto dst = make(Layout::LatLong, 2048, 1024);
    const Image srcImg = renderAnalytic(env, *src, 2);
    const Image truth = renderAnalytic(env, *dst, 2);
    ResampleStats stats;
    auto out = resample(srcImg, *src, *dst, ResampleOptions{.filter = Filter::Bicubic}, &stats);
    ASSERT_TRUE(out.ok());
    const CompareResult e = compareSameLayout(*out, truth, *dst);
    std::printf("sphere→latlong bicubic: front %.3g, all %.3g, rim %.3g, clamped %zu\n", e.front.relRmse, e.all.relRmse,
                e.rim.relRmse, stats.negativeClamped);
    EXPECT_LT(e.front.relRmse, 2e-3);
}

// Every filter on every layout pair reproduces a smooth analytic environment (sharpness ≤ 100,
// σ ≥ 5.7°) within 1 % (interpolation error of a lobe ≥ 8 texels wide at these sizes; nearest
// is allowed 3 % since it moves values by up to half a texel).
TEST(Resample, SmoothEnvironmentEveryPair) {
    const AnalyticEnvironment env = AnalyticEnvironment::random(3, 10, 5, 100);
    std::vector<std::unique_ptr<Projection>> dsts;
    std::vector<Image> truths;
    for (Layout to : kLayouts) {
        dsts.push_back(makeN(to, 128));
        truths.push_back(renderAnalytic(env, *dsts.back(), 2));
    }
    for (Layout from : kLayouts) {
        auto src = makeN(from, 192);
        const Image srcImg = renderAnalytic(env, *src, 2);
        for (size_t k = 0; k < kLayouts.size(); ++k) {
            const Layout to = kLayouts[k];
            const auto& dst = dsts[k];
            const Image& truth = truths[k];
            for (Filter f : kFilters) {
                auto out = resample(srcImg, *src, *dst, ResampleOptions{.filter = f});
                ASSERT_TRUE(out.ok());
                const CompareResult e = compareSameLayout(*out, truth, *dst);
                // A point-sampling filter puts the value at a texel's centre where the reference
                // holds the texel's average; in a sphere map's outermost ring one texel spans
                // several degrees, so there it is bounded over the +z hemisphere only (the whole
                // sphere comes out at 1.4 %).
                const bool pointIntoDisc = f != Filter::Area && to == Layout::Sphere;
                EXPECT_LT(pointIntoDisc ? e.front.relRmse : e.all.relRmse, f == Filter::Nearest ? 3e-2 : 1e-2)
                    << layoutName(from) << " → " << layoutName(to) << " " << filterName(f);
            }
        }
    }
}

// Rotation is applied by the resampler: rotating by R then by Rᵀ returns the map, and a lobe
// moves to where R sends it.
TEST(Resample, RotationMovesLobes) {
    AnalyticEnvironment env;
    env.constant = glm::dvec3(0.1);
    env.lobes.push_back({Vec3(0, 0, 1), 400, glm::dvec3(5.0)});
    auto ll = make(Layout::LatLong, 512, 256);
    const Image src = renderAnalytic(env, *ll, 2);
    const Mat3 R = rotationFromYawPitchRoll(90, 0, 0);  // +z → +x
    auto out = resample(src, *ll, *ll, ResampleOptions{.filter = Filter::Bilinear, .sourceFromDest = glm::transpose(R)});
    ASSERT_TRUE(out.ok());
    // The brightest texel is now at +x: u = 0.25.
    int bx = 0, by = 0;
    float best = -1;
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 512; ++x)
            if (out->at(x, y)[0] > best) {
                best = out->at(x, y)[0];
                bx = x;
                by = y;
            }
    EXPECT_NEAR(bx + 0.5, 128, 1.0);
    EXPECT_NEAR(by + 0.5, 128, 1.0);
    // And back: R then Rᵀ within interpolation error (two bilinear passes on a lobe 7 texels wide).
    auto back = resample(*out, *ll, *ll, ResampleOptions{.filter = Filter::Bicubic, .sourceFromDest = R});
    const CompareResult e = compareSameLayout(*back, src, *ll);
    EXPECT_LT(e.all.relRmse, 1e-2);
}

// A bicubic of a sun on a dark sky undershoots below zero: clamped and counted, never negative.
TEST(Resample, BicubicNeverNegative) {
    auto ll = make(Layout::LatLong, 256, 128);
    Image img(256, 128, 3, 0.01f);
    for (int c = 0; c < 3; ++c) img.at(100, 60)[c] = 1e5f;
    ResampleStats stats;
    auto out = resample(img, *ll, *makeN(Layout::Sphere, 300), ResampleOptions{.filter = Filter::Bicubic}, &stats);
    ASSERT_TRUE(out.ok());
    for (float v : out->pixels) ASSERT_GE(v, 0.0f);
    EXPECT_GT(stats.negativeClamped, 0u);
}

// Extreme values: a texel of 1e30 and a map of subnormals stay finite and conserve flux.
TEST(Resample, ExtremeValuesStayFinite) {
    auto ll = make(Layout::LatLong, 128, 64);
    for (float big : {1e30f, 3e38f, 1e-42f}) {
        Image img(128, 64, 3, big < 1 ? big : 0.0f);
        if (big > 1)
            for (int c = 0; c < 3; ++c) img.at(40, 30)[c] = big;
        for (Filter f : kFilters) {
            auto out = resample(img, *ll, *makeN(Layout::CubeStrip, 48), ResampleOptions{.filter = f});
            ASSERT_TRUE(out.ok());
            for (float v : out->pixels) ASSERT_TRUE(std::isfinite(v)) << filterName(f) << " " << big;
        }
    }
}

// Area filtering is anti-aliased: a 1-texel checkerboard reduced 8× comes out near its mean,
// where point sampling aliases.
TEST(Resample, AreaFilterAntiAliases) {
    auto ll = make(Layout::LatLong, 2048, 1024);
    Image img(2048, 1024, 3);
    for (int y = 0; y < 1024; ++y)
        for (int x = 0; x < 2048; ++x)
            for (int c = 0; c < 3; ++c) img.at(x, y)[c] = ((x + y) & 1) ? 1.0f : 0.0f;
    auto dst = make(Layout::Sphere, 128, 128);
    auto area = resample(img, *ll, *dst, ResampleOptions{.filter = Filter::Area});
    auto bilinear = resample(img, *ll, *dst, ResampleOptions{.filter = Filter::Nearest});
    double devArea = 0, devNearest = 0, sumSqArea = 0;
    int n = 0;
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 128; ++x) {
            if (!dst->texelValid(x, y)) continue;
            const double d = std::abs(area->at(x, y)[0] - 0.5);
            devArea = std::max(devArea, d);
            sumSqArea += d * d;
            devNearest = std::max(devNearest, std::abs(bilinear->at(x, y)[0] - 0.5));
            ++n;
        }
    const double rmsArea = std::sqrt(sumSqArea / n);
    std::printf("checkerboard 16× reduction: deviation from the mean, area max %.3f rms %.4f, nearest max %.3f\n", devArea,
                rmsArea, devNearest);
    // The checkerboard is at the source's Nyquist limit, the worst case for a sampled box: area's
    // sub-samples (about one per source texel, bilinear) leave a residue that depends on their
    // phase: measured max 0.107, rms well under it. Nearest keeps the full ±0.5 (aliasing).
    EXPECT_LT(devArea, 0.15);
    EXPECT_LT(rmsArea, 0.05);
    EXPECT_GT(devNearest, 0.4);
}

// Against OpenEXR's own sample maps: our latlong → cube reproduces OpenEXR's cube of the same
// scene. The maps disagree by half a texel in where texel centres sit (docs/design.md, layouts
// and texel centres), so the bound is on the tonemapped mean absolute difference (a mirrored or
// rotated face gives ~0.1).
double tonemappedMeanAbs(const Image& a, const Image& b) {
    double sum = 0;
    size_t n = 0;
    const auto tone = [](double x) { x = std::max(0.0, x); return std::pow(x / (1 + x), 1 / 2.2); };
    for (size_t i = 0; i < a.pixelCount(); ++i)
        for (int c = 0; c < 3; ++c) {
            sum += std::abs(tone(a.pixels[i * a.channels + c]) - tone(b.pixels[i * b.channels + c]));
            ++n;
        }
    return sum / double(n);
}

// OpenEXR's latlong → cube against their cube, from `dir` (openexr/), bounds on the tonemapped
// mean absolute difference per scene.
void latLongToCubeMatchesTheirCube(const std::string& dir, double kernerBound, double orientationBound) {
    for (const char* scene : {"Kerner", "Orientation"}) {
        const std::string base = std::string(scene) == "Kerner" ? "KernerEnv" : "Orientation";
        auto ll = readImage(dir + base + "LatLong.exr");
        auto cube = readImage(dir + base + "Cube.exr");
        ASSERT_TRUE(ll.ok()) << ll.message();
        ASSERT_TRUE(cube.ok()) << cube.message();
        ASSERT_EQ(ll->info.layoutAttribute, Layout::LatLong);
        ASSERT_EQ(cube->info.layoutAttribute, Layout::CubeStrip);
        auto src = make(Layout::LatLong, ll->image.width, ll->image.height);
        auto dst = make(Layout::CubeStrip, cube->image.width, cube->image.height);
        auto out = resample(ll->image, *src, *dst, ResampleOptions{.filter = Filter::Area});
        ASSERT_TRUE(out.ok());
        const double mae = tonemappedMeanAbs(*out, cube->image);
        const CompareResult e = compareSameLayout(*out, cube->image, *dst);
        // A mirrored or rotated face would give differences of order 0.1.
        std::printf("%s latlong %d×%d → cube vs OpenEXR's cube: tonemapped MAE %.4f, rel RMSE %.4f\n", scene,
                    ll->image.width, ll->image.height, mae, e.all.relRmse);
        EXPECT_LT(mae, std::string(scene) == "Kerner" ? kernerBound : orientationBound);
    }
}

TEST(OpenExrSamples, LatLongToCubeMatchesTheirCube) {
    // The copies 4× smaller: measured Kerner 0.0039, Orientation 0.0077 (the half texel is a
    // larger share of the small map's thin lines). Every face mirrored gives 0.081 / 0.011,
    // Kerner's ±X faces swapped 0.043. The Orientation map is mostly white, so its mean hardly
    // sees two faces swapped (0.0080): Kerner is the check of face order.
    latLongToCubeMatchesTheirCube(test::testData("openexr/"), 0.005, 0.01);
}

TEST(OpenExrSamplesFullSize, LatLongToCubeMatchesTheirCube) {
    SPHMAP_NEEDS_EXTRA_DATA();
    // Measured here: Kerner 0.0040 (bilinear 0.0039, nearest 0.0061), Orientation 0.0056.
    // docs/design.md (error budgets) expects ≈ 0.002; the rest is the half texel by which
    // ImfEnvmap's edge-centred rule differs from ours in both files, the latlong's columns and
    // the cube's faces. Every face mirrored gives 0.084 / 0.018 (so Orientation's bound is 0.01,
    // not the 0.02 it was).
    latLongToCubeMatchesTheirCube(test::extraDataDir() + "/openexr/", 0.005, 0.01);
}

} // namespace

// A source whose projection maps some directions outside its image (a mirror ball half out of
// the photo) has no data there: the output marks them with alpha 0 instead of smearing the
// clamped border across them.
#include "sphmap/mirror_ball.h"
namespace {
TEST(Resample, PositionsOutsideTheSourceHaveNoData) {
    // A 200×200 photo of a ball of radius 80 centred at (180, 100): its right part is cut off.
    const auto ball = MirrorBallPhoto::orthographic(200, 200, Vec2(180, 100), 80);
    Image photo(200, 200, 3, 0.0f);
    for (int y = 0; y < 200; ++y)
        for (int x = 0; x < 200; ++x)
            for (int c = 0; c < 3; ++c) photo.at(x, y)[c] = x == 199 ? 100.0f : 1.0f;  // a bright border column
    auto ll = make(Layout::LatLong, 128, 64);
    for (Filter f : {Filter::Bilinear, Filter::Area}) {
        auto out = resample(photo, ball, *ll, ResampleOptions{.filter = f, .addAlpha = true});
        ASSERT_TRUE(out.ok()) << out.message();
        ASSERT_EQ(out->channels, 4);
        size_t unseen = 0, smeared = 0;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 128; ++x) {
                const float* v = out->at(x, y);
                if (v[3] == 0.0f) ++unseen;
                if (v[3] == 1.0f && v[0] > 50.0f) ++smeared;  // full alpha yet only the border's value
            }
        // The cut-off part is about a quarter of the disc's area, so of the sphere (equal-area).
        EXPECT_GT(unseen, 64u * 128u / 10) << filterName(f);
        EXPECT_LT(smeared, 64u * 128u / 100) << filterName(f);
    }
}
} // namespace
