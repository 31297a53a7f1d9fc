#pragma once
// The environment the viewer shows: a sphere map, or a glossy chain of sphere maps (the sharp
// map and blurred levels from `sphmap blur`) from which a roughness picks or interpolates.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/projection.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphview {

struct LoadOptions {
    /// Force the input layout; empty = the file's layout attribute, then a guess from its shape.
    std::optional<sphmap::Layout> layout;
    /// Largest sphere map side kept (inputs converted or reduced to it); 0 = no limit.
    int maxSize = 2048;
    sphmap::Reporter reporter;
};

/// Reads a map and returns it as a sphere map (latlong, cube, angular... are resampled with
/// sphmap::resample, area filter). NaN/Inf values are set to 0 with a warning.
sphmap::Result<sphmap::Image> loadSphereMap(const std::string& path, const LoadOptions& options = {});

/// Two levels and the weight of the second: the texture is (1 − mix)·lower + mix·upper.
struct LevelPick {
    int lower = 0;
    int upper = 0;
    float mix = 0.0f;
};

/// A chain of maps ordered from sharp to rough, each with the roughness it stands for. Levels
/// are read when first needed, so only the levels a roughness uses are loaded (and uploaded).
class GlossyChain {
public:
    /// `paths` from sharp to rough. `roughness` gives each level's roughness (increasing);
    /// empty = the schedule `sphmap blur --levels N` writes: level l of n has GGX roughness
    /// α = (l/(n−1))² (cmgen's), level 0 the sharp map.
    static sphmap::Result<GlossyChain> create(std::vector<std::string> paths, std::vector<double> roughness,
                                              LoadOptions options);

    int levels() const { return int(paths_.size()); }
    double roughnessOf(int level) const { return roughness_[size_t(level)]; }
    const std::string& pathOf(int level) const { return paths_[size_t(level)]; }
    /// The levels bracketing a roughness (clamped to the chain's range) and the mix between them.
    LevelPick pick(double roughness) const;
    /// The sphere map of one level (read on first use).
    sphmap::Result<const sphmap::Image*> level(int index);
    /// Which levels have been read so far.
    std::vector<int> loadedLevels() const;

private:
    std::vector<std::string> paths_;
    std::vector<double> roughness_;
    LoadOptions options_;
    std::map<int, sphmap::Image> loaded_;
};

/// The roughness of level `level` of `levels` in the schedule of `sphmap blur --levels`.
double defaultLevelRoughness(int level, int levels);

/// Expands a printf-style level pattern ("glossy_%d.exr", "glossy_%02d.exr") into the files
/// that exist, from index 0 (or 1) up to the first missing one; a name without a conversion is
/// returned as it is.
std::vector<std::string> expandLevelPattern(const std::string& pattern);

} // namespace sphview
