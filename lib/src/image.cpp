#include "sphmap/image.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <algorithm>
#include <cstdlib>
#include <new>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace sphmap {

namespace {
constexpr size_t kLargeBlock = size_t(4) << 20;  // 2 huge pages: below that, the heap's own pages
constexpr size_t kHugePage = size_t(2) << 20;    // x86-64's and aarch64's (4 KiB base) THP size
}  // namespace

void* allocatePixelMemory(size_t bytes) {
    if (bytes < kLargeBlock) return ::operator new(bytes);
    const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    ::madvise(p, rounded, MADV_HUGEPAGE);  // advice only: a refusal leaves ordinary pages
#endif
    return p;
}

void freePixelMemory(void* p, size_t bytes) noexcept {
    if (!p) return;
    if (bytes < kLargeBlock) ::operator delete(p);
    else std::free(p);
}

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
    // 9×9, 17×17) that has any; reads the original values only. Values with no finite neighbour
    // that close (a large hole, a map of NaN) take the finite mean of the smallest enclosing
    // block of a 2×2 pyramid (push-pull), so the cost stays O(pixels) however large the hole
    // (ever larger windows would be quadratic in the hole size).
    const Image original = image;
    constexpr int kMaxWindowRadius = 8;
    std::vector<size_t> unresolved;
    for (size_t i : bad) {
        const size_t p = i / size_t(nc);
        const int c = int(i % size_t(nc));
        const int x = int(p % size_t(w)), y = int(p / size_t(w));
        double sum = 0;
        long count = 0;
        for (int r = 1; count == 0 && r <= kMaxWindowRadius; r = r * 2) {
            for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy)
                for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
                    const float v = original.at(xx, yy)[c];
                    if (!bitsNotFinite(v)) {
                        sum += v;
                        ++count;
                    }
                }
        }
        if (count == 0) {
            unresolved.push_back(i);
            continue;
        }
        double value = sum / double(count);
        if (!std::isfinite(value)) value = 0.0;
        image.pixels[i] = float(value);
        ++changed;
    }
    if (unresolved.empty()) return changed;
    // Pyramid per channel: level l holds, for each 2^l × 2^l block, the mean of its finite
    // values and how many there were (double sums: no overflow for values up to FLT_MAX).
    for (int c = 0; c < nc; ++c) {
        std::vector<size_t> mine;
        for (size_t i : unresolved)
            if (int(i % size_t(nc)) == c) mine.push_back(i);
        if (mine.empty()) continue;
        struct Level {
            int w, h;
            std::vector<float> mean, weight;
        };
        std::vector<Level> levels;
        Level cur{w, h, std::vector<float>(size_t(w) * h), std::vector<float>(size_t(w) * h)};
        for (size_t p = 0; p < size_t(w) * h; ++p) {
            const float v = original.pixels[p * size_t(nc) + size_t(c)];
            const bool ok = !bitsNotFinite(v);
            cur.mean[p] = ok ? v : 0.0f;
            cur.weight[p] = ok ? 1.0f : 0.0f;
        }
        levels.push_back(std::move(cur));
        while (levels.back().w > 1 || levels.back().h > 1) {
            const Level& f = levels.back();
            Level g{(f.w + 1) / 2, (f.h + 1) / 2, {}, {}};
            g.mean.assign(size_t(g.w) * g.h, 0.0f);
            g.weight.assign(size_t(g.w) * g.h, 0.0f);
            for (int y = 0; y < g.h; ++y)
                for (int x = 0; x < g.w; ++x) {
                    double sw = 0, swm = 0;
                    for (int dy = 0; dy < 2; ++dy)
                        for (int dx = 0; dx < 2; ++dx) {
                            const int fx = 2 * x + dx, fy = 2 * y + dy;
                            if (fx >= f.w || fy >= f.h) continue;
                            const size_t q = size_t(fy) * f.w + fx;
                            sw += f.weight[q];
                            swm += double(f.weight[q]) * f.mean[q];
                        }
                    const size_t q = size_t(y) * g.w + x;
                    g.weight[q] = float(sw);
                    g.mean[q] = sw > 0 ? float(swm / sw) : 0.0f;
                }
            levels.push_back(std::move(g));
        }
        for (size_t i : mine) {
            const size_t p = i / size_t(nc);
            const int x = int(p % size_t(w)), y = int(p / size_t(w));
            float value = 0.0f;  // no finite value in the whole channel
            for (size_t l = 1; l < levels.size(); ++l) {
                const Level& L = levels[l];
                const size_t q = size_t(y >> l) * L.w + size_t(x >> l);
                if (L.weight[q] > 0) {
                    value = L.mean[q];
                    break;
                }
            }
            image.pixels[i] = bitsNotFinite(value) ? 0.0f : value;
            ++changed;
        }
    }
    return changed;
}

} // namespace sphmap
