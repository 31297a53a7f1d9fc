// Numerical stress of the mirror-ball photo projection near its limits (issue 6): β from
// telephoto (0.01°) to close-up (60°), the ball on and off the optical axis, touching the image
// border and partly out of frame; random directions, directions grazing the blind cone, pixels
// on the silhouette ± 1e-12. Checks: no NaN/Inf, pixels inside the image, round trip bounded
// away from the silhouette. One summary line per case.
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
        const BallOutline o = outlineFromCone(cone, cam);
        long cases = 0, failures = 0, mapped = 0, rimNoWayBack = 0, outOfFrame = 0;
        const bool ballFits = o.center.x - o.semiMajor > 0 && o.center.x + o.semiMajor < W && o.center.y - o.semiMajor > 0 &&
                              o.center.y + o.semiMajor < H;
        double worst = 0;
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
        for (double dTheta : {-1e-3, -1e-6, -1e-9, 0.0, 1e-9, 1e-6, 1e-3})
            for (int k = 0; k < 16; ++k) {
                const double theta = M_PI - cone.betaRad + dTheta, phi = 2 * M_PI * k / 16;
                dirs.push_back(std::cos(theta) * toCamera + std::sin(theta) * (std::cos(phi) * e1 + std::sin(phi) * e2));
            }
        dirs.push_back(toCamera);
        dirs.push_back(-toCamera);
        for (const Vec3& d : dirs) {
            ++cases;
            const auto px = ball.dirToPixel(d);
            if (!px) continue;  // the blind cone, or outside the frame
            if (!std::isfinite(px->x) || !std::isfinite(px->y)) {
                fail("dirToPixel gave a non-finite position");
                continue;
            }
            if (px->x < 0 || px->y < 0 || px->x > W || px->y > H) {
                // The Projection contract says "empty when the direction has no texel": a ball
                // partly out of frame (β = 30°, 60° here: image radius f·tan β > H/2) breaks it.
                // Counted and listed in docs/reliability.md; a failure when the ball fits.
                if (ballFits) fail("dirToPixel gave a position outside the image");
                else ++outOfFrame;
                continue;
            }
            ++mapped;
            const auto back = ball.pixelToDir(*px);
            if (back && !finite3(*back)) {
                fail("pixelToDir gave a non-finite direction");
                continue;
            }
            if (!back) {
                // Directions grazing the blind cone map onto the silhouette, where pixelToDir
                // may say "outside": counted (docs/reliability.md), a failure only well inside.
                if (o.normalizedRadius(*px) < 0.999) fail("a mapped direction inside the disc has no way back");
                else ++rimNoWayBack;
                continue;
            }
            // Away from the silhouette (normalised radius < 0.999), where θ(ρ) is smooth.
            if (o.normalizedRadius(*px) < 0.999) {
                const double err = angleBetween(glm::normalize(d), *back);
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
        std::printf("stress mirror ball %-22s β %6.2f°: %ld cases (%ld mapped), %ld failures, worst round trip %.3g rad, "
                    "%ld grazing directions mapped onto the silhouette with no way back, %ld positions outside the frame%s\n",
                    s.what, s.betaDeg, cases, mapped, failures, worst, rimNoWayBack, outOfFrame, ballFits ? "" : " (ball partly out of frame)");
        EXPECT_EQ(failures, 0);
        allCases += cases;
        allFailures += failures;
    }
    std::printf("stress mirror ball: %ld cases, %ld failures\n", allCases, allFailures);
}

} // namespace
