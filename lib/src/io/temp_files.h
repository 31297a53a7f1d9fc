#pragma once
// Temporary output files, registered so that an interrupt (SIGINT) can remove them.
#include <string>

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

} // namespace sphmap
