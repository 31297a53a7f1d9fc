// Ball detection on the generated corpus (tests/corpus): photos with a known ball and camera
// made by a ray tracer that shares no code with MirrorBallPhoto. The default run takes a
// small corpus (seed 2, not the seed the detector was tuned on); bench_crop_corpus runs the
// several hundred cases the figures in docs/crop.md come from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "crop_corpus.h"
#include "sphmap/detect.h"
#include "test_support.h"

using namespace sphmap;

namespace {

constexpr double kPi = std::numbers::pi;

// The corpus's truth comes from the cone's conic; the library's outlineFromCone from the
// generators in the plane of the two axes. Two derivations of one ellipse: they agree to
// rounding (1e-6 px on balls of 10–3000 px).
TEST(CropCorpus, SilhouetteConicAgreesWithOutlineFromCone) {
    std::mt19937_64 g(7);
    std::uniform_real_distribution<double> u(0, 1);
    double worst = 0;
    for (int i = 0; i < 500; ++i) {
        const double hfov = 8 + 82 * u(g), W = 1000;
        const PinholeCamera cam{0.5 * W / std::tan(0.5 * hfov * kPi / 180), Vec2(500, 350)};
        const double k = 1.3 + 38.7 * u(g);
        const double off = (0.4 * hfov) * u(g) * kPi / 180, az = 2 * kPi * u(g);
        const Vec3 axis(std::sin(off) * std::cos(az), std::sin(off) * std::sin(az), -std::cos(off));
        const BallCone cone{axis, std::asin(1 / k)};
        const BallOutline a = corpus::silhouette(cam, axis, cone.betaRad), b = outlineFromCone(cone, cam);
        worst = std::max({worst, glm::length(a.center - b.center), std::abs(a.semiMajor - b.semiMajor), std::abs(a.semiMinor - b.semiMinor)});
        if (a.semiMajor - a.semiMinor > 1e-3) {
            const double dAng = std::abs(std::remainder(a.angleRad - b.angleRad, kPi));
            EXPECT_LT(dAng, 1e-6) << "case " << i;
        }
    }
    EXPECT_LT(worst, 1e-6);
}

// The rendered ball covers the truth's area: the sum of the rays' hits over the photo (8×8 per
// pixel) against π·a·b, and their centroid against the centre: a truth 0.1 px off in radius on
// these 30–200 px balls would miss the area by 0.1–0.7 %.
TEST(CropCorpus, RenderedBallMatchesItsTruth) {
    const auto envs = corpus::builtinEnvironments("");
    corpus::CorpusOptions opt;
    opt.seed = 2;
    opt.minSide = 300;
    opt.maxSide = 400;
    opt.scratchDir = test::scratch("corpus_truth");
    for (int i = 0; i < 6; ++i) {
        const corpus::Case c = corpus::makeCase(envs, opt, i);
        if (c.inFrame < 0.999) continue;
        // Count hits with the case's own camera and cone, independently of its image.
        const double f = c.camera.focalPx, k = c.distanceRadii;
        const Vec3 C = glm::normalize(c.cone.axis) * k;
        double hits = 0;
        Vec2 centroid(0.0);
        const int n = 16;
        const double x0 = c.truth.center.x - c.truth.semiMajor - 2, x1 = c.truth.center.x + c.truth.semiMajor + 2;
        const double y0 = c.truth.center.y - c.truth.semiMajor - 2, y1 = c.truth.center.y + c.truth.semiMajor + 2;
        for (int y = int(std::floor(y0)); y < int(std::ceil(y1)); ++y)
            for (int x = int(std::floor(x0)); x < int(std::ceil(x1)); ++x)
                for (int j = 0; j < n; ++j)
                    for (int i2 = 0; i2 < n; ++i2) {
                        const double px = x + (i2 + 0.5) / n, py = y + (j + 0.5) / n;
                        const Vec3 d = glm::normalize(Vec3((px - c.camera.principalPoint.x) / f, -(py - c.camera.principalPoint.y) / f, -1.0));
                        const double b = glm::dot(d, C);
                        if (b > 0 && b * b - (k * k - 1) >= 0) {
                            hits += 1.0 / (n * n);
                            centroid += Vec2(px, py) / double(n * n);
                        }
                    }
        const double area = kPi * c.truth.semiMajor * c.truth.semiMinor;
        // Sampling error of 16×16 per pixel on a curve: well under 1e-3 of the area here.
        EXPECT_NEAR(hits / area, 1.0, 1e-3) << c.describe();
        // An ellipse's centroid is its centre.
        EXPECT_LT(glm::length(centroid / hits - c.truth.center), 0.01) << c.describe();
    }
}

} // namespace

namespace {

// Detection as `sphmap crop --hfov` runs it, on 30 cases of seed 2 at 480–800 px (the detector's
// thresholds were chosen on seed 1). Prints the figures; the bounds are today's measured
// figures with a margin (a regression guard, not the targets of 95 % and 0.5 %, which
// are not met: docs/crop.md gives the full corpus's figures, from bench_crop_corpus).
TEST(CropCorpus, DetectionOnAnUnseenCorpus) {
    auto envs = corpus::builtinEnvironments(SPHMAP_SOURCE_DIR);
    corpus::CorpusOptions opt;
    opt.seed = 2;
    opt.minSide = 480;
    opt.maxSide = 800;
    opt.scratchDir = test::scratch("corpus_detect");
    int n = 0, contrast = 0, within = 0, wrong = 0, refused = 0;
    for (int i = 0; i < 30; ++i) {
        const corpus::Case c = corpus::makeCase(envs, opt, i);
        DetectOptions dopt;
        dopt.camera = c.camera;
        auto det = detectBall(c.photo, dopt);
        ++n;
        const bool accepted = det.ok() && det->confidence >= 0.5;
        const double e = det.ok() ? corpus::outlineError(det->outline, c.truth).worst() : 1e9;
        if (!accepted) ++refused;
        if (accepted && e > 1.0) {
            ++wrong;
            std::printf("confidently wrong: %s: off %.2f px, confidence %.2f\n", c.describe().c_str(), e, det->confidence);
        }
        if (c.rimContrast >= 0.4) {
            ++contrast;
            within += accepted && e <= 0.25;
        }
    }
    std::printf("corpus seed 2, %d cases: within 0.25 px on %d of the %d with rim contrast >= 40 %%; %d confidently wrong (> 1 px); "
                "%d refused\n", n, within, contrast, wrong, refused);
    ASSERT_GT(contrast, 20);
    EXPECT_GE(double(within) / contrast, 0.12);  // measured 5 of 28 (0.18)
    EXPECT_LE(wrong, 3);  // measured 1
}

} // namespace
