#pragma once
// Bracketed exposures of the ball to one linear HDR (OpenCV's Debevec merge underneath).
#include <string>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphmap {

enum class CameraResponse {
    Calibrate,  ///< recover it from the brackets (Debevec & Malik; OpenCV CalibrateDebevec)
    Srgb,       ///< assume the sRGB curve (8-bit code z ↦ sRGB⁻¹(z / 255))
};

struct MergeOptions {
    CameraResponse response = CameraResponse::Srgb;
    /// Shift the brackets onto the middle one (OpenCV's median-threshold bitmaps) before merging.
    bool align = false;
    /// A bracket whose median-threshold shift from the middle one exceeds this is misaligned.
    double misalignedPx = 1.0;
    Reporter reporter;
};

/// What the merge found and did.
struct MergeResult {
    Image hdr;                          ///< linear RGB, relative radiance (times in seconds)
    std::vector<std::pair<int, int>> shifts;  ///< per bracket, (dx, dy) to the middle one, pixels
    int misaligned = 0;                 ///< brackets whose shift exceeds MergeOptions::misalignedPx
    std::vector<std::vector<float>> response;  ///< per channel, 256 linear values (code → exposure)
    size_t unexposed = 0;               ///< pixels saturated or black in every bracket
};

/// Merges 8-bit brackets. `encoded` are the images as their files hold them (values in [0, 1],
/// no colour transform: read them with ReadOptions{.colorSpace = "linear"}), all the same
/// size and channel count (3), `timesSec` their exposure times. Saturated and black codes get
/// weight 0 (Debevec's hat weighting); a pixel unexposed in all brackets takes its value from
/// the nearest usable bracket and is counted. When brackets are misaligned and `align` is off,
/// the merge still runs and `misaligned` says so (the caller decides).
Result<MergeResult> mergeBrackets(const std::vector<Image>& encoded, const std::vector<double>& timesSec,
                                  const MergeOptions& options = {});

} // namespace sphmap
