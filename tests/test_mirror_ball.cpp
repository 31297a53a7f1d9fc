// The mirror-ball photo projection against its own geometry: round trips, the law of
// reflection, the blind cone, the silhouette ellipse, the fixed point's failure for close-ups,
// solid angles, and the orthographic model's error (docs/design.md, mirror-ball geometry).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "sphmap/mirror_ball.h"

using namespace sphmap;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

double angleBetween(const Vec3& a, const Vec3& b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

Vec3 randomDir(std::mt19937& rng) {
    std::normal_distribution<double> n;
    return safeNormalize(Vec3(n(rng), n(rng), n(rng)));
}

// A camera looking at a ball of distance k (radii) whose centre is `offAxisDeg` off the optical
// axis, toward the upper right of the image; principal point at the image's centre. With
// hfovDeg = 0 the field of view is the narrowest that keeps the whole ball in the frame with 10 %
// to spare (the cone's widest ray at offAxis + β off axis, so dirToPixel maps every direction
// outside the blind cone); a given hfovDeg may crop the ball (dirToPixel is then empty there).
double fittingHfovDeg(double k, double offAxisDeg) {
    const double reach = offAxisDeg * kDeg + std::asin(1.0 / k);  // < 90° for every case here
    return 2.0 * std::atan(1.1 * std::tan(reach)) / kDeg;
}

MirrorBallPhoto makeBall(double k, double offAxisDeg, int size = 1024, double hfovDeg = 0) {
    if (hfovDeg == 0) hfovDeg = fittingHfovDeg(k, offAxisDeg);
    PinholeCamera cam;
    cam.focalPx = 0.5 * size / std::tan(0.5 * hfovDeg * kDeg);
    cam.principalPoint = Vec2(0.5 * size, 0.5 * size);
    const double a = offAxisDeg * kDeg;
    const Vec3 axis = safeNormalize(Vec3(std::sin(a) * 0.8, std::sin(a) * 0.6, -std::cos(a)));
    return MirrorBallPhoto::perspective(size, size, cam, BallCone{axis, std::asin(1.0 / k)});
}

bool insideImage(const Projection& p, const Vec2& q) { return q.x >= 0 && q.y >= 0 && q.x <= p.width() && q.y <= p.height(); }

struct Case {
    double k, offAxisDeg;
};
const Case kCases[] = {{1.3, 0}, {2, 0}, {5, 0}, {20, 0}, {2, 12}, {5, 10}, {50, 15}};

TEST(MirrorBall, PixelToDirToPixelRoundTrip) {
    std::mt19937 rng(1);
    for (const auto& c : kCases) {
        const auto ball = makeBall(c.k, c.offAxisDeg);
        const BallOutline& o = ball.outline();
        std::uniform_real_distribution<double> u(-1, 1);
        int tested = 0;
        double worst = 0;
        while (tested < 2000) {
            const Vec2 p = o.center + Vec2(u(rng), u(rng)) * o.semiMajor;
            // Stay off the last 0.1 % of the radius, where dθ/dρ → ∞ amplifies rounding.
            if (o.normalizedRadius(p) > 0.999) continue;
            const auto d = ball.pixelToDir(p);
            ASSERT_TRUE(d.has_value()) << "k " << c.k << " pixel " << p.x << "," << p.y;
            const auto q = ball.dirToPixel(*d);
            ASSERT_TRUE(q.has_value());
            worst = std::max(worst, glm::length(*q - p));
            ++tested;
        }
        // Double-precision root finding; 1e-6 px is far below any use.
        EXPECT_LT(worst, 1e-6) << "k " << c.k << " off-axis " << c.offAxisDeg;
    }
}

TEST(MirrorBall, DirToPixelToDirRoundTripAndBlindCone) {
    std::mt19937 rng(2);
    for (const auto& c : kCases) {
        const auto ball = makeBall(c.k, c.offAxisDeg);
        const double beta = ball.blindConeHalfAngle();
        EXPECT_NEAR(beta, std::asin(1.0 / c.k), 1e-15);
        double worst = 0;
        int blind = 0, seen = 0;
        for (int i = 0; i < 20000; ++i) {
            const Vec3 r = randomDir(rng);
            const double theta = angleBetween(r, ball.towardCamera());
            const auto p = ball.dirToPixel(r);
            if (theta > kPi - beta + 1e-9) {
                EXPECT_FALSE(p.has_value()) << "a blind-cone direction got a pixel";
                EXPECT_TRUE(ball.inBlindCone(r));
                ++blind;
                continue;
            }
            EXPECT_FALSE(ball.inBlindCone(r));
            ASSERT_TRUE(p.has_value());
            if (theta > kPi - beta - 1e-3) continue;  // the rim: dθ/dρ → ∞
            const auto back = ball.pixelToDir(*p);
            ASSERT_TRUE(back.has_value());
            worst = std::max(worst, angleBetween(*back, r));
            ++seen;
        }
        // Within 1e-3 rad of the rim dθ/dρ is large; 1e-8 rad is still far below any use.
        EXPECT_LT(worst, 1e-8) << "k " << c.k;
        // The blind cone covers 2π(1 − cos β) of 4π: its share of random directions.
        const double expected = 0.5 * (1 - std::cos(beta));
        EXPECT_NEAR(double(blind) / 20000, expected, 4 * std::sqrt(expected / 20000) + 1e-4) << "k " << c.k;
        EXPECT_GT(seen, 1000);
    }
}

TEST(MirrorBall, DirToPixelIsEmptyWhereTheMirrorPointIsOutOfFrame) {
    // The Projection contract: dirToPixel is empty when the direction has no texel. A ball
    // partly out of the photo (k = 2, 12° off axis, 40° field: the ball reaches 42° off axis)
    // and an orthographic ball over the right border, each against the same ball in a frame
    // S px larger on every side (same camera, principal point shifted by S), which holds it
    // whole: the small frame's answer is the large one's less S where that lies in the small
    // frame, empty elsewhere.
    const double S = 4096;
    const PinholeCamera cam{0.5 * 1024 / std::tan(20 * kDeg), Vec2(512, 384)};
    const double a = 12 * kDeg;
    const BallCone cone{safeNormalize(Vec3(std::sin(a) * 0.8, std::sin(a) * 0.6, -std::cos(a))), std::asin(1 / 2.0)};
    const PinholeCamera bigCam{cam.focalPx, cam.principalPoint + Vec2(S)};
    const MirrorBallPhoto perspective = MirrorBallPhoto::perspective(1024, 768, cam, cone);
    const MirrorBallPhoto perspectiveWhole = MirrorBallPhoto::perspective(1024 + 2 * int(S), 768 + 2 * int(S), bigCam, cone);
    const MirrorBallPhoto ortho = MirrorBallPhoto::orthographic(1024, 768, Vec2(1000, 400), 300);
    const MirrorBallPhoto orthoWhole = MirrorBallPhoto::orthographic(1024 + 2 * int(S), 768 + 2 * int(S), Vec2(1000 + S, 400 + S), 300);
    struct Pair {
        const MirrorBallPhoto &part, &whole;
        const char* what;
    };
    for (const Pair& pr : {Pair{perspective, perspectiveWhole, "perspective"}, Pair{ortho, orthoWhole, "orthographic"}}) {
        std::mt19937 rng(7);
        int inFrame = 0, outOfFrame = 0;
        for (int i = 0; i < 20000; ++i) {
            const Vec3 r = randomDir(rng);
            const auto whole = pr.whole.dirToPixel(r);
            const auto part = pr.part.dirToPixel(r);
            if (!whole) {  // the blind cone
                EXPECT_FALSE(part.has_value()) << pr.what;
                continue;
            }
            ASSERT_TRUE(insideImage(pr.whole, *whole)) << pr.what << ": the large frame holds the whole ball";
            const Vec2 expected = *whole - Vec2(S);
            if (insideImage(pr.part, expected)) {
                ASSERT_TRUE(part.has_value()) << pr.what << " at " << expected.x << "," << expected.y;
                // The same arithmetic up to the shift by S: rounding of positions ~5000 px.
                EXPECT_LT(glm::length(*part - expected), 1e-9) << pr.what;
                ++inFrame;
            } else {
                EXPECT_FALSE(part.has_value()) << pr.what << ": " << part->x << "," << part->y << " is outside the image";
                ++outOfFrame;
            }
        }
        // Both sides well represented (measured counts are printed).
        std::printf("%s: %d directions in frame, %d out of frame\n", pr.what, inFrame, outOfFrame);
        EXPECT_GT(inFrame, 1000) << pr.what;
        EXPECT_GT(outOfFrame, 1000) << pr.what;
    }
}

TEST(MirrorBall, ObeysTheLawOfReflection) {
    // At the surface point, the incoming ray, the normal and the outgoing direction are
    // coplanar and make equal angles; the ball's centre reflects back toward the camera.
    std::mt19937 rng(3);
    const PinholeCamera cam{900, Vec2(512, 400)};
    const BallCone cone{safeNormalize(Vec3(0.1, -0.05, -1)), std::asin(1 / 3.0)};
    const auto ball = MirrorBallPhoto::perspective(1024, 800, cam, cone);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 1000; ++i) {
        const Vec2 p = ball.outline().center + Vec2(u(rng), u(rng)) * ball.outline().semiMajor;
        const auto n = ball.normalAt(p);
        if (!n) continue;
        const Vec3 d = cam.rayThrough(p);
        const Vec3 r = *ball.pixelToDir(p);
        EXPECT_NEAR(angleBetween(-d, *n), angleBetween(r, *n), 1e-12);
        EXPECT_NEAR(glm::dot(glm::cross(-d, *n), r), 0.0, 1e-12);
        // The hit point lies on the unit sphere around C = axis·k.
        const Vec3 C = cone.axis * cone.distance();
        const double t = glm::dot(C + *n, d);
        EXPECT_NEAR(glm::length(t * d - C), 1.0, 1e-9);
    }
    // On axis, the silhouette's centre reflects +z (straight back out of the lens).
    const auto onAxis = makeBall(5, 0);
    const Vec3 r0 = *onAxis.pixelToDir(Vec2(512, 512));
    EXPECT_LT(angleBetween(r0, Vec3(0, 0, 1)), 1e-12);
    // A pixel right of the centre reflects toward +x, above it toward +y.
    EXPECT_GT(onAxis.pixelToDir(Vec2(600, 512))->x, 0.1);
    EXPECT_GT(onAxis.pixelToDir(Vec2(512, 420))->y, 0.1);
}

TEST(MirrorBall, SilhouetteIsTheConesEllipse) {
    // The off-axis example of docs/design.md, mirror-ball geometry: f = 8333 px, β = 2.87°, 10°
    // off axis → the ellipse's centre is 3.8 px from the image of the sphere's centre.
    PinholeCamera cam{8333, Vec2(4000, 3000)};
    const double a = 10 * kDeg;
    const BallCone cone{Vec3(std::sin(a), 0, -std::cos(a)), 2.87 * kDeg};
    const BallOutline o = outlineFromCone(cone, cam);
    const Vec2 centreImage = *cam.project(cone.axis);
    EXPECT_NEAR(glm::length(o.center - centreImage), 3.8, 0.05);
    EXPECT_GT(o.semiMajor, o.semiMinor);
    // Every generator of the cone images onto the ellipse.
    const Vec3 e1 = safeNormalize(glm::cross(cone.axis, Vec3(0, 1, 0))), e2 = glm::cross(cone.axis, e1);
    for (int i = 0; i < 64; ++i) {
        const double phi = 2 * kPi * i / 64;
        const Vec3 g = std::cos(cone.betaRad) * cone.axis +
                       std::sin(cone.betaRad) * (std::cos(phi) * e1 + std::sin(phi) * e2);
        EXPECT_NEAR(o.normalizedRadius(*cam.project(g)), 1.0, 1e-9);
    }
    // And the ellipse gives the cone back.
    const auto back = coneFromOutline(o, cam);
    ASSERT_TRUE(back.has_value());
    EXPECT_LT(angleBetween(back->axis, cone.axis), 1e-10);
    EXPECT_NEAR(back->betaRad, cone.betaRad, 1e-10);
    // The projection's texelValid agrees with the outline (centres inside it hit the ball).
    const auto ball = MirrorBallPhoto::perspective(8000, 6000, cam, cone);
    int disagree = 0;
    for (int i = 0; i < 2000; ++i) {
        const double phi = 2 * kPi * i / 2000;
        for (double s : {0.99, 1.01}) {
            const Vec2 p = o.center + s * (o.pointAt(phi) - o.center);
            const bool in = ball.normalAt(p).has_value();
            disagree += in != (s < 1);
        }
    }
    EXPECT_EQ(disagree, 0);
}

TEST(MirrorBall, FixedPointFailsForCloseUpsBracketedRootDoesNot) {
    // The law of reflection in the plane, independently of both solvers: at normal angle a the
    // reflected direction of the ray from the camera at distance k is at angle θ(a).
    const auto thetaOf = [](double k, double a) {
        const Vec2 n(std::cos(a), std::sin(a));
        const Vec2 d = glm::normalize(n - Vec2(k, 0));  // from the camera to the mirror point
        const Vec2 r = d - 2 * glm::dot(d, n) * n;
        return std::atan2(r.y, r.x);
    };
    // Far ball: the fixed point converges (docs/design.md, mirror-ball geometry: ~3 iterations
    // to 1e-5° at k = 20).
    for (double thetaDeg = 5; thetaDeg < 175; thetaDeg += 5) {
        const double th = thetaDeg * kDeg;
        const auto a = mirrorNormalAngle(20, th);
        ASSERT_TRUE(a.has_value());
        EXPECT_NEAR(thetaOf(20, *a), th, 1e-12);
        EXPECT_NEAR(mirrorNormalAngleFixedPoint(20, th, 50), *a, 1e-9) << thetaDeg;
    }
    // Close-ups: the bracketed root satisfies the law of reflection everywhere outside the
    // blind cone. The fixed point slows down as k falls: with 6 iterations (enough for 1e-5° at
    // k = 5) it is off by more than 0.1° at k = 2, and at k = 1.5 it is still degrees off after
    // 50. (docs/design.md says it diverges at k ≈ 2; in this form it converges, slowly — measured
    // worst errors 0.13° after 6 iterations at k = 2, 4.6° after 50 at k = 1.5.)
    for (double k : {2.0, 1.5}) {
        const double beta = std::asin(1 / k);
        double worstFixed6 = 0, worstFixed50 = 0;
        for (double th = 1 * kDeg; th < kPi - beta; th += 1 * kDeg) {
            const auto a = mirrorNormalAngle(k, th);
            ASSERT_TRUE(a.has_value()) << th / kDeg;
            EXPECT_NEAR(thetaOf(k, *a), th, 1e-12) << th / kDeg;
            worstFixed6 = std::max(worstFixed6, std::abs(thetaOf(k, mirrorNormalAngleFixedPoint(k, th, 6)) - th) / kDeg);
            worstFixed50 = std::max(worstFixed50, std::abs(thetaOf(k, mirrorNormalAngleFixedPoint(k, th, 50)) - th) / kDeg);
        }
        if (k == 2.0) EXPECT_GT(worstFixed6, 0.1);
        if (k == 1.5) EXPECT_GT(worstFixed50, 1.0);
    }
    // The blind cone at k = 2 is θ > 150°.
    EXPECT_FALSE(mirrorNormalAngle(2, 151 * kDeg).has_value());
    EXPECT_TRUE(mirrorNormalAngle(2, 149.9 * kDeg).has_value());
}

TEST(MirrorBall, TexelSolidAnglesSumToTheCoverage) {
    for (double k : {2.0, 5.0}) {
        const auto ball = makeBall(k, 0, 256, 60);
        double sum = 0;
        for (int y = 0; y < 256; ++y)
            for (int x = 0; x < 256; ++x) sum += ball.texelSolidAngle(x, y);
        const double cover = ball.coverage();
        EXPECT_NEAR(cover, 2 * kPi * (1 + std::cos(std::asin(1 / k))), 1e-12);
        // The density has an integrable 1/sqrt singularity at the rim that 4×4 Gauss points per
        // texel under-sample; at R ≈ 70–110 px that costs about 1 % (measured 0.4–0.8 %).
        EXPECT_NEAR(sum / cover, 1.0, 0.015) << "k " << k;
    }
}

TEST(MirrorBall, OrthographicIsTheFarLimitAndOffByAboutRhoBeta) {
    // A very far ball (k = 1e5) and the orthographic model of the same circle agree.
    const auto far = makeBall(1e5, 0, 1024, 0.02);
    const BallOutline& o = far.outline();
    const auto ortho = MirrorBallPhoto::orthographic(1024, 1024, o.center, o.semiMajor);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    double worst = 0;
    for (int i = 0; i < 2000; ++i) {
        const Vec2 p = o.center + Vec2(u(rng), u(rng)) * o.semiMajor;
        if (o.normalizedRadius(p) > 0.95) continue;
        worst = std::max(worst, angleBetween(*far.pixelToDir(p), *ortho.pixelToDir(p)));
    }
    // β = 1e-5 rad here: the models differ by ρ·β in this limit (measured 0.97–1.00·ρβ), so at
    // most 0.95·β for ρ ≤ 0.95; 10 % headroom.
    EXPECT_LT(worst, 1.05e-5);

    // At k = 5 (β = 11.5°), the orthographic error at normalised image radius ρ is about ρ·β
    // (docs/design.md, mirror-ball geometry); measured ratio error / (ρ·β) stays within
    // [0.5, 1.5] for ρ in [0.2, 0.95].
    const auto near = makeBall(5, 0, 1024, 40);
    const BallOutline& on = near.outline();
    const auto orthoNear = MirrorBallPhoto::orthographic(1024, 1024, on.center, on.semiMajor);
    const double beta = near.blindConeHalfAngle();
    for (double rho = 0.2; rho <= 0.95; rho += 0.05) {
        const Vec2 p = on.center + Vec2(rho * on.semiMajor, 0);
        const double err = angleBetween(*near.pixelToDir(p), *orthoNear.pixelToDir(p));
        EXPECT_GT(err / (rho * beta), 0.5) << "rho " << rho;
        EXPECT_LT(err / (rho * beta), 1.5) << "rho " << rho;
    }
}

} // namespace
