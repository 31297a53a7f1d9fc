#pragma once
// A prefiltered roughness chain as the mip levels of one texture (docs/blur.md, "Prefiltered
// chains"): the level sizes, the block average that makes a level from a full-size map, the
// roughness each level holds, and the tiled, mip-mapped OpenEXR writer.
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "sphmap/image.h"
#include "sphmap/io.h"
#include "sphmap/projection.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphmap {

/// The size of mip level `level` of a map of `base` texels: OpenEXR's rounding-down rule,
/// max(1, ⌊w / 2^level⌋) × max(1, ⌊h / 2^level⌋).
glm::ivec2 mipSize(glm::ivec2 base, int level);

/// The number of levels OpenEXR's rule gives (down to 1 × 1): ⌊log2 max(w, h)⌋ + 1. A cube strip
/// n × 6n has two more levels than log2 n + 1: 1 × 3 and 1 × 1, below the one-texel faces.
int fullMipCount(glm::ivec2 base);

/// The levels at which the map is still its layout (a cube strip of whole faces, a latlong):
/// log2(face) + 1 for a cube strip, fullMipCount otherwise.
int layoutMipCount(Layout layout, glm::ivec2 base);

/// A chain needs sizes that halve exactly down to one texel: a cube face of 2^k texels, a
/// latlong of 2^a × 2^b. Only the cube strip and latlong layouts are accepted. The message names
/// the size and says what would do.
Status checkMipBase(Layout layout, glm::ivec2 base);

/// The power-of-two size nearest (in log2) to `size` for a chain in `layout`: a cube strip of
/// faces 2^k, a latlong of 2^(k+1) × 2^k (its height rounded).
glm::ivec2 nearestMipBase(Layout layout, glm::ivec2 size);

/// Mip level `level` of a full-size map laid out as `layout`: each texel the solid-angle-weighted
/// mean over the 2^level × 2^level block of full-size texels it covers (blocks clipped to the
/// image; with alpha, colours are weighted by alpha too and alpha is the covered share). The
/// sizes must pass checkMipBase.
Result<Image> downsampleToMip(const Image& full, Layout layout, int level);

/// The GGX roughness α each of `mipCount` levels holds when the first `prefiltered` are cmgen's
/// schedule α = (l / (prefiltered − 1))² and the smaller mips repeat the last (α = 1).
std::vector<double> chainRoughness(int prefiltered, int mipCount);

/// The roughness ↔ level rule in words, as the files record it.
std::string chainRoughnessRule(int prefiltered);

struct MipChainWriteOptions {
    /// Half samples (values beyond ±65504 clamped and counted) instead of float.
    bool half = false;
    /// LatLong or CubeStrip: recorded as OpenEXR's envmap attribute and sphmap:layout.
    Layout layout = Layout::LatLong;
    /// Extra string attributes (name, value), e.g. the roughness rule.
    std::vector<std::pair<std::string, std::string>> attributes;
    /// Allow replacing an existing file (it is replaced atomically either way).
    bool overwrite = true;
    Reporter reporter;
};

/// Writes `levels` (level 0 the largest, each the mipSize of level 0; as many as
/// fullMipCount(level 0)) as one tiled, mip-mapped OpenEXR, whole or not at all: to a temporary
/// file beside `path`, read back level by level, then renamed over it.
Status writeMipChainExr(const std::string& path, const std::vector<Image>& levels, const MipChainWriteOptions& options,
                        WriteStats* stats = nullptr);

} // namespace sphmap
