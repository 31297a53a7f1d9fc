#pragma once
// Glossy maps: convolution of an environment with a Kernel on the sphere, in any layout.
//
// How (docs/design.md, blur): a level blurred by a lobe of core width σ needs only a few texels per σ.
// The source is reduced (area weights) to a latlong working map of that density, convolved
// there by brute force with solid-angle weights and energy truncation (a latlong row sees the
// same neighbourhood at every longitude, so each pair of rows is one precomputed circular 1-D
// filter), and the result is resampled (bicubic) to the requested layout and size. The methods
// differ only in how many working texels per σ they use; `exact` uses enough that the
// remaining error is below the resampling error of the output.
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/kernel.h"
#include "sphmap/projection.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphmap {

/// Auto: the cheapest tier whose measured error is below BlurOptions::maxError. Exact: the
/// reference. Fast: a fixed cheap tier. Image: the lecture's 2-D Gaussian on the image
/// (approximate: it ignores the projection's distortion and seams).
enum class BlurMethod { Auto, Exact, Fast, Image };

std::optional<BlurMethod> parseBlurMethod(std::string_view name);
std::string_view blurMethodName(BlurMethod method);
std::string blurMethodList();

/// One row of the table `auto` chooses from: a working density and the worst error the
/// benchmark measured with it (bench_blur, σ = 2°..60°, 1024² sphere map and 2048×1024
/// latlong, against the closed-form vMF convolution).
struct BlurTier {
    const char* name;
    double texelsPerSigma;   ///< working-latlong texels per core σ
    double measuredError;    ///< worst solid-angle-weighted relative RMSE measured
};
/// The tiers, cheapest first; the last is `exact`.
const std::vector<BlurTier>& blurTiers();

struct BlurOptions {
    BlurMethod method = BlurMethod::Auto;
    /// For Auto: the largest relative RMSE acceptable (the tier table decides).
    double maxError = 0.005;
    /// Energy fraction the truncation may leave out (the weights are renormalised, so a
    /// constant stays constant). 0 = the default for the kernel (1e-6; 1e-3 for GGX's fat tail).
    double tail = 0.0;
    /// Overrides the tier's working density (texels per σ) when > 0 (benchmarks, tests).
    double texelsPerSigma = 0.0;
    /// Method Image only: the Gaussian's σ in pixels of the source image. 0 = from the kernel's
    /// core σ at the image centre (pixels per radian there).
    double imageSigmaPx = 0.0;
    int threads = 0;
    Reporter reporter;
    /// Label for progress reports ("level 2/6").
    std::string label = "blur";
};

/// What one blur did.
struct BlurStats {
    std::string tier;           ///< the tier used ("exact", "fast-2", "image", "copy")
    int workHeight = 0;         ///< latlong working height (width 2×); 0 for copy / image
    double texelsPerSigma = 0;  ///< working density used
    double truncationDeg = 0;   ///< kernel support radius used
    double taps = 0;            ///< kernel taps summed (working texels × support)
    size_t negativeClamped = 0; ///< bicubic undershoots clamped to 0 in the final resample
};

/// Blurs `src` (laid out as `srcProj`) with `kernel`, writing a map laid out as `dstProj`
/// (which may be the same layout and size). With an alpha channel (4 channels), alpha is a
/// mask: colours are averaged over covered texels only and the output alpha is the covered
/// fraction of the kernel.
Result<Image> blur(const Image& src, const Projection& srcProj, const Kernel& kernel,
                   const Projection& dstProj, const BlurOptions& options = {}, BlurStats* stats = nullptr);

/// A chain of levels from one source. Reduced sources are shared between levels.
Result<std::vector<Image>> blurChain(const Image& src, const Projection& srcProj,
                                     const std::vector<std::unique_ptr<Kernel>>& kernels,
                                     const Projection& dstProj, const BlurOptions& options = {},
                                     std::vector<BlurStats>* stats = nullptr);

/// The lecture's glossy map: cv::GaussianBlur of the image with σ in pixels (reflected
/// border), texels outside the map set to 0.
Result<Image> blurImageSpace(const Image& src, const Projection& proj, double sigmaPx);

/// Pixels per radian at the centre of a map (where a sphere map or latlong is best sampled):
/// converts an angular σ to the lecture's pixel σ.
double pixelsPerRadianAtCentre(const Projection& proj);

/// cmgen's roughness schedule: level l of n has linear roughness α = (l/(n−1))²; returns the
/// GGX kernels (level 0 is a mirror: α = 0 gives a kernel narrower than any texel, a copy).
std::vector<std::unique_ptr<Kernel>> roughnessSchedule(int levels);

/// "%d" in a path pattern replaced by the level (printf-style, e.g. "glossy_%d.exr",
/// "glossy_%02d.exr"); empty when the pattern has no single integer conversion.
std::optional<std::string> levelPath(const std::string& pattern, int level);

} // namespace sphmap
