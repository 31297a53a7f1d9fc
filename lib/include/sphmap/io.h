#pragma once
// Every image read and write goes through here (OpenImageIO underneath, in the module
// libsphmap_io.so that the first read or write opens: lib/src/io/io_module.h).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/projection.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphmap {

/// What a file held before conversion to float.
struct FileInfo {
    std::string path;
    std::string format;        ///< "openexr", "hdr", "png", "jpeg", "tiff"...
    std::string pixelType;     ///< "uint8", "uint16", "half", "float"...
    int bitsPerSample = 0;
    int fileChannels = 0;      ///< channels in the file (the Image has 3 or 4)
    int width = 0, height = 0;
    int subimages = 1;
    bool tiled = false;
    std::string compression;   ///< an EXR's compression ("zip", "piz"...; "" for other formats)
    std::optional<Layout> layoutAttribute;  ///< from EXR envmap or sphmap:layout
    std::string colorSpaceApplied;          ///< the input transform applied ("srgb", "linear")
    std::optional<double> exposureTime;     ///< EXIF ExposureTime (s)
    std::optional<double> focalLengthMm;    ///< EXIF FocalLength
    std::optional<double> focalLength35mm;  ///< EXIF FocalLengthIn35mmFilm
    std::optional<double> fNumber;
    std::optional<double> iso;
};

struct ReadOptions {
    /// Input colour space: "" = automatic (sRGB for 8-bit and 16-bit integer files, linear for
    /// half/float), or a name colorSpaceNames() lists, or a colour space of the $OCIO config.
    std::string colorSpace;
    /// Refuse files with more pixels than this before allocating (the header is read first).
    uint64_t maxPixels = uint64_t(1) << 28;  // 268 M pixels, 3.2 GB as RGBA float
    /// Keep the file's channel count (1..4) instead of turning gray into RGB.
    bool keepChannels = false;
    /// Decoding threads for EXR (OpenEXR's pool); 0 = all cores.
    int threads = 0;
};

struct LoadedImage {
    Image image;
    FileInfo info;
};

/// Reads an image as float linear RGB or RGBA (gray → RGB, gray+alpha → RGBA, >4 channels: the
/// first 4). The message names the file on failure.
Result<LoadedImage> readImage(const std::string& path, const ReadOptions& options = {});
/// readImage, except that a name *_px.ext with *_nx.ext beside it is the first of six cube-face
/// files (cubeFacePaths' names and order), read as one cube (layout CubeFaces, the faces stacked).
Result<LoadedImage> readImageOrFaces(const std::string& path, const ReadOptions& options = {});
/// Reads only the header.
Result<FileInfo> readImageInfo(const std::string& path);

struct WriteOptions {
    /// Write EXR as half (values beyond ±65504 are clamped to ±65504 and counted, never Inf).
    bool half = false;
    /// Layout to record in the file (EXR envmap attribute for latlong / cube strip,
    /// sphmap:layout for every layout).
    std::optional<Layout> layout;
    /// For 8/16-bit outputs (PNG, JPEG, 8-bit TIFF): the display transform applied to the
    /// linear values ("srgb" default; "linear" writes the values as they are).
    std::string displayColorSpace = "srgb";
    /// Exposure (stops) applied before the display transform, for previews.
    double exposureStops = 0.0;
    /// Allow replacing an existing file (it is replaced atomically either way).
    bool overwrite = true;
    Reporter reporter;
    /// EXR compression, a name exrCompressionNames() lists; "" = kDefaultExrCompression. Other
    /// formats ignore it.
    std::string compression;
    /// Encoding threads for EXR (OpenEXR's pool); 0 = all cores.
    int threads = 0;
};

/// The EXR compression written when none is asked for (docs/performance.md has the size and
/// time of each on environment maps).
inline constexpr const char* kDefaultExrCompression = "zip";
/// The EXR compressions by name: none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab
/// (pxr24, b44, b44a, dwaa and dwab are lossy).
std::vector<std::string> exrCompressionNames();
/// Is this one of exrCompressionNames()?
bool isExrCompression(const std::string& name);

/// What writeImage changed to fit the format.
struct WriteStats {
    size_t clampedDisplay = 0;  ///< values outside [0, 1] clamped for an 8/16-bit output
    size_t clampedHalf = 0;     ///< values beyond half's range clamped
};

/// Writes the image whole or not at all: to a temporary file beside `path`, then renamed over
/// it. Fails (and leaves `path` as it was) when the folder is not writable, the disk is full...
Status writeImage(const std::string& path, const Image& image, const WriteOptions& options = {},
                  WriteStats* stats = nullptr);

/// Is this path's format one with 8- or 16-bit integer samples (PNG, JPEG...)?
bool isDisplayFormat(const std::string& path);

/// Are two paths the same file (after resolving links)? False when either does not exist.
bool sameFile(const std::string& a, const std::string& b);

/// Cube faces as six files: the names written for `path` ("out.exr" → "out_px.exr" ...), in
/// the order +X, −X, +Y, −Y, +Z, −Z.
std::vector<std::string> cubeFacePaths(const std::string& path);

} // namespace sphmap
