// bench_crop: detection and unwarp time for a 4k and a 12 MP photo, beside the error figures of
// the POV-Ray renders (direction-encoding render: degrees; Venice render: detected circle).
// Run from the repository root: build*/bin/bench_crop [threads]
// The renders are the repository's (data/renders); the 4k and 12 MP photos
// are full-size ones, read from $SPHMAP_EXTRA_DATA/photos (else the CMake option
// SPHMAP_EXTRA_DATA); without either the photo figures are skipped, and it says so.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <numbers>
#include <string>
#include <vector>

#include "sphmap/detect.h"
#include "sphmap/io.h"
#include "sphmap/mirror_ball.h"
#include "sphmap/parallel.h"
#include "sphmap/resample.h"

using namespace sphmap;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;
using Clock = std::chrono::steady_clock;

std::string envOr(const char* name, const char* fallback) {
    const char* v = std::getenv(name);
    return v && *v ? v : fallback;
}
#ifdef SPHMAP_EXTRA_DATA
const std::string kExtra = envOr("SPHMAP_EXTRA_DATA", SPHMAP_EXTRA_DATA);
#else
const std::string kExtra = envOr("SPHMAP_EXTRA_DATA", "");
#endif
#ifdef SPHMAP_SOURCE_DIR
const std::string kSource = SPHMAP_SOURCE_DIR;
#else
const std::string kSource = envOr("SPHMAP_SOURCE_DIR", ".");
#endif
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
// Process CPU time: on a shared, loaded machine the wall time says little.
double cpuNow() { return double(std::clock()) / CLOCKS_PER_SEC; }
double angleBetween(const Vec3& a, const Vec3& b) { return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)); }

void photo(const std::string& name, Vec2 measuredCentre, double measuredR, int threads) {
    const std::string path = kExtra + "/photos/" + name;
    auto t = Clock::now();
    auto in = readImage(path);
    if (!in) {
        std::printf("%s: %s\n", name.c_str(), in.message().c_str());
        return;
    }
    const double readS = since(t);
    t = Clock::now();
    double c0 = cpuNow();
    auto det = detectBall(in->image);
    const double detectS = since(t), detectCpu = cpuNow() - c0;
    if (!det) {
        std::printf("%s: %s\n", name.c_str(), det.message().c_str());
        return;
    }
    const double err = std::max(glm::length(det->outline.center - measuredCentre), std::abs(det->outline.meanRadius() - measuredR)) /
                       (2 * measuredR);
    // Unwarp with the measured circle (the detection may be unsure), 40° field of view assumed.
    const PinholeCamera cam{0.5 * in->image.width / std::tan(20 * kDeg), Vec2(0.5 * in->image.width, 0.5 * in->image.height)};
    const auto cone = coneFromOutline(BallOutline::circle(measuredCentre, measuredR), cam);
    const auto ball = MirrorBallPhoto::perspective(in->image.width, in->image.height, cam, *cone);
    auto ll = makeProjection(Layout::LatLong, 2048, 1024);
    std::printf("%-20s %5d×%-5d (%.1f MP) read %.2f s, detect %.2f s wall / %.2f s CPU (conf %.2f, off %.2f %% of D)\n",
                name.c_str(), in->image.width, in->image.height, in->image.pixelCount() / 1e6, readS, detectS, detectCpu,
                det->confidence, 100 * err);
    for (Filter f : {Filter::Bilinear, Filter::Bicubic, Filter::Area}) {
        ResampleOptions ro;
        ro.filter = f;
        ro.addAlpha = true;
        ro.threads = threads;
        t = Clock::now();
        c0 = cpuNow();
        auto out = resample(in->image, ball, **ll, ro);
        const double s = since(t), cpu = cpuNow() - c0;
        std::printf("    unwarp → latlong 2048×1024, %-8s %.3f s wall / %.3f s CPU (%.0f ns CPU per texel); detect + unwarp %.2f s "
                    "wall, %.2f s CPU\n",
                    std::string(filterName(f)).c_str(), s, cpu, cpu * 1e9 / (2048.0 * 1024), detectS + s, detectCpu + cpu);
    }
}

void renderErrors(int threads) {
    auto in = readImage(kSource + "/data/renders/direction_k5_fov30.exr");
    auto venice = readImage(kSource + "/data/renders/venice_persp_povray.exr");
    if (!in || !venice) {
        std::printf("renders missing\n");
        return;
    }
    const PinholeCamera cam{256.0 / std::tan(15 * kDeg), Vec2(256, 256)};
    auto t = Clock::now();
    auto det = detectBall(venice->image);
    const double detS = since(t);
    if (!det) {
        std::printf("render: %s\n", det.message().c_str());
        return;
    }
    const double trueR = 256.0 * std::tan(std::asin(0.2)) / std::tan(15 * kDeg);  // 195.02 px
    std::printf("render 512², R = %.2f px: detected centre off %.3f px, radius off %+.3f px (%.3f s)\n", trueR,
                glm::length(det->outline.center - Vec2(256, 256)), det->outline.meanRadius() - trueR, detS);
    struct Case {
        const char* what;
        MirrorBallPhoto ball;
    };
    const Case cases[] = {
        {"perspective, true circle   ", MirrorBallPhoto::perspective(512, 512, cam, BallCone{Vec3(0, 0, -1), std::asin(0.2)})},
        {"perspective, detected      ", MirrorBallPhoto::perspective(512, 512, cam, *coneFromOutline(det->outline, cam))},
        {"orthographic, true circle  ", MirrorBallPhoto::orthographic(512, 512, Vec2(256, 256), 195)},
    };
    auto ll = makeProjection(Layout::LatLong, 612, 306);
    for (const auto& c : cases) {
        ResampleOptions ro;
        ro.filter = Filter::Area;
        ro.addAlpha = true;
        ro.threads = threads;
        t = Clock::now();
        auto out = resample(in->image, c.ball, **ll, ro);
        const double s = since(t);
        std::vector<double> e;
        for (int y = 0; y < 306; ++y)
            for (int x = 0; x < 612; ++x) {
                const Vec3 d = *(*ll)->pixelToDir(Vec2(x + 0.5, y + 0.5));
                if (angleBetween(d, Vec3(0, 0, 1)) > 150 * kDeg) continue;
                const float* v = out->at(x, y);
                if (v[3] < 1) continue;
                const Vec3 got = safeNormalize(Vec3((v[0] - 0.5) / 0.45, (v[1] - 0.5) / 0.45, -(v[2] - 0.5) / 0.45));
                e.push_back(angleBetween(got, d) / kDeg);
            }
        std::sort(e.begin(), e.end());
        std::printf("    %s direction error within 150° of +z: median %.4f°, p95 %.4f°   (unwarp 612×306 %.3f s)\n", c.what,
                    e[e.size() / 2], e[e.size() * 95 / 100], s);
    }
}

} // namespace

int main(int argc, char** argv) {
    const int threads = argc > 1 ? std::atoi(argv[1]) : 0;
    std::printf("bench_crop, %d threads\n", threads ? threads : defaultThreadCount());
    renderErrors(threads);
    if (kExtra.empty()) {
        std::printf("photos (lamp.jpg 4k, postbank.jpg 12 MP): skipped, they are full-size data: set SPHMAP_EXTRA_DATA "
                    "to the folder that holds photos/ (tests/data/SOURCES.md)\n");
        return 0;
    }
    photo("lamp.jpg", Vec2(2061, 2068.5), 0.25 * (3832 + 3835), threads);       // 4k (4096²)
    photo("postbank.jpg", Vec2(1913, 1545), 0.25 * (2208 + 2198), threads);     // 12 MP (4160×3120)
    return 0;
}
