// libFuzzer target: arbitrary bytes as an image file through OpenImageIO into the library
// (readImage, the bad-pixel policy, the layout checks). The first byte picks the extension the
// file is given, so every reader is reached; the rest is the file.
#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>

#include "sphmap/image.h"
#include "sphmap/io.h"
#include "sphmap/projection.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    static const char* kExt[] = {".exr", ".hdr", ".png", ".jpg", ".tif", ".bmp", ".tga", ".ppm"};
    const std::string path = "/tmp/sphmap-fuzz-" + std::to_string(getpid()) + kExt[data[0] % 8];
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
    sphmap::ReadOptions ro;
    ro.maxPixels = uint64_t(1) << 22;  // the fuzzer's memory limit, not the tool's default
    (void)sphmap::readImageInfo(path);
    auto r = sphmap::readImage(path, ro);
    if (r) {
        sphmap::Image& img = r->image;
        if (img.pixels.size() != size_t(img.width) * img.height * img.channels) __builtin_trap();
        sphmap::fixBadPixels(img, sphmap::BadPixelPolicy::Fill);
        const auto bad = sphmap::countBadPixels(img);
        if (bad.nan || bad.inf) __builtin_trap();  // fill must leave no NaN/Inf
        if (auto g = sphmap::guessLayoutFromSize(img.width, img.height)) {
            auto p = sphmap::makeProjection(*g, img.width, img.height);
            if (!p) __builtin_trap();  // a guessed layout must be constructible
        }
    }
    unlink(path.c_str());
    return 0;
}
