// Mip levels of a prefiltered chain: sizes, the solid-angle block average, the roughness rule.
// The OpenEXR writer is in io/io_mip.cpp (every file write lives under io/).
#include "sphmap/mip_chain.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sphmap {

namespace {

bool powerOfTwo(int v) { return v > 0 && (v & (v - 1)) == 0; }

int log2Floor(int v) {
    int k = 0;
    while (v > 1) v >>= 1, ++k;
    return k;
}

std::string sizeText(glm::ivec2 s) { return std::to_string(s.x) + "×" + std::to_string(s.y); }

} // namespace

glm::ivec2 mipSize(glm::ivec2 base, int level) {
    return {std::max(1, base.x >> level), std::max(1, base.y >> level)};
}

int fullMipCount(glm::ivec2 base) { return log2Floor(std::max(base.x, base.y)) + 1; }

int layoutMipCount(Layout layout, glm::ivec2 base) {
    if (layout == Layout::CubeStrip) return log2Floor(base.x) + 1;
    return fullMipCount(base);
}

Status checkMipBase(Layout layout, glm::ivec2 base) {
    if (layout == Layout::CubeStrip) {
        if (base.y != 6 * base.x || !powerOfTwo(base.x))
            return Status::error("a mip-mapped cube needs faces of 2^k texels (1, 2, 4, ... 256, 512, ...), got faces of " +
                                 std::to_string(base.x) + " (" + sizeText(base) + ")");
        return {};
    }
    if (layout == Layout::LatLong) {
        if (!powerOfTwo(base.x) || !powerOfTwo(base.y))
            return Status::error("a mip-mapped latlong needs power-of-two sizes such as 512×256, got " + sizeText(base));
        return {};
    }
    return Status::error("a mip-mapped chain is written as a latlong or a cube (--to latlong or --to cube), not " +
                         std::string(layoutName(layout)));
}

glm::ivec2 nearestMipBase(Layout layout, glm::ivec2 size) {
    const int side = layout == Layout::CubeStrip ? size.x : size.y;
    const int k = std::max(0, int(std::lround(std::log2(double(std::max(side, 1))))));
    const int n = 1 << std::min(k, 14);
    return layout == Layout::CubeStrip ? glm::ivec2(n, 6 * n) : glm::ivec2(2 * n, n);
}

Result<Image> downsampleToMip(const Image& full, Layout layout, int level) {
    const glm::ivec2 base(full.width, full.height);
    if (Status s = checkMipBase(layout, base); !s) return s;
    if (level < 0 || level >= fullMipCount(base))
        return Status::error("mip level " + std::to_string(level) + " outside 0.." + std::to_string(fullMipCount(base) - 1));
    auto proj = makeProjection(layout, full.width, full.height);
    if (!proj) return proj.status();
    const glm::ivec2 size = mipSize(base, level);
    const int bx = full.width / size.x, by = full.height / size.y;  // exact: power-of-two sizes
    const int nc = full.channels;
    const bool alpha = nc == 4;
    Image out(size.x, size.y, nc);
    // Solid angles per texel once (a latlong's depend on the row only, a cube face's on both).
    std::vector<double> omega(full.pixelCount());
    for (int y = 0; y < full.height; ++y)
        for (int x = 0; x < full.width; ++x) omega[size_t(y) * size_t(full.width) + size_t(x)] = (*proj)->texelSolidAngle(x, y);
    for (int j = 0; j < size.y; ++j)
        for (int i = 0; i < size.x; ++i) {
            double sum[4] = {0, 0, 0, 0}, weight = 0, covered = 0;
            for (int y = j * by; y < (j + 1) * by; ++y)
                for (int x = i * bx; x < (i + 1) * bx; ++x) {
                    const double w = omega[size_t(y) * size_t(full.width) + size_t(x)];
                    const float* p = full.at(x, y);
                    const double a = alpha ? double(p[3]) : 1.0;
                    for (int c = 0; c < (alpha ? 3 : nc); ++c) sum[c] += w * a * double(p[c]);
                    weight += w;
                    covered += w * a;
                }
            float* o = out.at(i, j);
            for (int c = 0; c < (alpha ? 3 : nc); ++c) o[c] = covered > 0 ? float(sum[c] / covered) : 0.0f;
            if (alpha) o[3] = weight > 0 ? float(covered / weight) : 0.0f;
        }
    return out;
}

std::vector<double> chainRoughness(int prefiltered, int mipCount) {
    std::vector<double> alpha(size_t(std::max(mipCount, 0)));
    for (int l = 0; l < mipCount; ++l) {
        const int k = std::min(l, std::max(prefiltered - 1, 0));  // the smaller mips repeat the last level
        const double r = prefiltered > 1 ? double(k) / double(prefiltered - 1) : 0.0;
        alpha[size_t(l)] = r * r;
    }
    return alpha;
}

std::string chainRoughnessRule(int prefiltered) {
    return "GGX, level l < " + std::to_string(prefiltered) + ": alpha = (l/" + std::to_string(std::max(prefiltered - 1, 1)) +
           ")^2, perceptual roughness sqrt(alpha) = l/" + std::to_string(std::max(prefiltered - 1, 1)) +
           "; smaller levels repeat alpha = 1";
}

} // namespace sphmap
