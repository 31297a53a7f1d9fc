#pragma once
// Helpers shared by the tests: running the real sphmap binary, scratch folders, data paths.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/wait.h>

namespace sphmap::test {

struct CommandResult {
    int exitCode = -1;
    std::string output;  ///< stdout and stderr together
};

/// Runs a shell command line, capturing stdout and stderr.
inline CommandResult run(const std::string& commandLine) {
    CommandResult r;
    FILE* pipe = popen((commandLine + " 2>&1").c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
    const int status = pclose(pipe);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    return r;
}

/// Runs the sphmap binary with the given arguments.
inline CommandResult sphmap(const std::string& args) { return run(std::string(SPHMAP_BIN) + " " + args); }

/// A fresh scratch folder for one test (removed and recreated).
inline std::string scratch(const std::string& name) {
    const std::filesystem::path p = std::filesystem::path(SPHMAP_TEST_TMP) / name;
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p.string();
}

/// A file of the shared data (../shared/data); the test fails, loudly, when it is missing.
inline std::string sharedData(const std::string& relative) {
    const std::string p = std::string(SPHMAP_SHARED_DATA) + "/" + relative;
    EXPECT_TRUE(std::filesystem::exists(p)) << "shared data file missing: " << p
                                            << " (configure with -DSPHMAP_SHARED_DATA=...)";
    return p;
}

/// A file of the project's own sample data (data/).
inline std::string projectData(const std::string& relative) { return std::string(SPHMAP_SOURCE_DIR) + "/data/" + relative; }

} // namespace sphmap::test
