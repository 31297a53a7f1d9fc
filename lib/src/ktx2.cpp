// A KTX 2.0 writer for uncompressed float cube maps, written from the Khronos KTX 2.0
// specification (file layout, level index, key/value data) and the Khronos Data Format
// Specification (the basic descriptor block). Only what sphmap writes: VK_FORMAT_R16G16B16A16_SFLOAT
// or VK_FORMAT_R32G32B32A32_SFLOAT, faceCount 6, no layers, no supercompression.
#include "sphmap/ktx2.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fcntl.h>
#include <system_error>
#include <unistd.h>

#include <Imath/half.h>

#include "io/temp_files.h"

namespace fs = std::filesystem;

namespace sphmap {

namespace {

/// Little-endian byte buffer (KTX2 is little-endian throughout).
struct Bytes {
    std::vector<uint8_t> data;
    void u8(uint32_t v) { data.push_back(uint8_t(v)); }
    void u16(uint32_t v) { u8(v & 0xff); u8(v >> 8); }
    void u32(uint32_t v) { u16(v & 0xffff); u16(v >> 16); }
    void u64(uint64_t v) { u32(uint32_t(v)); u32(uint32_t(v >> 32)); }
    void padTo(size_t alignment) { while (data.size() % alignment) data.push_back(0); }
    void put32(size_t at, uint32_t v) { for (int b = 0; b < 4; ++b) data[at + b] = uint8_t(v >> (8 * b)); }
    void put64(size_t at, uint64_t v) { put32(at, uint32_t(v)); put32(at + 4, uint32_t(v >> 32)); }
};

// Khronos Data Format Specification, basic descriptor block.
constexpr uint32_t kDfModelRgbsda = 1, kDfPrimariesBt709 = 1, kDfTransferLinear = 1;
constexpr uint32_t kDfSampleFloat = 0x80, kDfSampleSigned = 0x40;
constexpr uint32_t kDfChannelAlpha = 15;
constexpr uint32_t kFloatMinusOne = 0xBF800000u, kFloatOne = 0x3F800000u;  // sampleLower / sampleUpper of an sfloat

/// The data format descriptor of RGBA16F / RGBA32F: four float samples R, G, B, A.
void dataFormatDescriptor(Bytes& b, int bytesPerChannel) {
    const uint32_t blockSize = 24 + 16 * 4;
    b.u32(4 + blockSize);       // dfdTotalSize
    b.u32(0);                   // vendorId 0 (Khronos), descriptorType 0 (basic)
    b.u16(2);                   // versionNumber (Data Format Specification 1.3)
    b.u16(blockSize);           // descriptorBlockSize
    b.u8(kDfModelRgbsda);
    b.u8(kDfPrimariesBt709);
    b.u8(kDfTransferLinear);
    b.u8(0);                    // flags: alpha straight
    b.u32(0);                   // texelBlockDimension 0..3: 1×1×1×1, stored minus one
    b.u8(uint32_t(4 * bytesPerChannel));  // bytesPlane0: one texel
    for (int i = 1; i < 8; ++i) b.u8(0);
    const uint32_t channels[4] = {0, 1, 2, kDfChannelAlpha};
    for (int c = 0; c < 4; ++c) {
        b.u16(uint32_t(c * 8 * bytesPerChannel));    // bitOffset
        b.u8(uint32_t(8 * bytesPerChannel - 1));     // bitLength, minus one
        b.u8(channels[c] | kDfSampleFloat | kDfSampleSigned);
        b.u32(0);                                    // samplePosition 0..3
        b.u32(kFloatMinusOne);
        b.u32(kFloatOne);
    }
}

/// Key/value data: sorted by key, each entry a length, key NUL value, padded to 4 bytes.
void keyValueData(Bytes& b, std::vector<std::pair<std::string, std::string>> kv) {
    std::sort(kv.begin(), kv.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& [key, value] : kv) {
        b.u32(uint32_t(key.size() + 1 + value.size() + 1));  // string values end in NUL, as KTXwriter's must
        for (char c : key) b.u8(uint8_t(c));
        b.u8(0);
        for (char c : value) b.u8(uint8_t(c));
        b.u8(0);
        b.padTo(4);
    }
}

/// Writes `bytes` to `path` with every call checked, flushed to the disk.
Status writeAll(const std::string& path, const std::vector<uint8_t>& bytes) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) return Status::error(std::string("cannot write: ") + std::strerror(errno));
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int err = errno;
            ::close(fd);
            return Status::error(std::string("writing failed (disk full?): ") + std::strerror(err));
        }
        done += size_t(n);
    }
    if (::fsync(fd) != 0 && errno != EINVAL) {
        const int err = errno;
        ::close(fd);
        return Status::error(std::string("writing failed (disk full?): ") + std::strerror(err));
    }
    if (::close(fd) != 0) return Status::error(std::string("writing failed (disk full?): ") + std::strerror(errno));
    return {};
}

} // namespace

glm::ivec2 ktx2FaceTexel(int face, int i, int j, int n) {
    // KTX2 (Vulkan) face f at (s, t) = ((i + ½)/n, (j + ½)/n), sc = 2s − 1, tc = 2t − 1:
    //   +X (1, −tc, −sc)  −X (−1, −tc, sc)  +Y (sc, 1, tc)  −Y (sc, −1, −tc)  +Z (sc, −tc, 1)  −Z (−sc, −tc, −1)
    // sphmap's face f at (a, b) (docs/design.md): +X (1, −b, a), −X (−1, −b, −a), +Y (a, 1, −b),
    // −Y (a, −1, b), +Z (−a, −b, 1), −Z (a, −b, −1). So a = −sc, b = tc on ±X and ±Z (mirrored
    // left–right) and a = sc, b = −tc on ±Y (upside down).
    const bool yFace = face == 2 || face == 3;
    const int x = yFace ? i : n - 1 - i;
    const int y = yFace ? n - 1 - j : j;
    return {x, face * n + y};
}

Status writeKtx2Cube(const std::string& path, const std::vector<Image>& levels, const Ktx2Options& options,
                     WriteStats* stats) {
    if (path.empty()) return Status::error("empty output path");
    if (levels.empty() || levels[0].empty()) return Status::error("nothing to write (" + path + ")");
    const int n0 = levels[0].width;
    for (size_t l = 0; l < levels.size(); ++l) {
        const int n = std::max(1, n0 >> l);
        const Image& im = levels[l];
        if (im.width != n || im.height != 6 * n || im.channels < 1 || im.channels > 4)
            return Status::error("KTX2 cube level " + std::to_string(l) + " is " + std::to_string(im.width) + "×" +
                                 std::to_string(im.height) + ", expected a cube strip of " + std::to_string(n) + "×" +
                                 std::to_string(6 * n) + " (" + path + ")");
    }
    int maxLevels = 1;
    while ((n0 >> maxLevels) >= 1) ++maxLevels;
    if (int(levels.size()) > maxLevels)
        return Status::error("a KTX2 cube of " + std::to_string(n0) + " texels holds at most " + std::to_string(maxLevels) +
                             " levels, got " + std::to_string(levels.size()) + " (" + path + ")");

    auto target = checkOutputTarget(path, options.overwrite, "a KTX2 file");
    if (!target) return target.status();

    const int bytesPerChannel = options.half ? 2 : 4;
    const uint32_t texelBytes = uint32_t(4 * bytesPerChannel);
    const uint32_t levelCount = uint32_t(levels.size());

    Bytes b;
    const uint8_t id[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n'};
    b.data.assign(id, id + 12);
    b.u32(options.half ? kVkFormatR16G16B16A16Sfloat : kVkFormatR32G32B32A32Sfloat);
    b.u32(uint32_t(bytesPerChannel));  // typeSize
    b.u32(uint32_t(n0));               // pixelWidth
    b.u32(uint32_t(n0));               // pixelHeight (a cube's faces are square)
    b.u32(0);                          // pixelDepth
    b.u32(0);                          // layerCount: not an array
    b.u32(6);                          // faceCount
    b.u32(levelCount);
    b.u32(0);                          // supercompressionScheme: none
    const size_t indexAt = b.data.size();
    for (int i = 0; i < 4; ++i) b.u32(0);  // dfd offset/length, kvd offset/length: filled below
    b.u64(0);                              // sgdByteOffset: no supercompression global data
    b.u64(0);                              // sgdByteLength
    const size_t levelIndexAt = b.data.size();
    for (uint32_t l = 0; l < levelCount; ++l) b.u64(0), b.u64(0), b.u64(0);

    const size_t dfdAt = b.data.size();
    dataFormatDescriptor(b, bytesPerChannel);
    const size_t dfdLength = b.data.size() - dfdAt;
    const size_t kvdAt = b.data.size();
    auto kv = options.keyValues;
    kv.emplace_back("KTXwriter", "sphmap 0.1.0");
    keyValueData(b, kv);
    const size_t kvdLength = b.data.size() - kvdAt;
    b.put32(indexAt, uint32_t(dfdAt));
    b.put32(indexAt + 4, uint32_t(dfdLength));
    b.put32(indexAt + 8, uint32_t(kvdAt));
    b.put32(indexAt + 12, uint32_t(kvdLength));

    // Levels, the smallest first in the file, each aligned to lcm(texel size, 4); inside a level
    // the six faces in order, each face's rows top to bottom.
    WriteStats local;
    for (int l = int(levelCount) - 1; l >= 0; --l) {
        b.padTo(texelBytes);  // lcm(8 or 16, 4)
        const size_t at = b.data.size();
        const Image& im = levels[size_t(l)];
        const int n = im.width, nc = im.channels;
        for (int face = 0; face < 6; ++face)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const glm::ivec2 p = ktx2FaceTexel(face, i, j, n);
                    const float* s = im.at(p.x, p.y);
                    float rgba[4];
                    for (int c = 0; c < 3; ++c) rgba[c] = s[nc >= 3 ? c : 0];
                    rgba[3] = nc == 4 ? s[3] : nc == 2 ? s[1] : 1.0f;
                    for (float v : rgba) {
                        if (!std::isfinite(v)) v = 0.0f;  // never reached: the library's images are finite
                        if (options.half) {
                            b.u16(imath_float_to_half(clampToHalf(v, local.clampedHalf)));
                        } else {
                            uint32_t bits;
                            std::memcpy(&bits, &v, 4);
                            b.u32(bits);
                        }
                    }
                }
        const uint64_t length = b.data.size() - at;
        const size_t entry = levelIndexAt + size_t(l) * 24;
        b.put64(entry, at);
        b.put64(entry + 8, length);
        b.put64(entry + 16, length);  // uncompressedByteLength: the same without supercompression
    }

    OutputFile out(std::move(*target), ".ktx2");
    const std::string& writePath = out.path();
    if (Status s = writeAll(writePath, b.data); !s) return Status::error(s.message() + " (" + path + ")");
    std::error_code ec;
    if (fs::file_size(writePath, ec) != b.data.size() || ec)
        return Status::error("writing failed: the file came out short (" + path + ")");
    if (Status s = out.commit(); !s) return s;
    reportWrite(local, stats, options.reporter, ".ktx2", path);
    return {};
}

} // namespace sphmap
