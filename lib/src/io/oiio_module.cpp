// libsphmap_io.so: every use of OpenImageIO, behind the table of io/io_module.h. Built as a
// MODULE library (not part of the static libsphmap: the glob leaves *_module.cpp out) and
// opened with dlopen by io_loader.cpp on the first image read or write.
#include "io/io_module.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <exception>
#include <initializer_list>
#include <memory>
#include <vector>

using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

namespace {

using namespace sphmap::iomod;

std::string trimmed(std::string e) {
    while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
    return e;
}

/// OIIO's global error message, or `fallback`.
std::string oiioError(const std::string& fallback) {
    std::string e = trimmed(OIIO::geterror());
    return e.empty() ? fallback : e;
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

void fillHeader(const ImageInput& in, const ImageSpec& spec, Header* h) {
    h->format = in.format_name();
    h->pixelType = spec.format.c_str();
    h->bitsPerSample = spec.get_int_attribute("oiio:BitsPerSample", int(spec.format.size() * 8));
    h->channels = spec.nchannels;
    h->width = spec.width;
    h->height = spec.height;
    h->tiled = spec.tile_width > 0;
    h->subimages = spec.get_int_attribute("oiio:subimages", 1);
    const auto b = spec.format.basetype;
    h->integerSamples = b == TypeDesc::UINT8 || b == TypeDesc::UINT16 || b == TypeDesc::INT8 || b == TypeDesc::INT16 ||
                        b == TypeDesc::UINT32 || b == TypeDesc::INT32;
    h->sphmapLayout = spec.get_string_attribute("sphmap:layout");
    h->textureFormat = spec.get_string_attribute("textureformat");
    h->exposureTime = floatAttr(spec, {"ExposureTime", "Exif:ExposureTime"});
    h->focalLengthMm = floatAttr(spec, {"Exif:FocalLength", "FocalLength"});
    h->focalLength35mm = floatAttr(spec, {"Exif:FocalLengthIn35mmFilm", "FocalLengthIn35mmFilm"});
    h->fNumber = floatAttr(spec, {"FNumber", "Exif:FNumber"});
    h->iso = floatAttr(spec, {"Exif:PhotographicSensitivity", "Exif:ISOSpeedRatings"});
}

std::string exceptionText(const char* what) { return std::string("OpenImageIO failed: ") + what; }

// Nothing may throw across the table: every entry catches and reports.

void* openInput(const char* path, Header* header, std::string* error) try {
    auto in = ImageInput::open(path);
    if (!in) {
        *error = oiioError("");
        return nullptr;
    }
    fillHeader(*in, in->spec(), header);
    return in.release();
} catch (const std::exception& e) {
    *error = exceptionText(e.what());
    return nullptr;
}

bool readInput(void* input, int channels, float* pixels, std::string* error) try {
    auto* in = static_cast<ImageInput*>(input);
    const bool ok = in->read_image(0, 0, 0, channels, TypeDesc::FLOAT, pixels);
    // The JPEG and TIFF readers report a truncated file ("Premature end of JPEG file", a strip
    // that could not be read) as an error message but still return success with the missing
    // part blank: any message from the reader means the pixels are not all there.
    const std::string readerError = trimmed(in->geterror());
    if (ok && readerError.empty()) return true;
    const std::string first = readerError.substr(0, readerError.find('\n'));
    *error = first.empty() ? oiioError("") : first;
    return false;
} catch (const std::exception& e) {
    *error = exceptionText(e.what());
    return false;
}

void closeInput(void* input) {
    std::unique_ptr<ImageInput> in(static_cast<ImageInput*>(input));
    try {
        if (in) in->close();
    } catch (...) {
    }
}

bool canWrite(const char* path) try {
    return ImageOutput::create(path) != nullptr;
} catch (...) {
    return false;
}

WriteResult writeFile(const char* path, const WriteRequest* r, const float* pixels, std::string* error) try {
    auto out = ImageOutput::create(path);
    if (!out) {
        *error = oiioError("");
        return WriteResult::UnknownFormat;
    }
    const TypeDesc type = r->type == SampleType::Half ? TypeDesc::HALF
                          : r->type == SampleType::UInt8 ? TypeDesc::UINT8 : TypeDesc::FLOAT;
    ImageSpec spec(r->width, r->height, r->channels, type);
    if (r->channels == 4) spec.alpha_channel = 3;
    if (r->zipCompression) spec.attribute("compression", "zip");
    if (!r->sphmapLayout.empty()) spec.attribute("sphmap:layout", r->sphmapLayout);
    if (!r->textureFormat.empty()) spec.attribute("textureformat", r->textureFormat);
    spec.attribute("Software", "sphmap");
    if (!out->open(path, spec)) {
        *error = oiioError("open failed");
        return WriteResult::OpenFailed;
    }
    bool ok = out->write_image(TypeDesc::FLOAT, pixels);
    ok = out->close() && ok;
    // Some writers (OpenEXR through OIIO's IOProxy) flush their last bytes only when the output
    // object is destroyed: destroy it before the caller checks and renames the file.
    out.reset();
    if (!ok) {
        *error = oiioError("write failed");
        return WriteResult::WriteFailed;
    }
    return WriteResult::Ok;
} catch (const std::exception& e) {
    *error = exceptionText(e.what());
    return WriteResult::WriteFailed;
}

bool verifyFile(const char* path, int width, int height, std::string* error) try {
    auto in = ImageInput::open(path);
    if (!in) {
        *error = "the written file does not read back: " + oiioError("unreadable");
        return false;
    }
    const ImageSpec& spec = in->spec();
    if (spec.width != width || spec.height != height) {
        *error = "the written file has the wrong size";
        return false;
    }
    std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    const bool ok = in->read_image(0, 0, 0, spec.nchannels, TypeDesc::FLOAT, pixels.data());
    const std::string err = in->geterror();
    if (!ok || !err.empty()) {
        *error = "the written file does not read back: " + (err.empty() ? oiioError("read failed") : err.substr(0, err.find('\n')));
        return false;
    }
    return true;
} catch (const std::exception& e) {
    *error = "the written file does not read back: " + exceptionText(e.what());
    return false;
}

WriteResult writeMipmappedFile(const char* path, const MipWriteRequest* r, std::string* error) try {
    auto out = ImageOutput::create(path);
    if (!out) {
        *error = oiioError("");
        return WriteResult::UnknownFormat;
    }
    if (!out->supports("tiles") || !out->supports("mipmap")) {
        *error = std::string("the ") + out->format_name() + " writer cannot write mip-mapped files";
        return WriteResult::UnknownFormat;
    }
    // Encoded in memory, then written with checked writes: OpenEXR's tiled writer waits forever
    // when the disk fills under it (OpenEXR 3.1; oiiotool -otex hangs the same way).
    if (!out->supports("ioproxy")) {
        *error = std::string("the ") + out->format_name() + " writer cannot write to memory";
        return WriteResult::UnknownFormat;
    }
    OIIO::Filesystem::IOVecOutput memory;
    out->set_ioproxy(&memory);
    const TypeDesc type = r->type == SampleType::Half ? TypeDesc::HALF : TypeDesc::FLOAT;
    bool ok = true;
    for (size_t l = 0; l < r->pixels.size() && ok; ++l) {
        ImageSpec spec(r->widths[l], r->heights[l], r->channels, type);
        if (r->channels == 4) spec.alpha_channel = 3;
        spec.tile_width = spec.tile_height = r->tileSize;
        spec.attribute("compression", "zip");
        // A texture format makes OIIO write MIPMAP_LEVELS, sizes rounded down: level l is max(1, ⌊size / 2^l⌋).
        if (!r->sphmapLayout.empty()) spec.attribute("sphmap:layout", r->sphmapLayout);
        if (!r->textureFormat.empty()) spec.attribute("textureformat", r->textureFormat);
        for (const auto& [name, value] : r->attributes) spec.attribute(name, value);
        spec.attribute("Software", "sphmap");
        if (!out->open(path, spec, l == 0 ? ImageOutput::Create : ImageOutput::AppendMIPLevel)) {
            *error = trimmed(out->geterror());
            if (error->empty()) *error = oiioError("open failed");
            return WriteResult::OpenFailed;
        }
        ok = out->write_image(TypeDesc::FLOAT, r->pixels[l]);
    }
    ok = out->close() && ok;
    std::string writerError = trimmed(out->geterror());
    out.reset();
    if (!ok) {
        *error = writerError.empty() ? oiioError("write failed") : writerError;
        return WriteResult::WriteFailed;
    }
    const std::vector<unsigned char>& bytes = memory.buffer();
    const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        *error = std::strerror(errno);
        return WriteResult::OpenFailed;
    }
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        done += size_t(n);
    }
    const int writeErrno = done < bytes.size() ? (errno ? errno : ENOSPC) : 0;
    const bool synced = writeErrno == 0 && ::fsync(fd) == 0;
    const int syncErrno = errno;
    const bool closed = ::close(fd) == 0;
    if (writeErrno || !synced || !closed) {
        *error = std::strerror(writeErrno ? writeErrno : syncErrno);
        return WriteResult::WriteFailed;
    }
    return WriteResult::Ok;
} catch (const std::exception& e) {
    *error = exceptionText(e.what());
    return WriteResult::WriteFailed;
}

bool verifyMipmappedFile(const char* path, const MipWriteRequest* r, std::string* error) try {
    auto in = ImageInput::open(path);
    if (!in) {
        *error = "the written file does not read back: " + oiioError("unreadable");
        return false;
    }
    for (size_t l = 0; l < r->widths.size(); ++l) {
        if (!in->seek_subimage(0, int(l))) {
            *error = "the written file lacks mip level " + std::to_string(l);
            return false;
        }
        const ImageSpec& spec = in->spec();
        if (spec.width != r->widths[l] || spec.height != r->heights[l]) {
            *error = "mip level " + std::to_string(l) + " of the written file has the wrong size";
            return false;
        }
        std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
        const bool ok = in->read_image(0, int(l), 0, spec.nchannels, TypeDesc::FLOAT, pixels.data());
        const std::string err = in->geterror();
        if (!ok || !err.empty()) {
            *error = "mip level " + std::to_string(l) + " of the written file does not read back: " +
                     (err.empty() ? oiioError("read failed") : err.substr(0, err.find('\n')));
            return false;
        }
    }
    if (in->seek_subimage(0, int(r->widths.size()))) {
        *error = "the written file has more mip levels than were written";
        return false;
    }
    return true;
} catch (const std::exception& e) {
    *error = "the written file does not read back: " + exceptionText(e.what());
    return false;
}

const Table kTable = {kAbiVersion, sizeof(Table), openInput, readInput, closeInput, canWrite, writeFile, verifyFile,
                      writeMipmappedFile, verifyMipmappedFile};

} // namespace

extern "C" __attribute__((visibility("default"))) const sphmap::iomod::Table* sphmap_io_module_table() { return &kTable; }
