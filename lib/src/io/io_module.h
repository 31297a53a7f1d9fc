#pragma once
// The table between libsphmap and libsphmap_io.so, the module that holds every use of
// OpenImageIO. Loading OIIO costs ~0.3 s of CPU in the dynamic loader (its 260-library closure;
// docs/design.md, "Architecture"), so the programs do not link it: io.cpp opens the module with
// dlopen on the first read or write (io_loader.cpp) and calls it through this table.
//
// The module knows nothing of the rest of the library: no colour conversion, no temporary-file
// registry (the SIGINT cleanup's state stays in the program, once), no Reporter, no layouts. It
// opens, reads and writes files, and returns OIIO's words as strings; io.cpp keeps every policy.
//
// Both sides are built by the same build with the same compiler and standard library, so the
// table passes std::string and std::optional; abiVersion and tableSize catch a stale module.
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace sphmap::iomod {

/// Bump whenever a struct below or the Table changes.
constexpr int kAbiVersion = 2;

/// A file's header, as OIIO reports it.
struct Header {
    std::string format;      ///< OIIO's format name ("openexr", "png"...)
    std::string pixelType;   ///< "uint8", "half"...
    int bitsPerSample = 0;
    int channels = 0, width = 0, height = 0;
    int subimages = 1;
    bool tiled = false;
    bool integerSamples = false;  ///< 8/16/32-bit integer samples (display-encoded files)
    std::string sphmapLayout;     ///< the "sphmap:layout" attribute ("" if absent)
    std::string textureFormat;    ///< the "textureformat" attribute ("" if absent)
    std::optional<double> exposureTime, focalLengthMm, focalLength35mm, fNumber, iso;  ///< finite, > 0
};

enum class SampleType { Float, Half, UInt8 };

/// What to write: interleaved float pixels converted to `type` by OIIO.
struct WriteRequest {
    int width = 0, height = 0, channels = 0;
    SampleType type = SampleType::Float;
    bool zipCompression = false;  ///< EXR "compression" = "zip"
    std::string sphmapLayout;     ///< "" = no "sphmap:layout" attribute
    std::string textureFormat;    ///< "" = no "textureformat" attribute
};

enum class WriteResult { Ok = 0, UnknownFormat, OpenFailed, WriteFailed };

/// A tiled, mip-mapped file (OpenEXR): levels[0] the largest, each level OpenEXR's rounded-down
/// half of the one before, every level present (OpenEXR's MIPMAP_LEVELS mode needs them all).
struct MipWriteRequest {
    int channels = 0;
    SampleType type = SampleType::Float;
    int tileSize = 64;
    std::vector<int> widths, heights;
    std::vector<const float*> pixels;  ///< interleaved, one pointer per level
    std::string sphmapLayout;          ///< "" = no "sphmap:layout" attribute
    std::string textureFormat;         ///< "" = none; else OpenEXR's envmap attribute follows it
    std::vector<std::pair<std::string, std::string>> attributes;  ///< extra string attributes
};

struct Table {
    int abiVersion;
    size_t tableSize;  ///< sizeof(Table) as the module was built

    /// Opens a file for reading: an opaque reader, or nullptr with OIIO's error (or "") in *error.
    void* (*openInput)(const char* path, Header* header, std::string* error);
    /// Reads the first `channels` channels of subimage 0 as float into `pixels` (width × height ×
    /// channels). False with the reader's first error line (or "") when it failed, or when the
    /// reader complained while returning success (truncated JPEG and TIFF do).
    bool (*readInput)(void* input, int channels, float* pixels, std::string* error);
    void (*closeInput)(void* input);

    /// Is there a writer for this path's extension?
    bool (*canWrite)(const char* path);
    /// Writes the file whole (the writer destroyed before returning, so every byte is flushed).
    WriteResult (*writeFile)(const char* path, const WriteRequest* request, const float* pixels, std::string* error);
    /// Reads a just-written file back completely; false with the message when it is not whole.
    bool (*verifyFile)(const char* path, int width, int height, std::string* error);

    /// Writes a tiled, mip-mapped file whole (as writeFile does).
    WriteResult (*writeMipmappedFile)(const char* path, const MipWriteRequest* request, std::string* error);
    /// Reads every level of a just-written mip-mapped file back; false with the message when
    /// a level is missing, has the wrong size or does not read.
    bool (*verifyMipmappedFile)(const char* path, const MipWriteRequest* request, std::string* error);
};

/// The table, or nullptr with the message (naming the module path and dlerror()) in *error.
/// Loads the module on the first call; thread-safe; the module stays loaded until exit.
const Table* ioModule(std::string* error);

} // namespace sphmap::iomod

/// The module's one exported symbol (dlsym'd by name).
#define SPHMAP_IO_MODULE_ENTRY "sphmap_io_module_table"
extern "C" const sphmap::iomod::Table* sphmap_io_module_table();
