#pragma once
// One resampler from any projection to any other.
#include "sphmap/image.h"
#include "sphmap/projection.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphmap {

enum class Filter { Nearest, Bilinear, Bicubic, Area };

/// Parses "nearest", "bilinear", "bicubic", "area".
std::optional<Filter> parseFilter(std::string_view name);
std::string_view filterName(Filter filter);
std::string filterNameList();

struct ResampleOptions {
    Filter filter = Filter::Bilinear;
    /// Source-frame direction = sourceFromDest · destination-frame direction.
    Mat3 sourceFromDest = Mat3(1.0);
    /// Worker threads; 0 = library default (all cores).
    int threads = 0;
    /// Maximum sub-samples per axis for Filter::Area (the footprint's extent decides below it;
    /// only the sphere map's outermost rim rings reach it).
    int maxAreaSamples = 64;
    /// Write alpha 0 where the destination texel has no source (outside the disc...): adds an
    /// alpha channel when the source has none and some destination texel has no data.
    bool addAlpha = false;
    Reporter reporter;
};

/// Figures of one resample.
struct ResampleStats {
    size_t negativeClamped = 0;  ///< bicubic samples whose undershoot below 0 was clamped to the smallest tap
    size_t emptyTexels = 0;      ///< destination texels (on the map) that had no source data
};

/// Resamples `src` (laid out as `srcProj`) into a new image laid out as `dstProj`. Texels
/// outside the destination map are 0.
Result<Image> resample(const Image& src, const Projection& srcProj, const Projection& dstProj,
                       const ResampleOptions& options = {}, ResampleStats* stats = nullptr);

/// The same, into `dst` (its storage is reused when it already has the destination's size):
/// the form for repeated calls. `dst` must not be `src`.
Status resampleInto(Image& dst, const Image& src, const Projection& srcProj, const Projection& dstProj,
                    const ResampleOptions& options = {}, ResampleStats* stats = nullptr);

/// Samples `src` at one continuous image position with the given filter (bilinear for Area).
/// Writes `src.channels` values to out.
void sampleAt(const Image& src, const Projection& srcProj, const Vec2& pixel, Filter filter, float* out);

} // namespace sphmap
