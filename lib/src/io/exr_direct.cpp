// OpenEXR through the OpenEXR library, for io.cpp. See exr_direct.h.
#include "io/exr_direct.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <atomic>
#include <map>
#include <mutex>
#include <thread>

#include <Imath/half.h>
#include <OpenEXR/Iex.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfEnvmapAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfRationalAttribute.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfVersion.h>
#include <OpenEXR/openexr.h>

#include "sphmap/parallel.h"

namespace sphmap::exr {

namespace {

int threadCount(int threads) {
    if (threads > 0) return threads;
    const unsigned hw = std::thread::hardware_concurrency();
    return hw > 0 ? int(hw) : 1;
}

/// OpenEXR's decoding and encoding threads: one global pool, sized for this call.
void useThreads(int threads) {
    const int n = threadCount(threads);
    if (Imf::globalThreadCount() != n) Imf::setGlobalThreadCount(n);
}

/// A finite, positive number attribute of any of these names, as OIIO would report it.
std::optional<double> numberAttr(const Imf::Header& h, std::initializer_list<const char*> names) {
    for (const char* n : names) {
        double v = NAN;
        if (auto* f = h.findTypedAttribute<Imf::FloatAttribute>(n)) v = f->value();
        else if (auto* d = h.findTypedAttribute<Imf::DoubleAttribute>(n)) v = d->value();
        else if (auto* i = h.findTypedAttribute<Imf::IntAttribute>(n)) v = i->value();
        else if (auto* r = h.findTypedAttribute<Imf::RationalAttribute>(n)) v = double(r->value());
        if (std::isfinite(v) && v > 0) return v;
    }
    return std::nullopt;
}

std::string stringAttr(const Imf::Header& h, const char* name) {
    if (auto* s = h.findTypedAttribute<Imf::StringAttribute>(name)) return s->value();
    return {};
}

/// Scanlines per chunk of each compression (the OpenEXR file format's table).
int linesPerChunk(Imf::Compression c) {
    switch (c) {
    case Imf::ZIP_COMPRESSION:
    case Imf::PXR24_COMPRESSION: return 16;
    case Imf::PIZ_COMPRESSION:
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION:
    case Imf::DWAA_COMPRESSION: return 32;
    case Imf::DWAB_COMPRESSION: return 256;
    default: return 1;
    }
}

const std::vector<std::pair<std::string, Imf::Compression>>& compressionTable() {
    static const std::vector<std::pair<std::string, Imf::Compression>> t = {
        {"none", Imf::NO_COMPRESSION},    {"rle", Imf::RLE_COMPRESSION},     {"zips", Imf::ZIPS_COMPRESSION},
        {"zip", Imf::ZIP_COMPRESSION},    {"piz", Imf::PIZ_COMPRESSION},     {"pxr24", Imf::PXR24_COMPRESSION},
        {"b44", Imf::B44_COMPRESSION},    {"b44a", Imf::B44A_COMPRESSION},   {"dwaa", Imf::DWAA_COMPRESSION},
        {"dwab", Imf::DWAB_COMPRESSION}};
    return t;
}

/// An output stream on a file descriptor that checks every write: a failure is remembered
/// (OpenEXR writes the offset table from a destructor that swallows exceptions) and thrown.
class FdOStream final : public Imf::OStream {
public:
    FdOStream(const char* path, int fd) : Imf::OStream(path), fd_(fd) {}
    void write(const char c[], int n) override {
        size_t done = 0;
        while (done < size_t(n)) {
            const ssize_t w = ::pwrite(fd_, c + done, size_t(n) - done, off_t(pos_ + done));
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) fail(w < 0 ? errno : ENOSPC);
            done += size_t(w);
        }
        pos_ += uint64_t(n);
    }
    uint64_t tellp() override { return pos_; }
    void seekp(uint64_t pos) override { pos_ = pos; }
    int error() const { return error_; }

private:
    [[noreturn]] void fail(int err) {
        if (!error_) error_ = err;
        throw Iex::IoExc(std::strerror(err));
    }
    int fd_;
    uint64_t pos_ = 0;
    int error_ = 0;
};

/// pread of exactly n bytes; false on a short read.
bool readAt(int fd, uint64_t offset, void* buf, size_t n) {
    size_t done = 0;
    while (done < n) {
        const ssize_t r = ::pread(fd, static_cast<char*>(buf) + done, n - done, off_t(offset + done));
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return false;
        done += size_t(r);
    }
    return true;
}

int32_t le32(const unsigned char* p) { return int32_t(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24); }
uint64_t le64(const unsigned char* p) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = v << 8 | p[i];
    return v;
}

} // namespace

bool hasExrMagic(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    unsigned char m[4];
    const bool ok = readAt(fd, 0, m, 4) && le32(m) == Imf::MAGIC;
    ::close(fd);
    return ok;
}

struct Reader::Impl {
    std::string path;
    std::unique_ptr<Imf::InputFile> file;
    std::vector<std::string> channels;  ///< file channel names, in the order they are returned
    int threads = 0;
    bool core = false;  ///< read through OpenEXRCore (readScanlinesCore) rather than Imf::InputFile
};

Reader::Reader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Reader::~Reader() = default;
Reader::Reader(Reader&&) noexcept = default;

std::optional<Reader> openExr(const std::string& path, int threads, std::string* error, bool* handled) {
    *handled = false;
    // Multipart and deep files (the version field's flags) are the module's.
    {
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) return std::nullopt;
        unsigned char v[8];
        const bool ok = readAt(fd, 0, v, 8);
        ::close(fd);
        if (!ok || le32(v) != Imf::MAGIC) return std::nullopt;
        const int version = le32(v + 4);
        if (Imf::isMultiPart(version) || Imf::isNonImage(version)) return std::nullopt;
    }
    auto impl = std::make_unique<Reader::Impl>();
    impl->threads = threads;
    impl->path = path;
    try {
        useThreads(threads);
        impl->file = std::make_unique<Imf::InputFile>(path.c_str(), threadCount(threads));
    } catch (const std::exception& e) {
        *handled = true;
        *error = e.what();
        return std::nullopt;
    }
    const Imf::Header& h = impl->file->header();
    // The channels, in OIIO's order for the sets taken here.
    std::map<std::string, Imf::Channel> chans;
    bool half = true, plain = true;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
        const Imf::Channel& c = it.channel();
        if (c.xSampling != 1 || c.ySampling != 1 || c.type == Imf::UINT) plain = false;
        if (c.type == Imf::FLOAT) half = false;
        chans.emplace(it.name(), c);
    }
    const auto has = [&](std::initializer_list<const char*> names) {
        if (chans.size() != names.size()) return false;
        for (const char* n : names)
            if (!chans.count(n)) return false;
        return true;
    };
    std::vector<std::string>& order = impl->channels;
    if (chans.size() == 1) order = {chans.begin()->first};
    else if (chans.size() == 2 && chans.count("A")) order = {chans.begin()->first == "A" ? std::next(chans.begin())->first : chans.begin()->first, "A"};
    else if (has({"R", "G"})) order = {"R", "G"};
    else if (has({"R", "G", "B"})) order = {"R", "G", "B"};
    else if (has({"R", "G", "B", "A"})) order = {"R", "G", "B", "A"};
    if (order.empty() || !plain) return std::nullopt;

    *handled = true;
    // OpenEXRCore 3.1 cannot decode DWA, garbles B44 with two float channels, and its unpacker
    // puts interleaved half RGBA in the file's channel order (A B G R) whatever the pointers say
    // (test_exr_io caught all three): the core reads float scanline files of the compressions
    // that test passes through it, Imf::InputFile everything else.
    const Imf::Compression comp = h.compression();
    impl->core = !half && !h.hasTileDescription() &&
                 (comp == Imf::NO_COMPRESSION || comp == Imf::RLE_COMPRESSION || comp == Imf::ZIPS_COMPRESSION ||
                  comp == Imf::ZIP_COMPRESSION || comp == Imf::PIZ_COMPRESSION || comp == Imf::PXR24_COMPRESSION);
    const Imath::Box2i dw = h.dataWindow();
    Reader r(std::move(impl));
    iomod::Header& out = r.header_;
    out.format = "openexr";
    out.pixelType = half ? "half" : "float";
    out.bitsPerSample = half ? 16 : 32;
    out.channels = int(order.size());
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, hgt = int64_t(dw.max.y) - dw.min.y + 1;
    out.width = w > 0 && w <= INT32_MAX ? int(w) : 0;
    out.height = hgt > 0 && hgt <= INT32_MAX ? int(hgt) : 0;
    out.subimages = 1;
    out.tiled = h.hasTileDescription();
    out.integerSamples = false;
    out.sphmapLayout = stringAttr(h, "sphmap:layout");
    for (const auto& [name, c] : compressionTable())
        if (c == h.compression()) r.compression_ = name;
    if (Imf::hasEnvmap(h)) {
        const Imf::Envmap e = Imf::envmap(h);
        if (e == Imf::ENVMAP_LATLONG) out.textureFormat = "LatLong Environment";
        else if (e == Imf::ENVMAP_CUBE) out.textureFormat = "CubeFace Environment";
    }
    out.exposureTime = numberAttr(h, {"expTime", "ExposureTime", "Exif:ExposureTime"});
    out.focalLengthMm = numberAttr(h, {"Exif:FocalLength", "FocalLength"});
    out.focalLength35mm = numberAttr(h, {"Exif:FocalLengthIn35mmFilm", "FocalLengthIn35mmFilm"});
    out.fNumber = numberAttr(h, {"aperture", "FNumber", "Exif:FNumber"});
    out.iso = numberAttr(h, {"isoSpeed", "Exif:PhotographicSensitivity", "Exif:ISOSpeedRatings"});
    return r;
}

namespace {

/// The core library's last message on this thread (it reports through a callback, printing to
/// stderr by default: the message goes into the error instead).
thread_local std::string tCoreMessage;

std::string coreError(exr_result_t rv) {
    std::string m = tCoreMessage.empty() ? std::string(exr_get_default_error_message(rv)) : tCoreMessage;
    tCoreMessage.clear();
    return m;
}

/// A scanline file's pixels through OpenEXR's C core (OpenEXRCore): its unpackers write the
/// interleaved float buffer directly, several times faster than the C++ library's per-sample
/// frame-buffer copy for float files (docs/performance.md), and the chunks are decoded in
/// parallel. False with the message when the file cannot be read whole.
bool readScanlinesCore(const std::string& path, const std::vector<std::string>& names, int channels, int width,
                       float* pixels, int threads, std::string* error) {
    exr_context_t ctx = nullptr;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.flags |= EXR_CONTEXT_FLAG_SILENT_HEADER_PARSE;
    init.error_handler_fn = [](exr_const_context_t, exr_result_t, const char* msg) { tCoreMessage = msg ? msg : ""; };
    tCoreMessage.clear();
    exr_result_t rv = exr_start_read(&ctx, path.c_str(), &init);
    if (rv != EXR_ERR_SUCCESS) {
        *error = coreError(rv);
        if (ctx) exr_finish(&ctx);
        return false;
    }
    struct Finish {
        exr_context_t* c;
        ~Finish() { exr_finish(c); }
    } finish{&ctx};
    exr_attr_box2i_t dw;
    int32_t lines = 0, chunks = 0;
    if ((rv = exr_get_data_window(ctx, 0, &dw)) != EXR_ERR_SUCCESS || (rv = exr_get_scanlines_per_chunk(ctx, 0, &lines)) != EXR_ERR_SUCCESS ||
        (rv = exr_get_chunk_count(ctx, 0, &chunks)) != EXR_ERR_SUCCESS || lines <= 0) {
        *error = coreError(rv);
        return false;
    }
    const size_t pixelStride = sizeof(float) * size_t(channels), lineStride = pixelStride * size_t(width);
    std::atomic<bool> failed{false};
    std::string firstError;
    std::mutex errorMutex;
    // Chunks in groups of 8 per task: the split depends only on the chunk count.
    const int group = 8, groups = (chunks + group - 1) / group;
    sphmap::parallelFor(groups, 1, threads, [&](int g0, int g1) {
        exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
        bool initialised = false;
        for (int k = g0 * group; k < std::min(chunks, g1 * group) && !failed; ++k) {
            exr_chunk_info_t ci;
            exr_result_t r = exr_read_scanline_chunk_info(ctx, 0, dw.min.y + k * lines, &ci);
            if (r == EXR_ERR_SUCCESS) r = initialised ? exr_decoding_update(ctx, 0, &ci, &dec) : exr_decoding_initialize(ctx, 0, &ci, &dec);
            if (r == EXR_ERR_SUCCESS) {
                initialised = true;
                uint8_t* row = reinterpret_cast<uint8_t*>(pixels) + size_t(ci.start_y - dw.min.y) * lineStride;
                for (int c = 0; c < dec.channel_count; ++c) {
                    exr_coding_channel_info_t& ch = dec.channels[c];
                    ch.decode_to_ptr = nullptr;
                    for (int i = 0; i < channels; ++i)
                        if (names[size_t(i)] == ch.channel_name) {
                            ch.decode_to_ptr = row + sizeof(float) * size_t(i);
                            ch.user_pixel_stride = int32_t(pixelStride);
                            ch.user_line_stride = int32_t(lineStride);
                            ch.user_data_type = EXR_PIXEL_FLOAT;
                            ch.user_bytes_per_element = 4;
                        }
                }
                r = exr_decoding_choose_default_routines(ctx, 0, &dec);
            }
            if (r == EXR_ERR_SUCCESS) r = exr_decoding_run(ctx, 0, &dec);
            if (r != EXR_ERR_SUCCESS) {
                std::lock_guard<std::mutex> lock(errorMutex);
                if (!failed) firstError = "scanline " + std::to_string(dw.min.y + k * lines) + ": " + coreError(r);
                failed = true;
            }
        }
        if (initialised) exr_decoding_destroy(ctx, &dec);
    });
    if (failed) *error = firstError;
    return !failed;
}

} // namespace

bool Reader::read(int channels, float* pixels, std::string* error) {
    if (impl_->core)
        return readScanlinesCore(impl_->path, impl_->channels, std::min(channels, int(impl_->channels.size())), header_.width,
                                 pixels, impl_->threads, error);
    try {
        useThreads(impl_->threads);
        const Imath::Box2i dw = impl_->file->header().dataWindow();
        const size_t xs = sizeof(float) * size_t(channels), ys = xs * size_t(header_.width);
        Imf::FrameBuffer fb;
        for (int c = 0; c < channels && c < int(impl_->channels.size()); ++c)
            fb.insert(impl_->channels[size_t(c)], Imf::Slice::Make(Imf::FLOAT, pixels + c, dw, xs, ys));
        impl_->file->setFrameBuffer(fb);
        impl_->file->readPixels(dw.min.y, dw.max.y);
        return true;
    } catch (const std::exception& e) {
        *error = e.what();
        return false;
    }
}

int compressionFromName(const std::string& name) {
    for (const auto& [n, c] : compressionTable())
        if (n == name) return int(c);
    return -1;
}

std::vector<std::string> compressionNames() {
    std::vector<std::string> out;
    for (const auto& [n, c] : compressionTable()) out.push_back(n);
    return out;
}

bool writeExr(const std::string& path, const WriteRequest& r, const float* pixels, std::string* error) {
    static const char* kNames[4][4] = {{"Y"}, {"R", "G"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    if (r.channels < 1 || r.channels > 4 || r.width <= 0 || r.height <= 0) {
        *error = "nothing to write";
        return false;
    }
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) {
        *error = std::strerror(errno);
        return false;
    }
    FdOStream stream(path.c_str(), fd);
    bool ok = true;
    try {
        useThreads(r.threads);
        Imf::Header h(r.width, r.height);
        h.compression() = Imf::Compression(r.compression);
        const Imf::PixelType type = r.half ? Imf::HALF : Imf::FLOAT;
        for (int c = 0; c < r.channels; ++c) h.channels().insert(kNames[r.channels - 1][c], Imf::Channel(type));
        h.insert("Software", Imf::StringAttribute("sphmap"));
        if (!r.sphmapLayout.empty()) h.insert("sphmap:layout", Imf::StringAttribute(r.sphmapLayout));
        if (r.envmap >= 0) Imf::addEnvmap(h, Imf::Envmap(r.envmap));
        // OpenEXR converts types when reading only: half is converted here (io.cpp has clamped
        // the values to half's range).
        std::vector<Imath::half> halves;
        const char* base = reinterpret_cast<const char*>(pixels);
        size_t sample = sizeof(float);
        if (r.half) {
            const size_t count = size_t(r.width) * size_t(r.height) * size_t(r.channels);
            halves.resize(count);
            const int blocks = int((count + 65535) / 65536);
            sphmap::parallelFor(blocks, 1, r.threads, [&](int b0, int b1) {
                for (size_t i = size_t(b0) * 65536; i < std::min(count, size_t(b1) * 65536); ++i) halves[i] = Imath::half(pixels[i]);
            });
            base = reinterpret_cast<const char*>(halves.data());
            sample = sizeof(Imath::half);
        }
        const size_t xs = sample * size_t(r.channels), ys = xs * size_t(r.width);
        Imf::FrameBuffer fb;
        for (int c = 0; c < r.channels; ++c)
            fb.insert(kNames[r.channels - 1][c], Imf::Slice(type, const_cast<char*>(base + sample * size_t(c)), xs, ys));
        // The file object writes the offset table when it is destroyed (a failure there is seen
        // through the stream's error, not an exception).
        Imf::OutputFile file(stream, h, threadCount(r.threads));
        file.setFrameBuffer(fb);
        file.writePixels(r.height);
    } catch (const std::exception& e) {
        ok = false;
        *error = stream.error() ? std::strerror(stream.error()) : e.what();
    }
    if (ok && stream.error()) {
        ok = false;
        *error = std::strerror(stream.error());
    }
    // On the disk before the caller renames it over anything.
    if (ok && ::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
        ok = false;
        *error = std::string("sync failed: ") + std::strerror(errno);
    }
    if (::close(fd) != 0 && ok) {
        ok = false;
        *error = std::strerror(errno);
    }
    return ok;
}

bool verifyExr(const std::string& path, const WriteRequest& r, std::string* error) {
    // The header, through the library: it parses and says the size and compression asked for.
    try {
        Imf::InputFile in(path.c_str(), 1);
        const Imath::Box2i dw = in.header().dataWindow();
        if (dw.min.x != 0 || dw.min.y != 0 || dw.max.x != r.width - 1 || dw.max.y != r.height - 1) {
            *error = "the written file has the wrong size";
            return false;
        }
        if (int(in.header().compression()) != r.compression || !in.isComplete()) {
            *error = "the written file's header or chunk table is not what was written";
            return false;
        }
    } catch (const std::exception& e) {
        *error = std::string("the written file does not read back: ") + e.what();
        return false;
    }
    // The chunks, by hand: the offset table follows the header; chunk k holds scanline
    // k·lines, and the chunks lie end to end up to the end of the file.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        *error = std::string("the written file does not open: ") + std::strerror(errno);
        return false;
    }
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    const off_t fileSize = ::lseek(fd, 0, SEEK_END);
    const auto bad = [&](const std::string& why) {
        *error = "the written file is not whole: " + why;
        return false;
    };
    if (fileSize <= 8) return bad("too short");
    // The header: magic, version, then attributes (name\0 type\0 int32 size, value) up to an
    // empty name. Read in growing pieces (it is usually well under a kilobyte).
    std::vector<unsigned char> head;
    size_t pos = 8;
    const auto need = [&](size_t end) {
        if (end <= head.size()) return true;
        if (end > size_t(fileSize)) return false;
        const size_t want = std::min(size_t(fileSize), std::max(end, head.size() * 2 + 4096));
        const size_t old = head.size();
        head.resize(want);
        return readAt(fd, old, head.data() + old, want - old);
    };
    const auto readName = [&](std::string& s) {
        s.clear();
        while (true) {
            if (!need(pos + 1)) return false;
            const char c = char(head[pos++]);
            if (!c) return true;
            if (s.size() > 255) return false;
            s.push_back(c);
        }
    };
    if (!need(8)) return bad("no header");
    std::string name, type;
    while (true) {
        if (!readName(name)) return bad("the header is cut short");
        if (name.empty()) break;
        if (!readName(type) || !need(pos + 4)) return bad("the header is cut short");
        const int32_t size = le32(head.data() + pos);
        if (size < 0) return bad("a header attribute has a negative size");
        pos += 4 + size_t(size);
        if (!need(pos)) return bad("the header is cut short");
    }
    const int lines = linesPerChunk(Imf::Compression(r.compression));
    const size_t chunks = (size_t(r.height) + size_t(lines) - 1) / size_t(lines);
    std::vector<unsigned char> table(chunks * 8);
    if (!readAt(fd, pos, table.data(), table.size())) return bad("the chunk offset table is cut short");
    uint64_t expected = pos + table.size();
    for (size_t k = 0; k < chunks; ++k) {
        const uint64_t offset = le64(table.data() + 8 * k);
        if (offset != expected) return bad("chunk " + std::to_string(k) + " is not where the table says");
        unsigned char ch[8];
        if (!readAt(fd, offset, ch, 8)) return bad("chunk " + std::to_string(k) + " is missing");
        const int32_t y = le32(ch), size = le32(ch + 4);
        if (y != int32_t(k * size_t(lines)) || size <= 0) return bad("chunk " + std::to_string(k) + " has a bad header");
        expected = offset + 8 + uint64_t(size);
        if (expected > uint64_t(fileSize)) return bad("chunk " + std::to_string(k) + " is cut short");
    }
    if (expected != uint64_t(fileSize)) return bad("it does not end where the last chunk does");
    return true;
}

} // namespace sphmap::exr
