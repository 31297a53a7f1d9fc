#pragma once
// Output files, one policy for every writer (writeImage, writeMipChainExr, writeKtx2Cube): the
// target is checked before anything is written; the file is written to a temporary beside it,
// registered so that an interrupt (SIGINT) can remove it, and renamed over the target only when
// it is complete and synced (a device is written by copying the finished file to it).
#include <filesystem>
#include <string>

#include "sphmap/io.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphmap {

/// Registers a temporary file for removal; removes it on destruction unless released.
class TempFileGuard {
public:
    TempFileGuard() = default;
    ~TempFileGuard();
    TempFileGuard(const TempFileGuard&) = delete;
    TempFileGuard& operator=(const TempFileGuard&) = delete;
    void set(const std::string& path);
    /// The file became the output: do not remove it.
    void release();

private:
    int slot_ = -1;
    std::string path_;
};

/// The extension of a path in lower case (".exr"; "" for none).
std::string lowerExtension(const std::string& path);

/// An output path that passed checkOutputTarget.
struct OutputTarget {
    std::string path;           ///< as given; every message names it
    std::filesystem::path dir;  ///< its folder ("." for a bare name)
    /// An existing device or pipe (/dev/null, /dev/full): written by copying, never renamed over.
    bool device = false;
};

/// Checks an output path before anything is written: its folder exists, it is not a directory,
/// and an existing file is replaced only with `overwrite`. With `regularOnlyFor` naming a kind of
/// file ("a KTX2 file"), an existing device or pipe is refused ("… is written to a regular file,
/// not a device or pipe"); with it empty, a device is a target (OutputTarget::device).
/// (That no input is overwritten is the commands' check: they know the inputs.)
Result<OutputTarget> checkOutputTarget(const std::string& path, bool overwrite, const std::string& regularOnlyFor = {});

/// The temporary file a writer writes: `.NAME.tmp-PID-N<ext>` beside the target, or for a device
/// in the temporary folder. It is removed unless commit() makes it the output (always, for a
/// device, once copied).
class OutputFile {
public:
    OutputFile(OutputTarget target, const std::string& ext);
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;
    /// Where the writer writes.
    const std::string& path() const { return temp_; }
    /// The finished, synced file becomes the output: renamed over the target, or copied to the
    /// device with every write checked.
    Status commit();

private:
    OutputTarget target_;
    std::string temp_;
    TempFileGuard guard_;
};

/// Flushes a finished file to the disk (before it is renamed over anything); `path` is the
/// target the messages name.
Status syncFile(const std::string& file, const std::string& path);

/// v clamped to half's finite range (±65504), so that a half file never holds Inf; `count` is
/// raised for each value moved (WriteStats::clampedHalf).
inline float clampToHalf(float v, size_t& count) {
    constexpr float kHalfMax = 65504.0f;
    if (v > kHalfMax) return ++count, kHalfMax;
    if (v < -kHalfMax) return ++count, -kHalfMax;
    return v;
}

/// After a write: hands the counts to `stats` (when given) and warns of every clamping through
/// `reporter` (`ext` is the output's, as lowerExtension gives it).
void reportWrite(const WriteStats& counts, WriteStats* stats, const Reporter& reporter, const std::string& ext,
                 const std::string& path);

} // namespace sphmap
