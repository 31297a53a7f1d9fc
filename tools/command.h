#pragma once
// What every subcommand file shares: self-registration, option parsing helpers, error
// reporting and the progress bar. Each tools/cmd_*.cpp registers itself with
// `static const bool registered = sphmap::cli::registerCommand({...});`
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/io.h"
#include "sphmap/projection.h"
#include "sphmap/report.h"
#include "sphmap/resample.h"

namespace sphmap::cli {

/// Exit codes, documented in `sphmap --help`.
enum ExitCode { kExitOk = 0, kExitFailure = 1, kExitUsage = 2 };

/// A usage error (bad option value, conflicting options): exit code 2.
struct UsageError : std::runtime_error { using std::runtime_error::runtime_error; };
/// A runtime failure (unreadable file, failed write): exit code 1.
struct RuntimeError : std::runtime_error { using std::runtime_error::runtime_error; };

/// One subcommand: its name, a one-line summary, an ordering key for help, and two functions:
/// `setup` adds options to the CLI11 subcommand and returns the function that runs it.
struct Command {
    std::string name;
    std::string summary;
    int order = 100;
    std::function<std::function<int()>(CLI::App&)> setup;
};

/// Adds a command to the table main.cpp builds the CLI from.
bool registerCommand(Command command);
const std::vector<Command>& commands();

/// Global options every command sees.
struct GlobalOptions {
    bool quiet = false;
    int threads = 0;
};
GlobalOptions& globals();

/// Options shared by the commands that read a map.
struct InputOptions {
    std::string colorSpace;                  ///< --colorspace
    std::string badPixels = "fill";          ///< --bad-pixels error|zero|fill
    uint64_t maxPixels = uint64_t(1) << 28;  ///< --max-pixels
};
void addInputOptions(CLI::App& app, InputOptions& options);

/// Options shared by the commands that write a map.
struct OutputOptions {
    bool half = false;       ///< --half
    double exposure = 0.0;   ///< --exposure (stops) for PNG/JPEG previews
    bool force = true;
};
void addOutputOptions(CLI::App& app, OutputOptions& options);

/// A CLI11 check that refuses NaN, Inf and text (CLI::Range alone lets NaN through).
CLI::Validator finiteNumber();
/// Throws UsageError naming --colorspace when `space` is neither automatic nor known.
void checkColorSpaceOption(const std::string& space);

/// Reads an image, applies the bad-pixel policy and reports what it changed on stderr.
/// Throws RuntimeError (unreadable) or UsageError (bad option).
LoadedImage loadInput(const std::string& path, const InputOptions& options, const std::string& command);

/// Decides the layout of a loaded image: `--from` if given (checked against the size), else
/// the file's attribute, else the aspect ratio (saying so on stderr). Throws on failure.
Layout resolveLayout(const LoadedImage& loaded, const std::string& fromOption, const std::string& command);

/// Writes an output (refusing to overwrite an input path) and reports clamping on stderr.
/// Layout CubeFaces writes six files. Throws RuntimeError on failure.
void writeOutput(const std::string& path, const Image& image, Layout layout, const OutputOptions& options,
                 const std::vector<std::string>& inputs, const std::string& command);

/// Parses "N" or "WxH" (for `layout`, N means the layout's natural size for resolution N).
std::optional<glm::ivec2> parseSize(const std::string& text, Layout layout);
/// Parses "yaw,pitch,roll" in degrees.
std::optional<glm::dvec3> parseTriple(const std::string& text);
/// `--rotate`-style option: "yaw,pitch,roll" degrees → rotation (identity when empty); throws
/// UsageError naming the option.
Mat3 rotationOption(const std::string& value, const std::string& option);
/// `--size` option for layout `to`: empty when not given; throws UsageError when malformed or
/// not fitting the layout.
std::optional<glm::ivec2> sizeOption(const std::string& value, Layout to, const std::string& option);
/// Parses a layout name or throws UsageError naming the option and listing the allowed values.
Layout layoutOption(const std::string& value, const std::string& option);
Filter filterOption(const std::string& value, const std::string& option);

/// A Reporter that prints warnings to stderr (prefixed "sphmap CMD: warning: ") and draws a
/// progress bar for operations longer than a second, unless --quiet.
Reporter makeReporter(const std::string& command);

/// JSON output (--json): nlohmann's, keys in the order they were added.
using Json = nlohmann::ordered_json;
/// Prints `value` to stdout, indented, one newline after it. Text that is not UTF-8 (a path in
/// another encoding) comes out with U+FFFD in place of the bad bytes; NaN and Inf as null.
void printJson(const Json& value);
/// `v` rounded to `decimals` places (for figures whose last digits are noise); NaN and Inf
/// stay as they are (null in the output).
double rounded(double v, int decimals);

/// Prints "sphmap CMD: note: ..." unless --quiet.
void note(const std::string& command, const std::string& text);
/// Prints "sphmap CMD: warning: ..." (always).
void warn(const std::string& command, const std::string& text);

} // namespace sphmap::cli
