// bench_e2e_data: the inputs and the ground truth of the end-to-end benchmark (bench/bench_e2e.py),
// and the error of an output against its truth.
//
//   bench_e2e_data make DIR       writes into DIR (existing files are kept, so a second run is quick):
//     latlong_2048.exr, latlong_4096.exr   the analytic environment (a constant and a dozen
//                                          spherical Gaussians, bench_convert's) averaged over
//                                          each texel of a 2048×1024 and a 4096×2048 latlong
//     nona_2048.tif, nona_4096.tif         the same, mirrored left–right and divided by its
//                                          maximum, as float TIFF: Hugin's nona clamps float
//                                          input to 1 and its 360° equisolid fisheye is the
//                                          sphere map seen from inside (mirrored)
//     truth_sphere_{512,1024,2048}.exr   the environment averaged over each texel of
//                                          the sphere map
//     truth_blur16_sphere_512.exr, truth_blur4_sphere_512.exr   the closed-form blur (vMF with
//                                          κ of a Gaussian of σ = 16°, 4°) averaged likewise
//     scale_2048.txt, scale_4096.txt       the factor each nona input was divided by
//   bench_e2e_data error OUT TRUTH [--scale S] [--mirror]
//     prints the solid-angle-weighted relative RMSE of sphere map OUT (times S; mirrored
//     left–right first with --mirror) against the sphere map TRUTH, texel by texel.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "sphmap/analytic.h"
#include "sphmap/io.h"
#include "sphmap/kernel.h"
#include "sphmap/metrics.h"
#include "sphmap/projection.h"

using namespace sphmap;
namespace fs = std::filesystem;

namespace {

int usage() {
    std::fprintf(stderr,
                 "usage: bench_e2e_data make DIR\n"
                 "       bench_e2e_data error OUT TRUTH [--scale S] [--mirror]\n");
    return 2;
}

bool writeOrSay(const std::string& path, const Image& img, Layout layout) {
    WriteOptions wo;
    wo.layout = layout;
    if (Status s = writeImage(path, img, wo); !s) {
        std::fprintf(stderr, "bench_e2e_data: %s\n", s.message().c_str());
        return false;
    }
    std::printf("wrote %s\n", path.c_str());
    return true;
}

Image mirrored(const Image& img) {
    Image out(img.width, img.height, img.channels);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            std::copy_n(img.at(img.width - 1 - x, y), img.channels, out.at(x, y));
    return out;
}

int make(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    const AnalyticEnvironment env = AnalyticEnvironment::random(11, 12, 20, 2000);
    const auto have = [&](const std::string& name) { return fs::exists(dir + "/" + name); };
    for (int w : {2048, 4096}) {
        const std::string tag = std::to_string(w);
        const std::string ll = "latlong_" + tag + ".exr", nona = "nona_" + tag + ".tif", scale = "scale_" + tag + ".txt";
        if (have(ll) && have(nona) && have(scale)) continue;
        auto proj = std::move(makeProjection(Layout::LatLong, w, w / 2).value());
        const Image src = renderAnalytic(env, *proj, 2);
        if (!writeOrSay(dir + "/" + ll, src, Layout::LatLong)) return 1;
        float maxValue = 0;
        for (float v : src.pixels) maxValue = std::max(maxValue, v);
        Image scaled = mirrored(src);
        for (float& v : scaled.pixels) v /= maxValue;
        if (!writeOrSay(dir + "/" + nona, scaled, Layout::LatLong)) return 1;
        std::ofstream(dir + "/" + scale) << maxValue << "\n";
    }
    for (int n : {512, 1024, 2048}) {
        const std::string name = "truth_sphere_" + std::to_string(n) + ".exr";
        if (have(name)) continue;
        auto proj = std::move(makeProjection(Layout::Sphere, n, n).value());
        if (!writeOrSay(dir + "/" + name, renderAnalytic(env, *proj, 2), Layout::Sphere)) return 1;
    }
    for (int sigma : {16, 4}) {
        const std::string name = "truth_blur" + std::to_string(sigma) + "_sphere_512.exr";
        if (have(name)) continue;
        auto proj = std::move(makeProjection(Layout::Sphere, 512, 512).value());
        if (!writeOrSay(dir + "/" + name, renderAnalytic(env, *proj, 4, kappaFromSigmaDeg(sigma)), Layout::Sphere)) return 1;
    }
    return 0;
}

int error(int argc, char** argv) {
    if (argc < 4) return usage();
    double scale = 1.0;
    bool mirror = false;
    for (int i = 4; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--scale") && i + 1 < argc) scale = std::atof(argv[++i]);
        else if (!std::strcmp(argv[i], "--mirror")) mirror = true;
        else return usage();
    }
    auto out = readImage(argv[2]);
    auto truth = readImage(argv[3]);
    if (!out || !truth) {
        std::fprintf(stderr, "bench_e2e_data: %s\n", (!out ? out : truth).message().c_str());
        return 1;
    }
    Image a = mirror ? mirrored(out->image) : out->image;
    for (float& v : a.pixels) v = float(v * scale);
    auto proj = std::move(makeProjection(Layout::Sphere, truth->image.width, truth->image.height).value());
    const CompareResult e = compareSameLayout(a, truth->image, *proj);
    std::printf("%.4g\n", e.all.relRmse);
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    if (argc >= 3 && !std::strcmp(argv[1], "make")) return make(argv[2]);
    if (argc >= 2 && !std::strcmp(argv[1], "error")) return error(argc, argv);
    return usage();
}
