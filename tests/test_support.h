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

/// A file of the test data kept in the repository (tests/data/: reduced copies of the full-size
/// files, tests/data/SOURCES.md).
inline std::string testData(const std::string& relative) { return std::string(SPHMAP_SOURCE_DIR) + "/tests/data/" + relative; }

/// The folder of the full-size data: $SPHMAP_EXTRA_DATA if set, else the CMake option
/// SPHMAP_EXTRA_DATA; empty when neither names one (the tests on it are then skipped).
inline std::string extraDataDir() {
    if (const char* e = std::getenv("SPHMAP_EXTRA_DATA"); e && *e) return e;
    return SPHMAP_EXTRA_DATA;
}

/// A file of the full-size data; the test fails, loudly, when it is missing. Only after
/// SPHMAP_NEEDS_EXTRA_DATA().
inline std::string extraData(const std::string& relative) {
    const std::string p = extraDataDir() + "/" + relative;
    EXPECT_TRUE(std::filesystem::exists(p)) << "full-size data file missing: " << p
                                            << " (SPHMAP_EXTRA_DATA names " << extraDataDir() << ")";
    return p;
}

/// A file of the project's own sample data (data/).
inline std::string projectData(const std::string& relative) { return std::string(SPHMAP_SOURCE_DIR) + "/data/" + relative; }

} // namespace sphmap::test

/// Skips the test (reported as skipped by ctest) unless the full-size data folder is given.
#define SPHMAP_NEEDS_EXTRA_DATA()                                                                            \
    do {                                                                                                     \
        if (::sphmap::test::extraDataDir().empty())                                                          \
            GTEST_SKIP() << "needs the full-size data: configure with -DSPHMAP_EXTRA_DATA=FOLDER or set the " \
                            "environment variable SPHMAP_EXTRA_DATA (tests/data/SOURCES.md)";                \
    } while (0)
