// libFuzzer target: the crop detector on arbitrary images. Two bytes give the size (1–96 per
// side), the rest the pixel values (bytes, or floats when the third byte is odd, NaN and Inf
// included after the bad-pixel fill a command would apply).
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "sphmap/detect.h"
#include "sphmap/image.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 3) return 0;
    const int w = 1 + data[0] % 96, h = 1 + data[1] % 96;
    const bool floats = data[2] & 1;
    sphmap::Image img(w, h, 3, 0.0f);
    const uint8_t* p = data + 3;
    size_t left = size - 3;
    for (float& v : img.pixels) {
        if (floats) {
            if (left < 4) break;
            std::memcpy(&v, p, 4);
            p += 4, left -= 4;
        } else {
            if (left < 1) break;
            v = float(*p) / 255.0f;
            ++p, --left;
        }
    }
    sphmap::fixBadPixels(img, sphmap::BadPixelPolicy::Fill);
    sphmap::DetectOptions o;
    auto r = sphmap::detectBall(img, o);
    if (r) {
        const auto& c = r->outline.center;
        // No NaN or Inf, and a success is a real outline: "nothing found" is an error
        // ("no ball-like edge found"), never a zero outline.
        const double rad = r->outline.meanRadius();
        const bool finite = std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(rad) && std::isfinite(r->confidence);
        if (!finite || !(rad > 0) || !(r->outline.semiMinor > 0) || r->confidence < 0 || r->confidence > 1) {
            std::fprintf(stderr, "detectBall on %d×%d: centre (%g, %g), semi-axes %g, %g, confidence %g\n", w, h, c.x, c.y,
                         r->outline.semiMajor, r->outline.semiMinor, r->confidence);
            __builtin_trap();
        }
    }
    return 0;
}
