// bench_convert: time against error for every filter at two sizes, latlong → sphere map, with
// OpenCV's cv::remap on precomputed maps as the baseline in the same process.
//
//   bench_convert [--quick] [--large] [--repeats N] [--filters a,b,...] [--no-cv] [--threads 1,2]
//                 [--random] [--rotate] [--area-samples 64,8,2] [--csv out.csv]
//
// --large: only the 4096×2048 → 2048² case; --filters: a subset (nearest, bilinear, bicubic, area);
// --no-cv: skip the cv::remap baseline (for profiling the library alone); --threads: the thread
// counts to time (default 1,2); --random: a source of independent uniform random texels instead
// of the analytic environment (no error is computed then: the column says nan);
// --rotate: sphmap with a rotation (yaw 37°, pitch −21°, roll 12°; cv::remap's maps then include
// it, so it costs cv::remap nothing; the error column then compares with the unrotated truth:
// ignore it); --area-samples: time `area` once per cap on its sub-samples per axis
// (ResampleOptions::maxAreaSamples, a library option only; default 64): the trade of
// time against error at the sphere map's rim, whose thin texels take the most sub-samples.
//
// Each case is timed `repeats` times; the table gives the best wall time and the best process
// CPU time (CLOCK_PROCESS_CPUTIME_ID, all threads together: steadier than wall time on a loaded
// machine for one thread; for two threads the wall time is what counts).
//
// The source is an analytic environment (a constant and a dozen spherical Gaussians) rendered
// texel-averaged into the latlong; the error is against the same environment rendered
// texel-averaged into the sphere map (solid-angle-weighted relative RMSE over the sphere).
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "sphmap/analytic.h"
#include "sphmap/metrics.h"
#include "sphmap/resample.h"

using namespace sphmap;

namespace {

double cpuSeconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Timing {
    double wall = 1e300, cpu = 1e300;  // the best of the repeats, each
};

template <class F>
Timing bestSeconds(int repeats, F&& f) {
    Timing best;
    for (int i = 0; i < repeats; ++i) {
        const double c0 = cpuSeconds();
        const auto t0 = std::chrono::steady_clock::now();
        f();
        best.wall = std::min(best.wall, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        best.cpu = std::min(best.cpu, cpuSeconds() - c0);
    }
    return best;
}

struct Row {
    std::string what;
    int srcW, srcH, dstN, threads;
    Timing t;
    double relRmse, frontRmse;
};

} // namespace

int main(int argc, char** argv) {
    bool quick = false, large = false, withCv = true, random = false, rotate = false;
    std::vector<int> threadCounts = {1, 2};
    std::vector<int> areaCaps = {64};  // ResampleOptions::maxAreaSamples per area run
    int repeats = 0;
    std::vector<Filter> filters = {Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Area};
    std::string csv = "bench_convert.csv";
    const auto usage = [] {
        std::fprintf(stderr, "usage: bench_convert [--quick] [--large] [--repeats N] [--filters a,b,...] [--no-cv] "
                             "[--threads 1,2] [--random] [--rotate] [--area-samples 64,8,2] [--csv out.csv]\n");
        return 2;
    };
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--quick")) quick = true;
        else if (!std::strcmp(argv[i], "--large")) large = true;
        else if (!std::strcmp(argv[i], "--no-cv")) withCv = false;
        else if (!std::strcmp(argv[i], "--random")) random = true;
        else if (!std::strcmp(argv[i], "--rotate")) rotate = true;
        else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
            threadCounts.clear();
            std::string list = argv[++i];
            for (size_t a = 0; a <= list.size();) {
                const size_t b = std::min(list.find(',', a), list.size());
                const int t = std::atoi(list.substr(a, b - a).c_str());
                if (t < 1 || t > 256) return usage();
                threadCounts.push_back(t);
                a = b + 1;
            }
        }
        else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) {
            repeats = std::atoi(argv[++i]);
            if (repeats < 1 || repeats > 1000) return usage();
        } else if (!std::strcmp(argv[i], "--filters") && i + 1 < argc) {
            filters.clear();
            std::string list = argv[++i];
            for (size_t a = 0; a <= list.size();) {
                const size_t b = std::min(list.find(',', a), list.size());
                const auto f = parseFilter(list.substr(a, b - a));
                if (!f) return usage();
                filters.push_back(*f);
                a = b + 1;
            }
        } else if (!std::strcmp(argv[i], "--area-samples") && i + 1 < argc) {
            areaCaps.clear();
            std::string list = argv[++i];
            for (size_t p = 0; p <= list.size();) {
                const size_t q = std::min(list.find(',', p), list.size());
                const int v = std::atoi(list.substr(p, q - p).c_str());
                if (v < 1) return usage();
                areaCaps.push_back(v);
                p = q + 1;
            }
        } else if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csv = argv[++i];
        else return usage();
    }
    const AnalyticEnvironment env = AnalyticEnvironment::random(11, 12, 20, 2000);
    std::vector<std::pair<int, int>> sizes = {{2048, 1024}, {4096, 2048}};  // latlong height → sphere N = height
    if (quick) sizes = {{1024, 512}};
    else if (large) sizes = {{4096, 2048}};
    if (repeats == 0) repeats = quick ? 1 : 3;
    const int hw = int(std::thread::hardware_concurrency());
    const Mat3 R = rotate ? rotationFromYawPitchRoll(37, -21, 12) : Mat3(1.0);
    std::printf("bench_convert: latlong → sphere map, %d hardware threads, best of %d runs%s%s\n", hw, repeats,
                random ? ", random source" : "", rotate ? ", rotated" : "");
    std::printf("%-22s %11s %9s %8s %11s %11s %10s %11s\n", "method", "latlong", "sphere", "threads", "wall ms", "cpu ms", "ns/px",
                "rel RMSE");
    std::vector<Row> rows;
    for (auto [w, h] : sizes) {
        const int n = h;
        auto src = std::move(makeProjection(Layout::LatLong, w, h).value());
        auto dst = std::move(makeProjection(Layout::Sphere, n, n).value());
        // A random source has no truth to compare with (the error column is then empty).
        Image srcImg, truth;
        if (random) {
            srcImg = Image(w, h, 3);
            std::mt19937 rng(3);
            std::uniform_real_distribution<float> u(0, 1);
            for (float& v : srcImg.pixels) v = u(rng);
        } else {
            srcImg = renderAnalytic(env, *src, 2);
            truth = renderAnalytic(env, *dst, 2);
        }
        const double px = double(n) * n;
        const auto report = [&](const std::string& what, int threads, Timing t, const Image& out) {
            CompareResult e;
            e.all.relRmse = e.front.relRmse = std::nan("");
            if (!random) e = compareSameLayout(out, truth, *dst);
            rows.push_back({what, w, h, n, threads, t, e.all.relRmse, e.front.relRmse});
            std::printf("%-22s %5d×%-5d %4d² %8d %11.1f %11.1f %10.1f %11.3g\n", what.c_str(), w, h, n, threads, t.wall * 1e3,
                        t.cpu * 1e3, t.wall * 1e9 / px, e.all.relRmse);
            std::fflush(stdout);
        };
        // Baseline: cv::remap with maps computed beforehand (their computation is not timed).
        cv::Mat mapX(n, n, CV_32FC1), mapY(n, n, CV_32FC1);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                float mx = -1, my = -1;
                if (auto d = dst->pixelToDir({x + 0.5, y + 0.5}))
                    if (auto p = src->dirToPixel(R * *d)) {
                        mx = float(p->x - 0.5);
                        my = float(p->y - 0.5);
                    }
                mapX.at<float>(y, x) = mx;
                mapY.at<float>(y, x) = my;
            }
        const cv::Mat cvSrc(h, w, CV_32FC3, const_cast<float*>(srcImg.pixels.data()));
        for (int threads : threadCounts) {
            if (!withCv) break;
            cv::setNumThreads(threads);
            cv::Mat cvDst;
            const Timing s = bestSeconds(repeats, [&] { cv::remap(cvSrc, cvDst, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_WRAP); });
            Image out(n, n, 3);
            std::memcpy(out.pixels.data(), cvDst.ptr<float>(), out.pixels.size() * sizeof(float));
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x)
                    if (mapX.at<float>(y, x) < 0 && mapY.at<float>(y, x) < 0) std::fill_n(out.at(x, y), 3, 0.0f);
            report("cv::remap (maps given)", threads, s, out);
        }
        cv::setNumThreads(-1);
        for (Filter f : filters)
            for (int cap : f == Filter::Area ? areaCaps : std::vector<int>{64})
                for (int threads : threadCounts) {
                    // resampleInto reuses the output's storage across repeats, as cv::remap reuses cvDst.
                    Image out;
                    const ResampleOptions o{.filter = f, .sourceFromDest = R, .threads = threads, .maxAreaSamples = cap};
                    const Timing s = bestSeconds(repeats, [&] {
                        if (!resampleInto(out, srcImg, *src, *dst, o)) std::abort();
                    });
                    report("sphmap " + std::string(filterName(f)) + (cap != 64 ? " ≤" + std::to_string(cap) : ""), threads, s, out);
                }
    }
    if (FILE* fcsv = std::fopen(csv.c_str(), "w")) {
        std::fprintf(fcsv, "method,src_w,src_h,dst_n,threads,seconds,cpu_seconds,ns_per_px,rel_rmse,front_rel_rmse\n");
        for (const Row& r : rows)
            std::fprintf(fcsv, "%s,%d,%d,%d,%d,%.6f,%.6f,%.2f,%.6g,%.6g\n", r.what.c_str(), r.srcW, r.srcH, r.dstN, r.threads, r.t.wall,
                         r.t.cpu, r.t.wall * 1e9 / (double(r.dstN) * r.dstN), r.relRmse, r.frontRmse);
        std::fclose(fcsv);
        std::printf("wrote %s\n", csv.c_str());
    }
    return 0;
}
