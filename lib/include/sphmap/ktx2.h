#pragma once
// KTX 2.0 cube maps (Khronos KTX 2.0 specification): uncompressed RGBA16F or RGBA32F, one level or
// a mip chain, as Vulkan, Filament and three.js's KTX2Loader load them. docs/blur.md,
// "Prefiltered chains" says how to load them.
//
// Faces are stored in KTX2's order +X, −X, +Y, −Y, +Z, −Z and orientation: the Vulkan / OpenGL
// cube-map rule, in which face +X's texel (s, t) is the direction (1, −(2t − 1), −(2s − 1)) and
// so on. A shader sampling the file with a direction of sphmap's world frame sees what sphmap's
// own cube shows in that direction. sphmap's cube faces (docs/design.md, "Cube layouts") are
// seen from inside a right-handed frame, so against the KTX2 rule faces ±X and ±Z are mirrored
// left–right and ±Y upside down; the writer turns them (ktx2FaceTexel).
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "sphmap/image.h"
#include "sphmap/io.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphmap {

/// VkFormat values written.
constexpr unsigned kVkFormatR16G16B16A16Sfloat = 97;
constexpr unsigned kVkFormatR32G32B32A32Sfloat = 109;

struct Ktx2Options {
    /// RGBA16F (values beyond ±65504 clamped and counted) instead of RGBA32F.
    bool half = false;
    /// Key/value pairs besides KTXwriter (strings; written sorted by key, as the format asks).
    std::vector<std::pair<std::string, std::string>> keyValues;
    /// Allow replacing an existing file (it is replaced atomically either way).
    bool overwrite = true;
    Reporter reporter;
};

/// Where KTX2 face `face` (0..5: +X, −X, +Y, −Y, +Z, −Z), texel (i, j) (i to the right, j down
/// the face, as stored) of an n-texel face reads sphmap's cube strip: the strip's pixel.
glm::ivec2 ktx2FaceTexel(int face, int i, int j, int n);

/// Writes a cube map as KTX2: `levels[l]` is a cube strip (Layout::CubeStrip, n_l × 6·n_l) with
/// n_l = max(1, n_0 >> l); one level or any number down to 1 texel. Whole or not at all: to a
/// temporary file beside `path`, checked, then renamed over it.
Status writeKtx2Cube(const std::string& path, const std::vector<Image>& levels, const Ktx2Options& options = {},
                     WriteStats* stats = nullptr);

} // namespace sphmap
