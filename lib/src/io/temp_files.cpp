#include "io/temp_files.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <vector>
#include <fcntl.h>
#include <unistd.h>

#include "sphmap/io_signal.h"

namespace fs = std::filesystem;

namespace sphmap {

namespace {
constexpr int kSlots = 64;
constexpr int kPathMax = 4096;
char gPaths[kSlots][kPathMax];
std::atomic<bool> gUsed[kSlots];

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

TempFileGuard::~TempFileGuard() {
    if (!path_.empty()) ::unlink(path_.c_str());
    if (slot_ >= 0) gUsed[slot_].store(false);
}

void TempFileGuard::set(const std::string& path) {
    // A library that calls exit() on a write error (libjpeg's default error handler does)
    // skips every destructor: remove the temporaries at exit too.
    static const bool atExit = [] { return std::atexit([] { removeTemporaryFiles(); }) == 0; }();
    (void)atExit;
    path_ = path;
    if (path.size() >= kPathMax) return;
    for (int i = 0; i < kSlots; ++i) {
        bool expected = false;
        if (gUsed[i].compare_exchange_strong(expected, true)) {
            std::memcpy(gPaths[i], path.c_str(), path.size() + 1);
            slot_ = i;
            return;
        }
    }
}

void TempFileGuard::release() {
    if (slot_ >= 0) gUsed[slot_].store(false);
    slot_ = -1;
    path_.clear();
}

void removeTemporaryFiles() noexcept {
    for (int i = 0; i < kSlots; ++i)
        if (gUsed[i].load()) ::unlink(gPaths[i]);  // async-signal-safe
}

std::string lowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

Result<OutputTarget> checkOutputTarget(const std::string& path, bool overwrite, const std::string& regularOnlyFor) {
    std::error_code ec;
    const fs::path target(path);
    OutputTarget out;
    out.path = path;
    out.dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(out.dir, ec)) return Status::error("the output folder does not exist (" + out.dir.string() + ")");
    const bool existing = fs::exists(target, ec);
    if (existing && fs::is_directory(target, ec)) return Status::error("the output is a directory (" + path + ")");
    const bool device = existing && !fs::is_regular_file(target, ec);
    if (device && !regularOnlyFor.empty())
        return Status::error(regularOnlyFor + " is written to a regular file, not a device or pipe (" + path + ")");
    if (existing && !overwrite) return Status::error("the output exists; not replacing it (" + path + ")");
    // A device or pipe (/dev/null, /dev/full) is written directly: renaming over it would replace it.
    out.device = device;
    return out;
}

OutputFile::OutputFile(OutputTarget target, const std::string& ext) : target_(std::move(target)) {
    static std::atomic<unsigned> counter{0};
    std::error_code ec;
    const fs::path dir = target_.device ? fs::temp_directory_path(ec) : target_.dir;
    // Appended piece by piece: `"." + string&&` draws a false -Wrestrict from GCC 12.
    std::string name = ".";
    name += fs::path(target_.path).filename().string();
    name += ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(counter++) + ext;
    temp_ = (dir / name).string();
    guard_.set(temp_);
}

Status OutputFile::commit() {
    if (target_.device) return copyToDevice(temp_, target_.path);
    std::error_code ec;
    fs::rename(temp_, fs::path(target_.path), ec);
    if (ec) return Status::error("cannot replace the output: " + ec.message() + " (" + target_.path + ")");
    guard_.release();
    return {};
}

Status syncFile(const std::string& file, const std::string& path) {
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Status::error(std::string("cannot reopen the written file: ") + std::strerror(errno) + " (" + path + ")");
    const bool ok = ::fsync(fd) == 0 || errno == EINVAL || errno == EROFS;
    const int err = errno;
    ::close(fd);
    if (!ok) return Status::error(std::string("writing failed: sync: ") + std::strerror(err) + " (" + path + ")");
    return {};
}

void reportWrite(const WriteStats& counts, WriteStats* stats, const Reporter& reporter, const std::string& ext,
                 const std::string& path) {
    if (stats) *stats = counts;
    if (counts.clampedDisplay)
        reporter.warning(std::to_string(counts.clampedDisplay) + " values outside [0, 1] clamped for " + ext + " output (" +
                         path + ")");
    if (counts.clampedHalf)
        reporter.warning(std::to_string(counts.clampedHalf) + " values beyond half's range clamped to ±65504 (" + path + ")");
}

} // namespace sphmap
