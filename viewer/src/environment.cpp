#include "environment.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "sphmap/io.h"
#include "sphmap/resample.h"

namespace sphview {

using sphmap::Image;
using sphmap::Layout;
using sphmap::Result;
using sphmap::Status;

Result<Image> loadSphereMap(const std::string& path, const LoadOptions& options)
{
    auto loaded = sphmap::readImage(path);
    if (!loaded) return loaded.status();
    Image image = std::move(loaded->image);
    const sphmap::FileInfo& info = loaded->info;

    const sphmap::BadPixelCounts bad = sphmap::countBadPixels(image);
    if (bad.total() > 0) {
        sphmap::fixBadPixels(image, sphmap::BadPixelPolicy::Zero);
        options.reporter.warning(std::to_string(bad.nan) + " NaN and " + std::to_string(bad.inf) +
                                 " Inf values set to 0 (" + path + ")");
    }

    std::optional<Layout> layout = options.layout;
    if (!layout) layout = info.layoutAttribute;
    if (!layout) layout = sphmap::guessLayoutFromSize(image.width, image.height);
    if (!layout)
        return Status::error("cannot tell the layout of " + path + " (" + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + "); name it with --from (" + sphmap::layoutNameList() + ")");
    if (Status s = sphmap::checkLayoutSize(*layout, image.width, image.height); !s)
        return Status::error(s.message() + " (" + path + ")");

    int size = image.width;
    if (*layout != Layout::Sphere) size = sphmap::matchingSize(*layout, image.width, image.height, Layout::Sphere).x;
    if (options.maxSize > 0) size = std::min(size, options.maxSize);
    size = std::max(size, 16);
    if (*layout == Layout::Sphere && size == image.width) return image;

    auto srcProj = sphmap::makeProjection(*layout, image.width, image.height);
    if (!srcProj) return Status::error(srcProj.message() + " (" + path + ")");
    auto dstProj = sphmap::makeProjection(Layout::Sphere, size, size);
    if (!dstProj) return dstProj.status();
    sphmap::ResampleOptions ro;
    ro.filter = sphmap::Filter::Area;
    ro.reporter = options.reporter;
    auto converted = sphmap::resample(image, **srcProj, **dstProj, ro);
    if (!converted) return Status::error(converted.message() + " (" + path + ")");
    return std::move(converted.value());
}

Result<GlossyChain> GlossyChain::create(std::vector<std::string> paths, std::vector<double> roughness,
                                        LoadOptions options)
{
    if (paths.empty()) return Status::error("a glossy chain needs at least one map");
    if (roughness.empty()) {
        for (size_t i = 0; i < paths.size(); ++i) roughness.push_back(defaultLevelRoughness(int(i), int(paths.size())));
    }
    if (roughness.size() != paths.size())
        return Status::error("--level-roughness has " + std::to_string(roughness.size()) + " values for " +
                             std::to_string(paths.size()) + " levels");
    for (size_t i = 0; i < roughness.size(); ++i) {
        if (!std::isfinite(roughness[i]))
            return Status::error("--level-roughness: value " + std::to_string(i + 1) + " is not a number");
        if (i > 0 && !(roughness[i] > roughness[i - 1]))
            return Status::error("--level-roughness must increase from level to level");
    }
    for (const std::string& p : paths) {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(p, ec)) return Status::error("cannot open map (" + p + "): no such file");
    }
    GlossyChain chain;
    chain.paths_ = std::move(paths);
    chain.roughness_ = std::move(roughness);
    chain.options_ = std::move(options);
    return chain;
}

LevelPick GlossyChain::pick(double roughness) const
{
    const int n = levels();
    if (n == 1 || !(roughness > roughness_.front())) return {0, 0, 0.0f};
    if (roughness >= roughness_.back()) return {n - 1, n - 1, 0.0f};
    int i = 0;
    while (i + 1 < n && roughness_[size_t(i + 1)] <= roughness) ++i;
    if (i + 1 >= n) return {n - 1, n - 1, 0.0f};
    const double t = (roughness - roughness_[size_t(i)]) / (roughness_[size_t(i + 1)] - roughness_[size_t(i)]);
    if (t <= 0.0) return {i, i, 0.0f};
    return {i, i + 1, float(t)};
}

Result<const Image*> GlossyChain::level(int index)
{
    if (index < 0 || index >= levels()) return Status::error("no glossy level " + std::to_string(index));
    auto it = loaded_.find(index);
    if (it == loaded_.end()) {
        auto image = loadSphereMap(paths_[size_t(index)], options_);
        if (!image) return image.status();
        it = loaded_.emplace(index, std::move(image.value())).first;
    }
    return &it->second;
}

std::vector<int> GlossyChain::loadedLevels() const
{
    std::vector<int> out;
    for (const auto& [k, v] : loaded_) out.push_back(k);
    return out;
}

double defaultLevelRoughness(int level, int levels)
{
    if (levels < 2) return 0.0;
    const double t = double(level) / double(levels - 1);
    return t * t;
}

std::vector<std::string> expandLevelPattern(const std::string& pattern)
{
    // One conversion: %d or %0Nd.
    size_t start = std::string::npos, end = 0;
    int conversions = 0;
    for (size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            ++i;
            continue;
        }
        size_t j = i + 1;
        while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j]))) ++j;
        if (j < pattern.size() && pattern[j] == 'd') {
            start = i;
            end = j + 1;
            ++conversions;
        }
    }
    if (conversions != 1) return {pattern};
    const std::string spec = pattern.substr(start, end - start);
    std::vector<std::string> out;
    for (int i = 0; i < 1000; ++i) {
        char number[64];
        std::snprintf(number, sizeof number, spec.c_str(), i);
        const std::string name = pattern.substr(0, start) + number + pattern.substr(end);
        std::error_code ec;
        if (std::filesystem::is_regular_file(name, ec)) {
            out.push_back(name);
        } else if (i > 0 || !out.empty()) {
            break;
        }
    }
    return out;
}

} // namespace sphview
