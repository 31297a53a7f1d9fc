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
/// Checks --colorspace and --bad-pixels (UsageError naming the option); loadInput does it too.
void checkInputOptions(const InputOptions& options);

/// Options shared by the commands that write a map.
struct OutputOptions {
    bool half = false;       ///< --half
    double exposure = 0.0;   ///< --exposure (stops) for PNG/JPEG previews
    bool force = true;
    std::string compression; ///< --compression for EXR outputs ("" = the library's default)
};
void addOutputOptions(CLI::App& app, OutputOptions& options);

/// A CLI11 check that refuses NaN, Inf and text (CLI::Range alone lets NaN through).
CLI::Validator finiteNumber();
/// Throws UsageError naming --colorspace when `space` is neither automatic nor known.
void checkColorSpaceOption(const std::string& space);

/// Reads an image, applies the bad-pixel policy and reports what it changed on stderr.
/// Throws RuntimeError (unreadable) or UsageError (bad option).
LoadedImage loadInput(const std::string& path, const InputOptions& options, const std::string& command);

/// Decides the layout of a loaded image: `--from` (or the option named `fromName`) if given
/// (checked against the size), else the file's attribute, else the aspect ratio (saying so on
/// stderr). Throws on failure.
Layout resolveLayout(const LoadedImage& loaded, const std::string& fromOption, const std::string& command,
                     const std::string& fromName = "--from");

/// Throws UsageError when an output path would overwrite one of the inputs.
void refuseOverwritingInputs(const std::string& path, const std::vector<std::string>& inputs);

/// Writes an output (refusing to overwrite an input path) and reports clamping on stderr.
/// Layout CubeFaces writes six files. Throws RuntimeError on failure.
void writeOutput(const std::string& path, const Image& image, Layout layout, const OutputOptions& options,
                 const std::vector<std::string>& inputs, const std::string& command);

// ---- Enum and list options: one check for each kind, one message shape naming the option,
// the value and what is allowed (UsageError, exit code 2):
//   "--to: unknown layout 'hexagon' (allowed: sphere, latlong, ...)"
//   "--times: bad value '0.1,x': 'x' is not a positive number (allowed: t1,t2,... ...)"

/// Throws the UsageError of a name outside an option's set.
[[noreturn]] void unknownChoice(const std::string& option, const std::string& noun, const std::string& value,
                                const std::string& allowed);
/// Throws the UsageError of a value an option cannot take; `why` may be empty.
[[noreturn]] void badValue(const std::string& option, const std::string& value, const std::string& why,
                           const std::string& allowed);

/// An enum option given as a table of names: the value of the name, or unknownChoice.
template <class T>
T choiceOption(const std::string& value, const std::string& option, const std::string& noun,
               const std::vector<std::pair<std::string, T>>& choices) {
    std::string allowed;
    for (const auto& [name, v] : choices) {
        if (name == value) return v;
        allowed += (allowed.empty() ? "" : ", ") + name;
    }
    unknownChoice(option, noun, value, allowed);
}
/// An enum option whose names a parse function knows (parseLayout, parseFilter...).
template <class Parse>
auto choiceOption(const std::string& value, const std::string& option, const std::string& noun, Parse parse,
                  const std::string& allowed) {
    auto v = parse(value);
    if (!v) unknownChoice(option, noun, value, allowed);
    return *v;
}
/// Parses a layout name or throws UsageError naming the option and listing the allowed values.
Layout layoutOption(const std::string& value, const std::string& option);
Filter filterOption(const std::string& value, const std::string& option);

/// Item parsers for ListSpec::item.
std::optional<double> finiteItem(const std::string& item);
std::optional<double> positiveItem(const std::string& item);
/// "8", "8deg", "8°" or "0.14rad" → degrees in (0, 180].
std::optional<double> angleDegItem(const std::string& item);

/// How listOption reads one option's value.
struct ListSpec {
    std::string allowed;          ///< what the option takes, for the message ("yaw,pitch,roll in degrees")
    size_t minCount = 1;          ///< fewest items
    size_t maxCount = 1u << 20;   ///< most items
    std::string separators = ",";
    /// One item (spaces trimmed) → its value, or empty when it is not valid.
    std::function<std::optional<double>(const std::string&)> item = finiteItem;
    std::string itemWhat = "a number";  ///< what an item must be ("a positive number")
};
/// List options: "a,b,c" (or "WxH") → the values, or badValue saying which item is wrong or
/// how many there should be.
std::vector<double> listOption(const std::string& value, const std::string& option, const ListSpec& spec);

/// `--rotate`-style option: "yaw,pitch,roll" degrees (identity when empty).
Mat3 rotationOption(const std::string& value, const std::string& option);
/// The same as three numbers.
glm::dvec3 yawPitchRollOption(const std::string& value, const std::string& option);
/// `--size` option for layout `to`: "N" (the layout's natural size for resolution N; the width
/// of a latlong) or "WxH"; empty when not given; badValue when malformed or not fitting `to`.
std::optional<glm::ivec2> sizeOption(const std::string& value, Layout to, const std::string& option);

/// A Reporter that prints warnings to stderr (prefixed "sphmap CMD: warning: ") and, unless
/// --quiet, progress of operations longer than a second: a bar redrawn in place when stderr is
/// a terminal, else (a pipe, a log) a plain line at most every 5 s and one at the end.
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
