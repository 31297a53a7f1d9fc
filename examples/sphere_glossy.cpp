// A program built on the installed sphmap: a latlong panorama → a sphere map → a glossy level.
//
//   sphere_glossy INPUT_LATLONG OUT_SPHERE.exr OUT_GLOSSY.exr [SIZE] [SIGMA_DEG]
//
// The same as
//   sphmap convert INPUT -o OUT_SPHERE.exr --from latlong --to sphere --size SIZE --filter bilinear
//   sphmap blur OUT_SPHERE.exr -o OUT_GLOSSY.exr --from sphere --sigma SIGMA_DEG
// value for value. Build it against an install (docs/library.md):
//   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=/opt/sphmap && cmake --build build-example
//   c++ -std=c++17 -O2 examples/sphere_glossy.cpp $(pkg-config --cflags --libs sphmap) -o sphere_glossy
#include <sphmap/blur.h>
#include <sphmap/io.h>
#include <sphmap/kernel.h>
#include <sphmap/projection.h>
#include <sphmap/resample.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

int fail(const std::string& message) {
    std::fprintf(stderr, "sphere_glossy: error: %s\n", message.c_str());
    return 1;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 4 || argc > 6) {
        std::fprintf(stderr, "usage: sphere_glossy INPUT_LATLONG OUT_SPHERE.exr OUT_GLOSSY.exr [SIZE=256] [SIGMA_DEG=8]\n");
        return 2;
    }
    const std::string input = argv[1], spherePath = argv[2], glossyPath = argv[3];
    const int size = argc > 4 ? std::atoi(argv[4]) : 256;
    const double sigmaDeg = argc > 5 ? std::atof(argv[5]) : 8.0;
    if (size < 8 || size > 16384) return fail("SIZE must be 8 to 16384, got " + std::string(argv[4]));
    if (!(sigmaDeg > 0 && sigmaDeg <= 180)) return fail("SIGMA_DEG must be in (0, 180]");

    // Errors come back as values (sphmap::Result / Status) whose message names the file.
    auto loaded = sphmap::readImage(input);
    if (!loaded) return fail(loaded.message());
    const sphmap::Image& env = loaded->image;
    auto latlong = sphmap::makeProjection(sphmap::Layout::LatLong, env.width, env.height);
    if (!latlong) return fail(latlong.message() + " (" + input + ")");
    auto sphere = sphmap::makeProjection(sphmap::Layout::Sphere, size, size);
    if (!sphere) return fail(sphere.message());

    sphmap::ResampleOptions ro;
    ro.filter = sphmap::Filter::Bilinear;
    auto sphereMap = sphmap::resample(env, **latlong, **sphere, ro);
    if (!sphereMap) return fail(sphereMap.message());

    const auto kernel = sphmap::makeGaussianKernel(sphmap::kappaFromSigmaDeg(sigmaDeg));
    sphmap::BlurStats stats;
    auto glossy = sphmap::blur(*sphereMap, **sphere, *kernel, **sphere, {}, &stats);
    if (!glossy) return fail(glossy.message());

    sphmap::WriteOptions wo;
    wo.layout = sphmap::Layout::Sphere;  // recorded in the file, so the tools know it
    wo.reporter.warn = [](const std::string& w) { std::fprintf(stderr, "sphere_glossy: warning: %s\n", w.c_str()); };
    if (auto s = sphmap::writeImage(spherePath, *sphereMap, wo); !s) return fail(s.message());
    if (auto s = sphmap::writeImage(glossyPath, *glossy, wo); !s) return fail(s.message());
    std::printf("%s: latlong %d×%d → sphere %d×%d (%s); %s, tier %s → %s\n", input.c_str(), env.width, env.height, size, size,
                spherePath.c_str(), kernel->name().c_str(), stats.tier.c_str(), glossyPath.c_str());
    return 0;
}
