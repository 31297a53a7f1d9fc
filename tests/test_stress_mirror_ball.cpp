// Numerical stress of the mirror-ball photo projection near its limits (issue 6): β from
// telephoto (0.01°) to close-up (60°), the ball on and off the optical axis, touching the image
// border and partly out of frame; random directions, directions grazing the blind cone, pixels
// on the silhouette ± 1e-12. Checks: no NaN/Inf; a position only inside the image, and exactly
// for the directions whose mirror point the frame holds (against the same ball in a frame large
// enough for all of it); every mapped direction maps back, the grazing ones included; round trip
// bounded inside the disc and, with its own bound, on the silhouette. One summary line per case.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "sphmap/mirror_ball.h"

using namespace sphmap;

namespace {

bool finite3(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
double angleBetween(const Vec3& a, const Vec3& b) { return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)); }

TEST(StressMirrorBall, BetaFromTelephotoToCloseUpOnAndOffAxis) {
    const int W = 1024, H = 768;
    const double deg = M_PI / 180;
    long allCases = 0, allFailures = 0;
    struct Setup {
        double betaDeg, offAxisDeg, shiftPx;  // shiftPx moves the ball toward the right border
        const char* what;
    };
    for (const Setup& s : std::vector<Setup>{{0.01, 0, 0, "telephoto"}, {0.5, 0, 0, "long lens"}, {2.9, 0, 0, "50 mm at 1 m"},
                                             {11.5, 0, 0, "k = 5"}, {30, 0, 0, "close-up k = 2"}, {60, 0, 0, "k = 1.15"},
                                             {2.9, 20, 0, "20° off axis"}, {11.5, 10, 0, "k = 5, 10° off axis"}}) {
        PinholeCamera cam;
        cam.focalPx = 900;
        cam.principalPoint = Vec2(0.5 * W, 0.5 * H);
        BallCone cone;
        cone.axis = glm::normalize(Vec3(std::sin(s.offAxisDeg * deg), 0, -std::cos(s.offAxisDeg * deg)));
        cone.betaRad = s.betaDeg * deg;
        const MirrorBallPhoto ball = MirrorBallPhoto::perspective(W, H, cam, cone);
        // The same ball in a frame S px larger on every side (principal point shifted by S):
        // it holds the whole ball for every setup here (the widest, β = 60°, reaches
        // 900·tan 60° = 1559 px from the principal point).
        const double S = 4096;
        const PinholeCamera bigCam{cam.focalPx, cam.principalPoint + Vec2(S)};
        const MirrorBallPhoto whole = MirrorBallPhoto::perspective(W + 2 * int(S), H + 2 * int(S), bigCam, cone);
        const BallOutline o = outlineFromCone(cone, cam);
        long cases = 0, failures = 0, mapped = 0, outOfFrame = 0, grazing = 0;
        const bool ballFits = o.center.x - o.semiMajor > 0 && o.center.x + o.semiMajor < W && o.center.y - o.semiMajor > 0 &&
                              o.center.y + o.semiMajor < H;
        double worst = 0, worstGrazing = 0;
        auto fail = [&](const std::string& msg) {
            ++failures;
            if (failures <= 5) ADD_FAILURE() << s.what << ": " << msg;
        };
        // Directions: random, plus grazing the blind cone (θ = 180° − β ± small) around the axis
        // from the ball toward the camera.
        std::vector<Vec3> dirs;
        std::mt19937_64 rng(42);
        std::normal_distribution<double> g;
        for (int i = 0; i < 20000; ++i) dirs.push_back(Vec3(g(rng), g(rng), g(rng)));
        const Vec3 toCamera = -cone.axis;
        const Vec3 e1 = glm::normalize(glm::cross(toCamera, Vec3(0, 1, 0)));
        const Vec3 e2 = glm::cross(toCamera, e1);
        const size_t firstGrazing = dirs.size();
        for (double dTheta : {-1e-3, -1e-6, -1e-9, 0.0, 1e-9, 1e-6, 1e-3})
            for (int k = 0; k < 16; ++k) {
                const double theta = M_PI - cone.betaRad + dTheta, phi = 2 * M_PI * k / 16;
                dirs.push_back(std::cos(theta) * toCamera + std::sin(theta) * (std::cos(phi) * e1 + std::sin(phi) * e2));
            }
        const size_t endGrazing = dirs.size();
        dirs.push_back(toCamera);
        dirs.push_back(-toCamera);
        for (size_t i = 0; i < dirs.size(); ++i) {
            const Vec3& d = dirs[i];
            const bool isGrazing = i >= firstGrazing && i < endGrazing;
            ++cases;
            const auto px = ball.dirToPixel(d);
            const auto pw = whole.dirToPixel(d);
            if (pw && !(std::isfinite(pw->x) && std::isfinite(pw->y))) {
                fail("dirToPixel gave a non-finite position");
                continue;
            }
            if (!pw) {  // the blind cone
                if (px) fail("a blind-cone direction got a pixel in the smaller frame");
                if (!ball.inBlindCone(d) && angleBetween(glm::normalize(d), toCamera) < M_PI - cone.betaRad - 1e-9)
                    fail("a direction outside the blind cone has no position");
                continue;
            }
            const Vec2 expected = *pw - Vec2(S);
            const bool held = expected.x >= 0 && expected.y >= 0 && expected.x <= W && expected.y <= H;
            if (!held) {
                // The Projection contract: empty when the direction has no texel (the mirror
                // point is out of frame; only when the ball does not fit).
                ++outOfFrame;
                if (ballFits) fail("a ball that fits the frame has a mirror point outside it");
                if (px) fail("dirToPixel gave a position outside the image");
                continue;
            }
            if (!px) {
                fail("a direction whose mirror point is in the frame has no position");
                continue;
            }
            if (!(std::isfinite(px->x) && std::isfinite(px->y))) {
                fail("dirToPixel gave a non-finite position");
                continue;
            }
            // The same arithmetic up to the shift by S: rounding of positions ~5000 px.
            if (!(glm::length(*px - expected) < 1e-9)) fail("the frame changed the position");
            ++mapped;
            const auto back = ball.pixelToDir(*px);
            if (!back) {
                // Grazing directions land on the silhouette; pixelToDir takes 1e-9 of the
                // radius past it as on it, so that rounding there is not "outside the ball".
                fail(std::string(isGrazing ? "a grazing" : "a") + " mapped direction has no way back (normalised radius " +
                     std::to_string(o.normalizedRadius(*px) - 1) + " past the outline)");
                continue;
            }
            if (!finite3(*back)) {
                fail("pixelToDir gave a non-finite direction");
                continue;
            }
            const double err = angleBetween(glm::normalize(d), *back);
            if (isGrazing) {
                ++grazing;
                worstGrazing = std::max(worstGrazing, err);
                // On the silhouette dθ/dρ → ∞: a rounding δρ of the normalised radius (~1e-16·k
                // for the ray's |C × d|) becomes up to 2·√(2δρ) rad, 2e-6 rad at the telephoto's
                // k = 5730 (measured worst 1e-6 there, ≤ 2e-7 for k ≤ 115); 1e-5 rad is that
                // bound for δρ = 1.25e-11, 20× the telephoto's rounding.
                if (!(err < 1e-5)) fail("grazing round trip off by " + std::to_string(err) + " rad");
            } else if (o.normalizedRadius(*px) < 0.999) {
                // Away from the silhouette, where θ(ρ) is smooth.
                worst = std::max(worst, err);
                // The mirror-point root is solved to ~1e-12 in the bracket; the remaining error is
                // the pixel → ray → reflection chain in double: 1e-7 rad allows ~100× its amplification.
                if (!(err < 1e-7)) fail("round trip off by " + std::to_string(err) + " rad");
            }
        }
        // Pixels on the silhouette ± 1e-12 of the radius, and far outside: finite or empty.
        for (int k = 0; k < 64; ++k)
            for (double f : {1 - 1e-12, 1.0, 1 + 1e-12, 2.0, 1e6}) {
                ++cases;
                const double a = 2 * M_PI * k / 64;
                const Vec2 c = o.center + (o.pointAt(a) - o.center) * f;
                const auto dir = ball.pixelToDir(c);
                if (dir && (!finite3(*dir) || std::abs(glm::length(*dir) - 1) > 1e-9)) fail("silhouette pixel gave a bad direction");
                const Vec3 ext = ball.pixelToDirExtended(c);
                if (!finite3(ext)) fail("extended direction not finite");
            }
        std::printf("stress mirror ball %-22s β %6.2f°: %ld cases (%ld mapped), %ld failures, worst round trip %.3g rad; "
                    "%ld grazing directions mapped and back, worst %.3g rad; %ld mirror points out of frame (empty)%s\n",
                    s.what, s.betaDeg, cases, mapped, failures, worst, grazing, worstGrazing, outOfFrame,
                    ballFits ? "" : " (ball partly out of frame)");
        EXPECT_EQ(failures, 0);
        allCases += cases;
        allFailures += failures;
    }
    std::printf("stress mirror ball: %ld cases, %ld failures\n", allCases, allFailures);
}

} // namespace
