// Every image read and write, through OpenImageIO. Writes go to a temporary file beside the
// destination and are renamed over it only when complete.
#include "sphmap/io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cerrno>
#include <vector>
#include <filesystem>
#include <random>
#include <system_error>
#include <unistd.h>

#include "sphmap/color.h"
#include "io/temp_files.h"

namespace fs = std::filesystem;
using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

namespace sphmap {

namespace {

std::string lowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

std::optional<double> floatAttr(const ImageSpec& spec, std::initializer_list<const char*> names) {
    for (const char* n : names) {
        if (const OIIO::ParamValue* p = spec.find_attribute(n)) {
            const TypeDesc t = p->type();
            if (t.basetype == TypeDesc::STRING) continue;
            const double v = spec.get_float_attribute(n, NAN);
            if (std::isfinite(v) && v > 0) return v;
        }
    }
    return std::nullopt;
}

std::optional<Layout> layoutFromSpec(const ImageSpec& spec) {
    const std::string own = spec.get_string_attribute("sphmap:layout");
    if (!own.empty())
        if (auto l = parseLayout(own)) return l;
    const std::string tf = spec.get_string_attribute("textureformat");
    if (tf == "LatLong Environment") return Layout::LatLong;
    if (tf == "CubeFace Environment") return Layout::CubeStrip;
    return std::nullopt;
}

FileInfo infoFromSpec(const std::string& path, const ImageInput& in, const ImageSpec& spec) {
    FileInfo info;
    info.path = path;
    info.format = in.format_name();
    info.pixelType = spec.format.c_str();
    info.bitsPerSample = spec.get_int_attribute("oiio:BitsPerSample", int(spec.format.size() * 8));
    info.fileChannels = spec.nchannels;
    info.width = spec.width;
    info.height = spec.height;
    info.tiled = spec.tile_width > 0;
    info.subimages = spec.get_int_attribute("oiio:subimages", 1);
    info.layoutAttribute = layoutFromSpec(spec);
    info.exposureTime = floatAttr(spec, {"ExposureTime", "Exif:ExposureTime"});
    info.focalLengthMm = floatAttr(spec, {"Exif:FocalLength", "FocalLength"});
    info.focalLength35mm = floatAttr(spec, {"Exif:FocalLengthIn35mmFilm", "FocalLengthIn35mmFilm"});
    info.fNumber = floatAttr(spec, {"FNumber", "Exif:FNumber"});
    info.iso = floatAttr(spec, {"Exif:PhotographicSensitivity", "Exif:ISOSpeedRatings"});
    return info;
}

Status checkReadable(const std::string& path) {
    std::error_code ec;
    const auto st = fs::status(path, ec);
    if (ec || !fs::exists(st)) return Status::error("no such file (" + path + ")");
    if (fs::is_directory(st)) return Status::error("is a directory, not an image (" + path + ")");
    if (access(path.c_str(), R_OK) != 0) return Status::error("cannot read file: permission denied (" + path + ")");
    if (fs::is_regular_file(st) && fs::file_size(path, ec) == 0) return Status::error("empty file (" + path + ")");
    return {};
}

std::string oiioError(const std::string& fallback) {
    std::string e = OIIO::geterror();
    while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
    return e.empty() ? fallback : e;
}

/// Reads a just-written file back completely; any reader complaint means it is not whole.
Status verifyWritten(const std::string& path, int width, int height) {
    auto in = ImageInput::open(path);
    if (!in) return Status::error("the written file does not read back: " + oiioError("unreadable"));
    const ImageSpec& spec = in->spec();
    if (spec.width != width || spec.height != height) return Status::error("the written file has the wrong size");
    std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    const bool ok = in->read_image(0, 0, 0, spec.nchannels, TypeDesc::FLOAT, pixels.data());
    const std::string err = in->geterror();
    if (!ok || !err.empty()) return Status::error("the written file does not read back: " + (err.empty() ? oiioError("read failed") : err.substr(0, err.find('\n'))));
    return {};
}

/// Copies a finished file to a device (/dev/stdout, /dev/full, a pipe), checking every write.
Status copyToDevice(const std::string& from, const std::string& device) {
    FILE* in = std::fopen(from.c_str(), "rb");
    if (!in) return Status::error("cannot reopen the temporary file (" + from + ")");
    FILE* out = std::fopen(device.c_str(), "wb");
    if (!out) {
        std::fclose(in);
        return Status::error(std::string("cannot write: ") + std::strerror(errno) + " (" + device + ")");
    }
    std::vector<char> buf(1 << 16);
    bool ok = true;
    int err = 0;
    size_t n;
    while (ok && (n = std::fread(buf.data(), 1, buf.size(), in)) > 0)
        if (std::fwrite(buf.data(), 1, n, out) != n) ok = false, err = errno;
    if (std::fflush(out) != 0 && ok) ok = false, err = errno;
    if (std::fclose(out) != 0 && ok) ok = false, err = errno;
    std::fclose(in);
    if (!ok) return Status::error(std::string("writing failed: ") + std::strerror(err) + " (" + device + ")");
    return {};
}

} // namespace

Result<FileInfo> readImageInfo(const std::string& path) {
    if (Status s = checkReadable(path); !s) return s;
    auto in = ImageInput::open(path);
    if (!in) return Status::error("not a readable image: " + oiioError("unknown format") + " (" + path + ")");
    return infoFromSpec(path, *in, in->spec());
}

Result<LoadedImage> readImage(const std::string& path, const ReadOptions& options) {
    if (Status s = checkReadable(path); !s) return s;
    auto in = ImageInput::open(path);
    if (!in) return Status::error("not a readable image: " + oiioError("unknown format") + " (" + path + ")");
    const ImageSpec spec = in->spec();
    LoadedImage out;
    out.info = infoFromSpec(path, *in, spec);
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        return Status::error("the image header has no pixels (" + path + ")");
    const uint64_t pixels = uint64_t(spec.width) * uint64_t(spec.height);
    if (pixels > options.maxPixels)
        return Status::error("image is " + std::to_string(spec.width) + "×" + std::to_string(spec.height) + " = " +
                             std::to_string(pixels) + " pixels, more than the limit of " + std::to_string(options.maxPixels) +
                             " (raise it with --max-pixels) (" + path + ")");
    const int fileNc = spec.nchannels;
    const int readNc = std::min(fileNc, 4);
    std::vector<float> raw;
    try {
        raw.resize(size_t(pixels) * size_t(readNc));
    } catch (const std::bad_alloc&) {
        return Status::error("not enough memory for " + std::to_string(pixels) + " pixels (" + path + ")");
    }
    const bool readOk = in->read_image(0, 0, 0, readNc, TypeDesc::FLOAT, raw.data());
    // The JPEG and TIFF readers report a truncated file ("Premature end of JPEG file", a strip
    // that could not be read) as an error message but still return success with the missing
    // part blank: any message from the reader means the pixels are not all there.
    std::string readerError = in->geterror();
    while (!readerError.empty() && (readerError.back() == '\n' || readerError.back() == ' ')) readerError.pop_back();
    if (!readOk || !readerError.empty()) {
        const std::string first = readerError.substr(0, readerError.find('\n'));
        return Status::error("cannot read pixels (truncated or corrupt file?): " +
                             (first.empty() ? oiioError("read failed") : first) + " (" + path + ")");
    }
    in->close();

    // Gray → RGB, gray+alpha → RGBA; more than 4 channels: the first 4.
    Image img;
    if (options.keepChannels || readNc == 3 || readNc == 4) {
        img.width = spec.width;
        img.height = spec.height;
        img.channels = readNc;
        img.pixels = std::move(raw);
    } else {
        img = Image(spec.width, spec.height, readNc == 1 ? 3 : 4);
        for (size_t i = 0; i < size_t(pixels); ++i) {
            float* o = img.pixels.data() + i * size_t(img.channels);
            const float* s = raw.data() + i * size_t(readNc);
            o[0] = o[1] = o[2] = s[0];
            if (readNc == 2) o[3] = s[1];
        }
    }
    // Colour: integer files are display-encoded (sRGB unless told); half/float are linear.
    std::string space = options.colorSpace;
    const bool integer = spec.format.basetype == TypeDesc::UINT8 || spec.format.basetype == TypeDesc::UINT16 ||
                         spec.format.basetype == TypeDesc::INT8 || spec.format.basetype == TypeDesc::INT16 ||
                         spec.format.basetype == TypeDesc::UINT32 || spec.format.basetype == TypeDesc::INT32;
    if (space.empty() || space == "auto") space = integer ? "srgb" : "linear";
    if (space != "linear" && space != "raw") {
        // Alpha stays as it is: colour only. OCIO's packed apply transforms RGB of RGBA only.
        if (Status s = toLinear(img, space); !s) return Status::error(s.message() + " (" + path + ")");
    }
    out.info.colorSpaceApplied = space;
    out.image = std::move(img);
    return out;
}

bool isDisplayFormat(const std::string& path) {
    const std::string ext = lowerExtension(path);
    return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tga" || ext == ".webp";
}

bool sameFile(const std::string& a, const std::string& b) {
    std::error_code ec;
    if (!fs::exists(a, ec) || !fs::exists(b, ec)) return false;
    return fs::equivalent(a, b, ec);
}

std::vector<std::string> cubeFacePaths(const std::string& path) {
    const fs::path p(path);
    const std::string stem = (p.parent_path() / p.stem()).string(), ext = p.extension().string();
    std::vector<std::string> out;
    for (const char* f : {"px", "nx", "py", "ny", "pz", "nz"}) out.push_back(stem + "_" + f + ext);
    return out;
}

Status writeImage(const std::string& path, const Image& image, const WriteOptions& options, WriteStats* stats) {
    if (image.empty() || image.channels < 1 || image.channels > 4) return Status::error("nothing to write (" + path + ")");
    if (path.empty()) return Status::error("empty output path");
    auto out = ImageOutput::create(path);
    if (!out)
        return Status::error("unknown output format '" + lowerExtension(path) +
                             "' (use .exr, .hdr, .png, .jpg or .tif) (" + path + ")");
    const std::string ext = lowerExtension(path);
    const bool display = isDisplayFormat(path);
    const bool exr = ext == ".exr";
    std::error_code ec;
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(dir, ec)) return Status::error("the output folder does not exist (" + dir.string() + ")");
    const bool existing = fs::exists(target, ec);
    if (existing && fs::is_directory(target, ec)) return Status::error("the output is a directory (" + path + ")");
    if (existing && !options.overwrite) return Status::error("the output exists; not replacing it (" + path + ")");
    // A device or pipe (/dev/null, /dev/full) is written directly: renaming over it would replace it.
    const bool direct = existing && !fs::is_regular_file(target, ec);

    // Prepare the pixels for the format.
    WriteStats local;
    std::vector<float> data = image.pixels;
    const int nc = image.channels;
    const int colourNc = nc >= 3 ? 3 : 1;
    TypeDesc fileType = TypeDesc::FLOAT;
    if (display) {
        const float gain = float(std::exp2(options.exposureStops));
        Image tmp(image.width, image.height, nc);
        tmp.pixels = std::move(data);
        if (gain != 1.0f)
            for (size_t i = 0; i < tmp.pixels.size(); ++i)
                if (int(i % size_t(nc)) < colourNc) tmp.pixels[i] *= gain;
        if (Status s = fromLinear(tmp, options.displayColorSpace); !s) return Status::error(s.message() + " (" + path + ")");
        for (float& v : tmp.pixels) {
            if (!(v >= 0.0f)) { v = 0.0f; ++local.clampedDisplay; }
            else if (v > 1.0f) { v = 1.0f; ++local.clampedDisplay; }
        }
        data = std::move(tmp.pixels);
        fileType = TypeDesc::UINT8;
    } else if (exr && options.half) {
        fileType = TypeDesc::HALF;
        for (float& v : data) {
            if (v > 65504.0f) { v = 65504.0f; ++local.clampedHalf; }
            else if (v < -65504.0f) { v = -65504.0f; ++local.clampedHalf; }
        }
    }
    if (!out->supports("alpha") && nc == 4 && display && ext != ".png") {
        // JPEG has no alpha: drop it.
    }
    int writeNc = nc;
    if ((ext == ".jpg" || ext == ".jpeg") && nc == 4) writeNc = 3;
    if (ext == ".hdr" && nc != 3) writeNc = 3;
    if (writeNc != nc) {
        std::vector<float> packed(image.pixelCount() * size_t(writeNc));
        for (size_t i = 0; i < image.pixelCount(); ++i)
            for (int c = 0; c < writeNc; ++c) packed[i * writeNc + c] = data[i * nc + std::min(c, nc - 1)];
        data = std::move(packed);
    }

    ImageSpec spec(image.width, image.height, writeNc, fileType);
    if (writeNc == 4) spec.alpha_channel = 3;
    if (exr) spec.attribute("compression", "zip");
    if (options.layout) {
        spec.attribute("sphmap:layout", std::string(layoutName(*options.layout)));
        if (*options.layout == Layout::LatLong) spec.attribute("textureformat", "LatLong Environment");
        if (*options.layout == Layout::CubeStrip) spec.attribute("textureformat", "CubeFace Environment");
    }
    spec.attribute("Software", "sphmap");

    // Always through a temporary file: beside the target (renamed over it), or for a device in
    // the temporary folder (copied to the device with checked writes, then removed).
    static std::atomic<unsigned> counter{0};
    const fs::path tempDir = direct ? fs::temp_directory_path(ec) : dir;
    const std::string writePath = (tempDir / ("." + target.filename().string() + ".tmp-" + std::to_string(getpid()) +
                                              "-" + std::to_string(counter++) + ext)).string();
    TempFileGuard guard;
    guard.set(writePath);
    if (!out->open(writePath, spec)) {
        return Status::error("cannot write: " + oiioError("open failed") + " (" + path + ")");
    }
    bool ok = out->write_image(TypeDesc::FLOAT, data.data());
    ok = out->close() && ok;
    // Some writers (OpenEXR through OIIO's IOProxy) flush their last bytes only when the output
    // object is destroyed: destroy it before the file is checked and renamed.
    out.reset();
    if (!ok) return Status::error("writing failed (disk full?): " + oiioError("write failed") + " (" + path + ")");
    // A file OIIO claims to have written but that is empty means the write did not happen.
    if (fs::file_size(writePath, ec) == 0 || ec) return Status::error("writing failed: the file came out empty (" + path + ")");
    // Some writers (PNG) do not check the final flush: read the file back, whole, before it
    // replaces anything, so that a disk that filled up part-way is noticed.
    if (Status v = verifyWritten(writePath, image.width, image.height); !v)
        return Status::error("writing failed (disk full?): " + v.message() + " (" + path + ")");
    if (direct) {
        if (Status c = copyToDevice(writePath, path); !c) return c;
    } else {
        fs::rename(writePath, target, ec);
        if (ec) return Status::error("cannot replace the output: " + ec.message() + " (" + path + ")");
        guard.release();
    }
    if (stats) *stats = local;
    if (local.clampedDisplay)
        options.reporter.warning(std::to_string(local.clampedDisplay) + " values outside [0, 1] clamped for " + ext +
                                 " output (" + path + ")");
    if (local.clampedHalf)
        options.reporter.warning(std::to_string(local.clampedHalf) + " values beyond half's range clamped to ±65504 (" + path + ")");
    return {};
}

} // namespace sphmap
