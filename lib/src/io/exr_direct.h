#pragma once
// OpenEXR read and written through the OpenEXR library itself, without OpenImageIO: the whole job
// of most sphmap commands (an EXR in, an EXR out), which then never loads OIIO's module and its
// ~260 libraries (io_module.h). io.cpp keeps every policy (checks, colour, the pixel limit,
// temporary files, clamping for half); this file opens, reads, writes and checks files.
//
// What it takes: a single-part flat (not deep) scanline or tiled file whose channels are one of
// the sets OIIO would give in the same order: any one channel (gray), X + A, R G, R G B, R G B A, all
// sampled 1:1 and half or float. Anything else (multipart, deep, layers, more channels, uint
// samples) is left to the module (`openExr` returns nullopt), which reads it as before.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/io_module.h"

namespace sphmap::exr {

/// Is this the OpenEXR magic number (the first 4 bytes of the file)?
bool hasExrMagic(const std::string& path);

/// An EXR open for reading.
class Reader {
public:
    ~Reader();
    Reader(Reader&&) noexcept;
    /// The header in the module's words (format "openexr", pixel type "half" / "float"...).
    const iomod::Header& header() const { return header_; }
    /// The file's compression, by its name in compressionNames() ("" if none of those).
    const std::string& compression() const { return compression_; }
    /// Reads the first `channels` channels (≤ header().channels) as float into `pixels` (width ×
    /// height × channels). False with the library's message in *error.
    bool read(int channels, float* pixels, std::string* error);

private:
    friend std::optional<Reader> openExr(const std::string&, int, std::string*, bool*);
    struct Impl;
    explicit Reader(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
    iomod::Header header_;
    std::string compression_;
};

/// Opens `path` (which has the EXR magic) with `threads` decoding threads (0 = all cores).
/// nullopt with *handled = false: not a file this reader takes (the module reads it); nullopt
/// with *handled = true: the library refused it, *error says why.
std::optional<Reader> openExr(const std::string& path, int threads, std::string* error, bool* handled);

/// EXR compressions by name ("none", "zip", ...), in the order `compressionNames` lists them.
/// -1 for a name it does not know.
int compressionFromName(const std::string& name);
std::vector<std::string> compressionNames();

/// What to write (the pixels interleaved float, `channels` of them: 1 = Y, 2 = R G (as OIIO names
/// them), 3 = R G B, 4 = R G B A).
struct WriteRequest {
    int width = 0, height = 0, channels = 0;
    bool half = false;
    int compression = 0;          ///< from compressionFromName
    int threads = 0;              ///< 0 = all cores
    std::string sphmapLayout;     ///< "" = none
    int envmap = -1;              ///< Imf::Envmap (0 latlong, 1 cube), -1 = none
};

/// Writes `path` (a new file): every write's return checked, the file synced to the disk before
/// it is closed. False with the reason (strerror for a failed write) in *error.
bool writeExr(const std::string& path, const WriteRequest& request, const float* pixels, std::string* error);

/// Checks that a file `writeExr` wrote is whole without decoding it: the header reads back
/// through the library with the size asked for, the chunk offset table is complete, and the
/// chunks it points to follow one another to the end of the file, each with the scanline and a
/// size that fits. False with the reason.
bool verifyExr(const std::string& path, const WriteRequest& request, std::string* error);

} // namespace sphmap::exr
