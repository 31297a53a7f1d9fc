// bench_io: EXR write and read time and file size for every compression, in-process (the figures
// behind the default of --compression, docs/performance.md).
//
//   build/bin/bench_io [--size N] [--repeats R] [--threads 1,2] [--dir FOLDER] [--compressions zip,piz,...]
//
// Two 2048² sphere maps (N² with --size) of the analytic environment of bench_convert: as
// rendered ("smooth", every texel the average over its area), and with 2 % Gaussian noise per
// channel ("noisy", a photograph's grain: the low mantissa bits are random, as in real HDR
// captures), each as float and as half. For each: the median wall time and the median process
// CPU time (all threads; on a loaded machine the steadier figure) of writeImage (the whole
// write: temporary file, checked writes, sync, structure check, rename) and of readImage, and
// the size. The files go to --dir (default: the system's temporary folder) and are removed.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <unistd.h>
#include <random>
#include <string>
#include <vector>

#include "sphmap/analytic.h"
#include "sphmap/io.h"
#include "sphmap/projection.h"

using namespace sphmap;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> out;
    for (size_t a = 0; a <= s.size();) {
        const size_t b = std::min(s.find(',', a), s.size());
        if (b > a) out.push_back(s.substr(a, b - a));
        a = b + 1;
    }
    return out;
}

double cpuNow() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Timing {
    double wall, cpu;  ///< medians, s
};

/// Median wall time and median process CPU time (all threads) of `repeats` runs.
template <class F>
Timing median(int repeats, F&& f) {
    std::vector<double> wall, cpu;
    for (int i = 0; i < repeats; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = cpuNow();
        f();
        cpu.push_back(cpuNow() - c0);
        wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(wall.begin(), wall.end());
    std::sort(cpu.begin(), cpu.end());
    return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

} // namespace

int main(int argc, char** argv) {
    int n = 2048, repeats = 5;
    std::vector<int> threads = {1, 0};
    std::string dir = fs::temp_directory_path().string();
    std::vector<std::string> compressions = exrCompressionNames();
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--size" && i + 1 < argc) n = std::atoi(argv[++i]);
        else if (a == "--repeats" && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
        else if (a == "--dir" && i + 1 < argc) dir = argv[++i];
        else if (a == "--compressions" && i + 1 < argc) compressions = splitList(argv[++i]);
        else if (a == "--threads" && i + 1 < argc) {
            threads.clear();
            for (const auto& t : splitList(argv[++i])) threads.push_back(std::atoi(t.c_str()));
        } else {
            std::fprintf(stderr, "usage: bench_io [--size N] [--repeats R] [--threads 1,0] [--dir FOLDER] [--compressions a,b]\n");
            return 2;
        }
    }
    for (const auto& c : compressions)
        if (!isExrCompression(c)) {
            std::fprintf(stderr, "bench_io: unknown compression '%s'\n", c.c_str());
            return 2;
        }
    auto proj = std::move(makeProjection(Layout::Sphere, n, n).value());
    const AnalyticEnvironment env = AnalyticEnvironment::random(11, 12, 20, 2000);
    const Image smooth = renderAnalytic(env, *proj, 2);
    Image noisy = smooth;
    std::mt19937 rng(5);
    std::normal_distribution<float> grain(0.0f, 0.02f);
    for (float& v : noisy.pixels) v *= 1.0f + grain(rng);
    const double mb = double(smooth.pixels.size()) * sizeof(float) / 1e6;
    std::printf("bench_io: %d² sphere map, RGB (%.1f MB as float), median of %d; threads 0 = all cores\n", n, mb, repeats);
    std::printf("%-7s %-6s %-6s %8s %11s %11s %11s %11s %8s\n", "source", "type", "compr", "threads", "write ms", "write cpu", "read ms",
                "read cpu", "MB");
    const std::string path = dir + "/bench_io_" + std::to_string(::getpid()) + ".exr";
    for (const auto& [name, img] : {std::pair<const char*, const Image*>{"smooth", &smooth}, {"noisy", &noisy}})
        for (bool half : {false, true})
            for (const auto& c : compressions)
                for (int t : threads) {
                    WriteOptions wo;
                    wo.half = half;
                    wo.compression = c;
                    wo.threads = t;
                    Status status;
                    const Timing w = median(repeats, [&] { status = writeImage(path, *img, wo); });
                    if (!status) {
                        std::fprintf(stderr, "bench_io: %s\n", status.message().c_str());
                        return 1;
                    }
                    ReadOptions ro;
                    ro.threads = t;
                    bool ok = true;
                    const Timing r = median(repeats, [&] { ok = readImage(path, ro).ok() && ok; });
                    if (!ok) {
                        std::fprintf(stderr, "bench_io: %s does not read back\n", path.c_str());
                        return 1;
                    }
                    const double size = double(fs::file_size(path)) / 1e6;
                    std::printf("%-7s %-6s %-6s %8d %11.1f %11.1f %11.1f %11.1f %8.2f\n", name, half ? "half" : "float", c.c_str(),
                                t, w.wall * 1e3, w.cpu * 1e3, r.wall * 1e3, r.cpu * 1e3, size);
                    std::fflush(stdout);
                }
    fs::remove(path);
    return 0;
}
