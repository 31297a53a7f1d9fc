#include "io/temp_files.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

#include "sphmap/io_signal.h"

namespace sphmap {

namespace {
constexpr int kSlots = 64;
constexpr int kPathMax = 4096;
char gPaths[kSlots][kPathMax];
std::atomic<bool> gUsed[kSlots];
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

} // namespace sphmap
