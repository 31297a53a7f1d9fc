#include "sphmap/image.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <algorithm>

namespace sphmap {

// Classification without std::isnan, so that it survives -ffast-math elsewhere.
static inline bool bitsNotFinite(float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    return (u & 0x7f800000u) == 0x7f800000u;
}
static inline bool bitsNaN(float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    return (u & 0x7f800000u) == 0x7f800000u && (u & 0x007fffffu) != 0;
}

BadPixelCounts countBadPixels(const Image& image) {
    BadPixelCounts c;
    const size_t n = image.pixels.size();
    for (size_t i = 0; i < n; ++i) {
        const float v = image.pixels[i];
        if (bitsNotFinite(v)) {
            if (bitsNaN(v)) ++c.nan;
            else ++c.inf;
            if (c.firstBadX < 0) {
                const size_t p = i / size_t(image.channels);
                c.firstBadX = long(p % size_t(image.width));
                c.firstBadY = long(p / size_t(image.width));
            }
        } else if (v < 0) {
            ++c.negative;
        }
    }
    return c;
}

size_t fixBadPixels(Image& image, BadPixelPolicy policy) {
    if (policy == BadPixelPolicy::Error) return 0;
    size_t changed = 0;
    const int w = image.width, h = image.height, nc = image.channels;
    std::vector<size_t> bad;
    for (size_t i = 0; i < image.pixels.size(); ++i)
        if (bitsNotFinite(image.pixels[i])) bad.push_back(i);
    if (bad.empty()) return 0;
    if (policy == BadPixelPolicy::Zero) {
        for (size_t i : bad) image.pixels[i] = 0.0f;
        return bad.size();
    }
    // Fill: mean of the finite values of the same channel in the smallest window (3×3, 5×5,
    // ... up to the whole image) that has any; reads the original values only.
    const Image original = image;
    for (size_t i : bad) {
        const size_t p = i / size_t(nc);
        const int c = int(i % size_t(nc));
        const int x = int(p % size_t(w)), y = int(p / size_t(w));
        double sum = 0;
        long count = 0;
        for (int r = 1; count == 0 && r <= std::max(w, h); r = r * 2) {
            for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy)
                for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
                    const float v = original.at(xx, yy)[c];
                    if (!bitsNotFinite(v)) {
                        sum += v;
                        ++count;
                    }
                }
        }
        double value = count ? sum / double(count) : 0.0;
        if (!std::isfinite(value)) value = 0.0;
        image.pixels[i] = float(value);
        ++changed;
    }
    return changed;
}

} // namespace sphmap
