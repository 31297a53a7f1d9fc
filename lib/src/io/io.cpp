// Every image read and write. OpenEXR files go through the OpenEXR library directly
// (exr_direct.h); every other format through OpenImageIO, which is in libsphmap_io.so, opened on
// the first read or write that needs it (io_module.h, io_loader.cpp). This file keeps every
// policy: checks, colour, the pixel limit, temporary files. Writes go to a temporary file beside
// the destination, are checked and synced, and are renamed over it only when complete.
#include "sphmap/io.h"

#include <algorithm>
#include <cmath>
#include <vector>
#include <filesystem>
#include <system_error>
#include <unistd.h>

#include "sphmap/color.h"
#include "io/exr_direct.h"
#include "io/io_module.h"
#include "io/temp_files.h"

namespace fs = std::filesystem;

namespace sphmap {

namespace {

std::optional<Layout> layoutFromHeader(const iomod::Header& h) {
    if (!h.sphmapLayout.empty())
        if (auto l = parseLayout(h.sphmapLayout)) return l;
    if (h.textureFormat == "LatLong Environment") return Layout::LatLong;
    if (h.textureFormat == "CubeFace Environment") return Layout::CubeStrip;
    return std::nullopt;
}

FileInfo infoFromHeader(const std::string& path, const iomod::Header& h) {
    FileInfo info;
    info.path = path;
    info.format = h.format;
    info.pixelType = h.pixelType;
    info.bitsPerSample = h.bitsPerSample;
    info.fileChannels = h.channels;
    info.width = h.width;
    info.height = h.height;
    info.tiled = h.tiled;
    info.subimages = h.subimages;
    info.layoutAttribute = layoutFromHeader(h);
    info.exposureTime = h.exposureTime;
    info.focalLengthMm = h.focalLengthMm;
    info.focalLength35mm = h.focalLength35mm;
    info.fNumber = h.fNumber;
    info.iso = h.iso;
    return info;
}

/// The module's table, or the failure naming the module (and the file being read or written).
Result<const iomod::Table*> module(const std::string& path) {
    std::string error;
    if (const iomod::Table* t = iomod::ioModule(&error)) return t;
    return Status::error(error + " (" + path + ")");
}

/// Closes a reader of the module when it goes out of scope.
struct InputCloser {
    const iomod::Table* table = nullptr;
    void* input = nullptr;
    InputCloser() = default;
    InputCloser(const iomod::Table* t, void* i) : table(t), input(i) {}
    InputCloser(const InputCloser&) = delete;
    InputCloser& operator=(InputCloser&& o) noexcept {
        std::swap(table, o.table);
        std::swap(input, o.input);
        return *this;
    }
    ~InputCloser() { if (input) table->closeInput(input); }
};

Status checkReadable(const std::string& path) {
    std::error_code ec;
    const auto st = fs::status(path, ec);
    if (ec || !fs::exists(st)) return Status::error("no such file (" + path + ")");
    if (fs::is_directory(st)) return Status::error("is a directory, not an image (" + path + ")");
    if (access(path.c_str(), R_OK) != 0) return Status::error("cannot read file: permission denied (" + path + ")");
    if (fs::is_regular_file(st) && fs::file_size(path, ec) == 0) return Status::error("empty file (" + path + ")");
    return {};
}

/// An image open for reading: by the direct EXR reader, or by the module.
struct Opened {
    iomod::Header header;
    std::optional<exr::Reader> exr;
    InputCloser module;
    bool read(int channels, float* pixels, std::string* error) {
        if (exr) return exr->read(channels, pixels, error);
        return module.table->readInput(module.input, channels, pixels, error);
    }
};

/// Opens `path` for reading (the checks that need no library first): an EXR the direct reader
/// takes through OpenEXR, anything else (or an EXR OpenEXR refuses, for OIIO's words on it)
/// through the module.
Status openForReading(const std::string& path, int threads, Opened& in) {
    if (Status s = checkReadable(path); !s) return s;
    if (exr::hasExrMagic(path)) {
        std::string error;
        bool handled = false;
        if (auto r = exr::openExr(path, threads, &error, &handled)) {
            in.header = r->header();
            in.exr.emplace(std::move(*r));
            return {};
        }
    }
    auto mod = module(path);
    if (!mod) return mod.status();
    std::string error;
    in.module = InputCloser{*mod, (*mod)->openInput(path.c_str(), &in.header, &error)};
    if (!in.module.input) return Status::error("not a readable image: " + (error.empty() ? "unknown format" : error) + " (" + path + ")");
    return {};
}

} // namespace

std::vector<std::string> exrCompressionNames() { return exr::compressionNames(); }
bool isExrCompression(const std::string& name) { return exr::compressionFromName(name) >= 0; }

Result<FileInfo> readImageInfo(const std::string& path) {
    Opened in;
    if (Status s = openForReading(path, 1, in); !s) return s;
    FileInfo info = infoFromHeader(path, in.header);
    if (in.exr) info.compression = in.exr->compression();
    return info;
}

Result<LoadedImage> readImage(const std::string& path, const ReadOptions& options) {
    Opened in;
    if (Status s = openForReading(path, options.threads, in); !s) return s;
    const iomod::Header& spec = in.header;
    LoadedImage out;
    out.info = infoFromHeader(path, spec);
    if (in.exr) out.info.compression = in.exr->compression();
    if (spec.width <= 0 || spec.height <= 0 || spec.channels <= 0)
        return Status::error("the image header has no pixels (" + path + ")");
    const uint64_t pixels = uint64_t(spec.width) * uint64_t(spec.height);
    if (pixels > options.maxPixels)
        return Status::error("image is " + std::to_string(spec.width) + "×" + std::to_string(spec.height) + " = " +
                             std::to_string(pixels) + " pixels, more than the limit of " + std::to_string(options.maxPixels) +
                             " (raise it with --max-pixels) (" + path + ")");
    const int fileNc = spec.channels;
    const int readNc = std::min(fileNc, 4);
    PixelBuffer raw;
    try {
        raw.resize(size_t(pixels) * size_t(readNc));
    } catch (const std::bad_alloc&) {
        return Status::error("not enough memory for " + std::to_string(pixels) + " pixels (" + path + ")");
    }
    // Any message from the reader, even with success (truncated JPEG and TIFF), is a failure.
    std::string error;
    if (!in.read(readNc, raw.data(), &error))
        return Status::error("cannot read pixels (truncated or corrupt file?): " +
                             (error.empty() ? std::string("read failed") : error) + " (" + path + ")");
    in.exr.reset();
    in.module = InputCloser();  // closes the reader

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
    const bool integer = spec.integerSamples;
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

Result<LoadedImage> readImageOrFaces(const std::string& path, const ReadOptions& options) {
    const auto pos = path.rfind("_px.");
    if (pos == std::string::npos || !fs::exists(path.substr(0, pos) + "_nx" + path.substr(pos + 3))) return readImage(path, options);
    const std::vector<std::string> faces = cubeFacePaths(path.substr(0, pos) + path.substr(pos + 3));
    LoadedImage all;
    for (size_t f = 0; f < faces.size(); ++f) {
        auto r = readImage(faces[f], options);
        if (!r) return r.status();
        const Image& face = r->image;
        if (face.width != face.height) return Status::error("a cube face must be square (" + faces[f] + ")");
        if (f == 0) {
            all.info = r->info;
            all.image = Image(face.width, face.width * 6, face.channels);
        } else if (face.width != all.image.width || face.channels != all.image.channels) {
            return Status::error("cube faces differ in size or channels (" + faces[f] + " vs " + faces[0] + ")");
        }
        std::copy(face.pixels.begin(), face.pixels.end(), all.image.pixels.begin() + long(f * face.pixels.size()));
    }
    all.info.layoutAttribute = Layout::CubeFaces;
    all.info.height = all.image.height;
    return all;
}

Status writeImage(const std::string& path, const Image& image, const WriteOptions& options, WriteStats* stats) {
    if (image.empty() || image.channels < 1 || image.channels > 4) return Status::error("nothing to write (" + path + ")");
    if (path.empty()) return Status::error("empty output path");
    const std::string ext = lowerExtension(path);
    const bool display = isDisplayFormat(path);
    const bool exr = ext == ".exr";
    const std::string compression = options.compression.empty() ? std::string(kDefaultExrCompression) : options.compression;
    const int exrCompression = exr::compressionFromName(compression);
    if (exr && exrCompression < 0)
        return Status::error("unknown EXR compression '" + compression + "' (" + path + ")");
    // EXR is written by OpenEXR here; every other format by OIIO, in the module.
    const iomod::Table* mod = nullptr;
    if (!exr) {
        auto m = module(path);
        if (!m) return m.status();
        mod = *m;
        if (!mod->canWrite(path.c_str()))
            return Status::error("unknown output format '" + ext + "' (use .exr, .hdr, .png, .jpg or .tif) (" + path + ")");
    }
    auto target = checkOutputTarget(path, options.overwrite);
    if (!target) return target.status();

    // Prepare the pixels for the format: a copy only when they change.
    WriteStats local;
    PixelBuffer data;
    const float* pixels = image.pixels.data();
    const int nc = image.channels;
    const int colourNc = nc >= 3 ? 3 : 1;
    iomod::SampleType fileType = iomod::SampleType::Float;
    if (display) {
        const float gain = float(std::exp2(options.exposureStops));
        Image tmp = image;
        if (gain != 1.0f)
            for (size_t i = 0; i < tmp.pixels.size(); ++i)
                if (int(i % size_t(nc)) < colourNc) tmp.pixels[i] *= gain;
        if (Status s = fromLinear(tmp, options.displayColorSpace); !s) return Status::error(s.message() + " (" + path + ")");
        for (float& v : tmp.pixels) {
            if (!(v >= 0.0f)) { v = 0.0f; ++local.clampedDisplay; }
            else if (v > 1.0f) { v = 1.0f; ++local.clampedDisplay; }
        }
        data = std::move(tmp.pixels);
        pixels = data.data();
        fileType = iomod::SampleType::UInt8;
    } else if (exr && options.half) {
        fileType = iomod::SampleType::Half;
        data = image.pixels;
        for (float& v : data) v = clampToHalf(v, local.clampedHalf);
        pixels = data.data();
    }
    int writeNc = nc;
    if ((ext == ".jpg" || ext == ".jpeg") && nc == 4) writeNc = 3;
    if (ext == ".hdr" && nc != 3) writeNc = 3;
    if (writeNc != nc) {
        PixelBuffer packed(image.pixelCount() * size_t(writeNc));
        for (size_t i = 0; i < image.pixelCount(); ++i)
            for (int c = 0; c < writeNc; ++c) packed[i * writeNc + c] = pixels[i * nc + std::min(c, nc - 1)];
        data = std::move(packed);
        pixels = data.data();
    }

    iomod::WriteRequest request;
    request.width = image.width;
    request.height = image.height;
    request.channels = writeNc;  // 4: the last is alpha
    request.type = fileType;
    request.zipCompression = exr;
    exr::WriteRequest exrRequest;
    exrRequest.width = image.width;
    exrRequest.height = image.height;
    exrRequest.channels = writeNc;
    exrRequest.half = fileType == iomod::SampleType::Half;
    exrRequest.compression = exrCompression;
    exrRequest.threads = options.threads;
    if (options.layout) {
        request.sphmapLayout = exrRequest.sphmapLayout = std::string(layoutName(*options.layout));
        if (*options.layout == Layout::LatLong) request.textureFormat = "LatLong Environment", exrRequest.envmap = 0;
        if (*options.layout == Layout::CubeStrip) request.textureFormat = "CubeFace Environment", exrRequest.envmap = 1;
    }

    // Always through a temporary file: beside the target (renamed over it), or for a device in
    // the temporary folder (copied to the device with checked writes, then removed).
    OutputFile out(std::move(*target), ext);
    const std::string& writePath = out.path();
    std::string error;
    if (exr) {
        // Every write checked and the file synced by the writer; then its structure read back
        // (header, offset table, chunk headers), not its pixels.
        if (!exr::writeExr(writePath, exrRequest, pixels, &error))
            return Status::error("writing failed: " + error + " (" + path + ")");
        if (!exr::verifyExr(writePath, exrRequest, &error)) return Status::error("writing failed: " + error + " (" + path + ")");
    } else {
        switch (mod->writeFile(writePath.c_str(), &request, pixels, &error)) {
        case iomod::WriteResult::Ok: break;
        case iomod::WriteResult::UnknownFormat:
            return Status::error("unknown output format '" + ext + "' (use .exr, .hdr, .png, .jpg or .tif) (" + path + ")");
        case iomod::WriteResult::OpenFailed: return Status::error("cannot write: " + error + " (" + path + ")");
        case iomod::WriteResult::WriteFailed:
            return Status::error("writing failed (disk full?): " + error + " (" + path + ")");
        }
        // A file OIIO claims to have written but that is empty means the write did not happen.
        std::error_code ec;
        if (fs::file_size(writePath, ec) == 0 || ec) return Status::error("writing failed: the file came out empty (" + path + ")");
        if (Status s = syncFile(writePath, path); !s) return s;
        // Some writers (PNG) do not check the final flush: read the file back, whole, before it
        // replaces anything, so that a disk that filled up part-way is noticed.
        if (!mod->verifyFile(writePath.c_str(), image.width, image.height, &error))
            return Status::error("writing failed (disk full?): " + error + " (" + path + ")");
    }
    if (Status s = out.commit(); !s) return s;
    reportWrite(local, stats, options.reporter, ext, path);
    return {};
}

} // namespace sphmap
