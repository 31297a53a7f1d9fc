#pragma once
// A float, linear, interleaved image: 1 to 4 channels (the tools use RGB or RGBA).
#include <cstddef>
#include <new>
#include <vector>

namespace sphmap {

/// Memory for large pixel buffers. Blocks of 4 MiB and more are allocated aligned to 2 MiB and
/// advised as transparent huge pages where the system offers them (Linux, THP "madvise" or
/// "always"): a 4096×2048 float map is then 50 huge pages instead of 25 000 small ones, and the
/// page faults of its first touch no longer dominate a whole-image read (docs/performance.md).
/// Smaller blocks come from operator new. Throws std::bad_alloc when memory runs out.
void* allocatePixelMemory(size_t bytes);
void freePixelMemory(void* p, size_t bytes) noexcept;

template <class T>
struct PixelAllocator {
    using value_type = T;
    PixelAllocator() noexcept = default;
    template <class U>
    PixelAllocator(const PixelAllocator<U>&) noexcept {}
    T* allocate(size_t n) {
        if (n > size_t(-1) / sizeof(T)) throw std::bad_alloc();
        return static_cast<T*>(allocatePixelMemory(n * sizeof(T)));
    }
    void deallocate(T* p, size_t n) noexcept { freePixelMemory(p, n * sizeof(T)); }
    template <class U>
    bool operator==(const PixelAllocator<U>&) const noexcept { return true; }
    template <class U>
    bool operator!=(const PixelAllocator<U>&) const noexcept { return false; }
};

/// The pixel store of an Image: a std::vector of float with PixelAllocator.
using PixelBuffer = std::vector<float, PixelAllocator<float>>;

/// Float pixels, row 0 at the top, channels interleaved.
struct Image {
    int width = 0;
    int height = 0;
    int channels = 0;
    PixelBuffer pixels;

    Image() = default;
    /// A w×h image of c channels, every value set to fill.
    Image(int w, int h, int c, float fill = 0.0f)
        : width(w), height(h), channels(c), pixels(size_t(w) * size_t(h) * size_t(c), fill) {}

    bool empty() const { return pixels.empty(); }
    size_t pixelCount() const { return size_t(width) * size_t(height); }
    /// Does channel 3 hold alpha?
    bool hasAlpha() const { return channels == 4 || channels == 2; }
    float* at(int x, int y) { return pixels.data() + (size_t(y) * size_t(width) + size_t(x)) * size_t(channels); }
    const float* at(int x, int y) const { return pixels.data() + (size_t(y) * size_t(width) + size_t(x)) * size_t(channels); }
};

/// Counts of values that are not ordinary finite non-negative numbers.
struct BadPixelCounts {
    size_t nan = 0;
    size_t inf = 0;
    size_t negative = 0;
    long firstBadX = -1, firstBadY = -1;  ///< the first pixel with a NaN or Inf, in row order
    size_t total() const { return nan + inf; }
};

/// What to do with NaN and Inf values before any filtering.
enum class BadPixelPolicy { Error, Zero, Fill };

/// Counts NaN, Inf and negative values.
BadPixelCounts countBadPixels(const Image& image);

/// Applies the policy to NaN/Inf values: Zero sets them to 0, Fill to the mean of finite
/// neighbours (growing the window until one is found). Negative values are left alone.
/// Returns how many values were changed. Error changes nothing.
size_t fixBadPixels(Image& image, BadPixelPolicy policy);

} // namespace sphmap
