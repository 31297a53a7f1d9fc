#include "command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <numbers>
#include <sstream>

#include <unistd.h>

#include "sphmap/color.h"
#include "sphmap/image.h"

namespace sphmap::cli {

namespace {
std::vector<Command>& table() {
    static std::vector<Command> t;
    return t;
}
} // namespace

bool registerCommand(Command command) {
    table().push_back(std::move(command));
    return true;
}
const std::vector<Command>& commands() { return table(); }

GlobalOptions& globals() {
    static GlobalOptions g;
    return g;
}

void note(const std::string& command, const std::string& text) {
    if (!globals().quiet) std::cerr << "sphmap " << command << ": " << text << "\n";
}
void warn(const std::string& command, const std::string& text) {
    std::cerr << "sphmap " << command << ": warning: " << text << "\n";
}

void printJson(const Json& value) {
    std::cout << value.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << std::endl;
}

double rounded(double v, int decimals) {
    if (!std::isfinite(v)) return v;
    const double scale = std::pow(10.0, decimals);
    const double r = std::round(v * scale) / scale;
    return std::isfinite(r) ? r : v;
}

CLI::Validator finiteNumber() {
    // CLI::Range lets NaN through (every comparison with NaN is false).
    return CLI::Validator(
        [](std::string& text) -> std::string {
            try {
                size_t used = 0;
                const double v = std::stod(text, &used);
                if (used == text.size() && std::isfinite(v)) return {};
            } catch (...) {
            }
            return "expected a finite number, got '" + text + "'";
        },
        "FINITE");
}

void checkColorSpaceOption(const std::string& space) {
    if (space.empty() || space == "auto" || space == "raw") return;
    Image probe(1, 1, 3, 0.5f);
    if (Status s = toLinear(probe, space); !s) throw UsageError("--colorspace: " + s.message());
}

void addInputOptions(CLI::App& app, InputOptions& o) {
    app.add_option("--colorspace", o.colorSpace,
                   "Colour space of the input: auto (sRGB for 8/16-bit files, linear for half/float), srgb, linear, "
                   "gamma2.2, rec709, or a space of the $OCIO config")
        ->default_str("auto");
    app.add_option("--bad-pixels", o.badPixels, "What to do with NaN/Inf input values: error, zero, fill (from finite neighbours)")
        ->capture_default_str();
    app.add_option("--max-pixels", o.maxPixels, "Refuse inputs with more pixels than this (checked before reading)")
        ->check(CLI::Range(uint64_t(1), uint64_t(1) << 40))
        ->capture_default_str();
}

namespace {
/// --bad-pixels: nullopt = error.
std::optional<BadPixelPolicy> badPixelsOption(const std::string& value) {
    return choiceOption<std::optional<BadPixelPolicy>>(
        value, "--bad-pixels", "policy",
        {{"error", std::nullopt}, {"zero", BadPixelPolicy::Zero}, {"fill", BadPixelPolicy::Fill}});
}
} // namespace

void checkInputOptions(const InputOptions& options) {
    checkColorSpaceOption(options.colorSpace);
    badPixelsOption(options.badPixels);
}

void addOutputOptions(CLI::App& app, OutputOptions& o) {
    app.add_flag("--half", o.half, "Write EXR as half float, KTX2 as RGBA16F (values beyond ±65504 are clamped and reported)");
    app.add_option("--exposure", o.exposure, "Exposure in stops applied to PNG/JPEG previews")
        ->check(finiteNumber())
        ->check(CLI::Range(-64.0, 64.0))
        ->capture_default_str();
    std::string names;
    for (const std::string& n : exrCompressionNames()) names += (names.empty() ? "" : ", ") + n;
    app.add_option("--compression", o.compression,
                   "EXR compression: " + names + " (pxr24, b44, b44a, dwaa, dwab are lossy; docs/performance.md "
                   "has the size and time of each)")
        ->default_str(kDefaultExrCompression)
        ->check(CLI::Validator(
            [names](std::string& v) -> std::string {
                return isExrCompression(v) ? std::string() : "unknown compression '" + v + "' (allowed: " + names + ")";
            },
            "NAME"));
}

LoadedImage loadInput(const std::string& path, const InputOptions& options, const std::string& command) {
    checkInputOptions(options);
    const std::optional<BadPixelPolicy> policy = badPixelsOption(options.badPixels);
    // Six face files named *_px.* ... *_nz.* are read as one cube.
    ReadOptions ro{.colorSpace = options.colorSpace, .maxPixels = options.maxPixels, .threads = globals().threads};
    auto r = readImageOrFaces(path, ro);
    if (!r) throw RuntimeError(r.message());
    LoadedImage loaded = std::move(r.value());
    const BadPixelCounts bad = countBadPixels(loaded.image);
    if (bad.total() > 0) {
        std::ostringstream msg;
        msg << bad.nan << " NaN and " << bad.inf << " Inf values, the first at pixel (" << bad.firstBadX << ", "
            << bad.firstBadY << ")";
        if (!policy) throw RuntimeError(msg.str() + "; --bad-pixels zero or fill would repair them (" + path + ")");
        const size_t changed = fixBadPixels(loaded.image, *policy);
        warn(command, msg.str() + ": " + std::to_string(changed) + " values " +
                          (*policy == BadPixelPolicy::Zero ? "set to 0" : "filled from finite neighbours") + " (" + path + ")");
    }
    if (bad.negative > 0)
        note(command, std::to_string(bad.negative) + " negative values in the input (kept) (" + path + ")");
    return loaded;
}

Layout resolveLayout(const LoadedImage& loaded, const std::string& fromOption, const std::string& command,
                     const std::string& fromName) {
    const int w = loaded.image.width, h = loaded.image.height;
    Layout layout;
    if (!fromOption.empty()) {
        layout = layoutOption(fromOption, fromName);
    } else if (loaded.info.layoutAttribute) {
        layout = *loaded.info.layoutAttribute;
    } else if (auto g = guessLayoutFromSize(w, h)) {
        layout = *g;
        note(command, "guessed layout '" + std::string(layoutName(layout)) + "' from the " + std::to_string(w) + "×" +
                          std::to_string(h) + " size (" + loaded.info.path + "); give --from to choose another");
    } else {
        throw UsageError("cannot tell the layout of a " + std::to_string(w) + "×" + std::to_string(h) +
                         " image; give " + fromName + " (one of " + layoutNameList() + ") (" + loaded.info.path + ")");
    }
    if (layout == Layout::CubeFaces && loaded.info.layoutAttribute != Layout::CubeFaces) layout = Layout::CubeStrip;
    if (Status s = checkLayoutSize(layout, w, h); !s) throw UsageError(s.message() + " (" + loaded.info.path + ")");
    return layout;
}

void refuseOverwritingInputs(const std::string& path, const std::vector<std::string>& inputs) {
    for (const auto& in : inputs)
        if (path == in || sameFile(path, in)) throw UsageError("the output would overwrite the input " + in + "; choose another -o");
}

void writeOutput(const std::string& path, const Image& image, Layout layout, const OutputOptions& options,
                 const std::vector<std::string>& inputs, const std::string& command) {
    std::vector<std::string> targets = layout == Layout::CubeFaces ? cubeFacePaths(path) : std::vector<std::string>{path};
    for (const auto& t : targets) refuseOverwritingInputs(t, inputs);
    WriteOptions wo;
    wo.half = options.half;
    wo.exposureStops = options.exposure;
    wo.layout = layout;
    wo.compression = options.compression;
    wo.threads = globals().threads;
    wo.reporter.warn = [command](const std::string& s) { warn(command, s); };
    if (layout == Layout::CubeFaces) {
        const int n = image.width;
        wo.layout = std::nullopt;
        for (int f = 0; f < 6; ++f) {
            Image face(n, n, image.channels);
            const size_t count = size_t(n) * n * image.channels;
            std::copy(image.pixels.begin() + long(f * count), image.pixels.begin() + long((f + 1) * count), face.pixels.begin());
            if (Status s = writeImage(targets[f], face, wo); !s) throw RuntimeError(s.message());
        }
        return;
    }
    if (Status s = writeImage(path, image, wo); !s) throw RuntimeError(s.message());
}

void unknownChoice(const std::string& option, const std::string& noun, const std::string& value, const std::string& allowed) {
    throw UsageError(option + ": unknown " + noun + " '" + value + "' (allowed: " + allowed + ")");
}

void badValue(const std::string& option, const std::string& value, const std::string& why, const std::string& allowed) {
    throw UsageError(option + ": bad value '" + value + "'" + (why.empty() ? "" : ": " + why) + " (allowed: " + allowed + ")");
}

Layout layoutOption(const std::string& value, const std::string& option) {
    return choiceOption(value, option, "layout", parseLayout, layoutNameList());
}

Filter filterOption(const std::string& value, const std::string& option) {
    return choiceOption(value, option, "filter", parseFilter, filterNameList());
}

std::optional<double> finiteItem(const std::string& item) {
    try {
        size_t used = 0;
        const double v = std::stod(item, &used);
        if (used == item.size() && std::isfinite(v)) return v;
    } catch (const std::exception&) {
    }
    return std::nullopt;
}

std::optional<double> positiveItem(const std::string& item) {
    const auto v = finiteItem(item);
    if (v && *v > 0) return v;
    return std::nullopt;
}

std::optional<double> angleDegItem(const std::string& item) {
    std::string text = item;
    double scale = 1.0;
    for (const auto& [suffix, s] : {std::pair<std::string, double>{"deg", 1.0}, {"°", 1.0}, {"rad", 180.0 / std::numbers::pi}})
        if (text.size() > suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0) {
            text.resize(text.size() - suffix.size());
            scale = s;
            break;
        }
    const auto v = finiteItem(text);
    if (!v) return std::nullopt;
    const double deg = *v * scale;
    if (deg > 0 && deg <= 180) return deg;
    return std::nullopt;
}

namespace {
std::string trimmed(const std::string& s) {
    const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}
std::string countText(size_t n) { return std::to_string(n) + (n == 1 ? " value" : " values"); }
} // namespace

std::vector<double> listOption(const std::string& value, const std::string& option, const ListSpec& spec) {
    const auto& parse = spec.item ? spec.item : finiteItem;  // an empty one: plain numbers
    std::vector<std::string> items;
    size_t start = 0;
    while (true) {
        const size_t end = value.find_first_of(spec.separators, start);
        items.push_back(trimmed(value.substr(start, end == std::string::npos ? std::string::npos : end - start)));
        if (end == std::string::npos) break;
        start = end + 1;
    }
    std::vector<double> out;
    for (size_t i = 0; i < items.size(); ++i) {
        if (items[i].empty())
            badValue(option, value, items.size() == 1 ? "empty" : "item " + std::to_string(i + 1) + " is empty", spec.allowed);
        const auto v = parse(items[i]);
        if (!v) badValue(option, value, "'" + items[i] + "' is not " + spec.itemWhat, spec.allowed);
        out.push_back(*v);
    }
    if (out.size() < spec.minCount || out.size() > spec.maxCount) {
        const std::string want = spec.minCount == spec.maxCount ? std::to_string(spec.minCount)
                                 : spec.maxCount == spec.minCount + 1
                                     ? std::to_string(spec.minCount) + " or " + std::to_string(spec.maxCount)
                                     : std::to_string(spec.minCount) + " to " + std::to_string(spec.maxCount);
        badValue(option, value, countText(out.size()) + ", not " + want, spec.allowed);
    }
    return out;
}

glm::dvec3 yawPitchRollOption(const std::string& value, const std::string& option) {
    const auto v = listOption(value, option, {.allowed = "yaw,pitch,roll in degrees", .minCount = 3, .maxCount = 3});
    return glm::dvec3(v[0], v[1], v[2]);
}

Mat3 rotationOption(const std::string& value, const std::string& option) {
    if (value.empty()) return Mat3(1.0);
    const glm::dvec3 r = yawPitchRollOption(value, option);
    return rotationFromYawPitchRoll(r.x, r.y, r.z);
}

std::optional<glm::ivec2> sizeOption(const std::string& value, Layout to, const std::string& option) {
    if (value.empty()) return std::nullopt;
    const std::string allowed = "N or WxH, whole numbers from 1 to 65536";
    const auto v = listOption(value, option,
                              {.allowed = allowed,
                               .minCount = 1,
                               .maxCount = 2,
                               .separators = "xX",
                               .item = [](const std::string& item) -> std::optional<double> {
                                   const auto n = finiteItem(item);
                                   if (n && *n >= 1 && *n <= 65536 && *n == std::floor(*n)) return n;
                                   return std::nullopt;
                               },
                               .itemWhat = "a whole number from 1 to 65536"});
    glm::ivec2 size;
    if (v.size() == 2) {
        size = glm::ivec2(int(v[0]), int(v[1]));
    } else {
        // N is the width for a latlong (N × N/2) and the natural size otherwise.
        const int n = int(v[0]);
        size = to == Layout::LatLong ? glm::ivec2(n, std::max(1, n / 2)) : layoutSizeFor(to, n);
    }
    if (Status s = checkLayoutSize(to, size.x, size.y); !s)
        badValue(option, value, s.message(), allowed + ", fitting the " + std::string(layoutName(to)) + " layout");
    return size;
}

Reporter makeReporter(const std::string& command) {
    Reporter r;
    r.warn = [command](const std::string& s) { warn(command, s); };
    if (globals().quiet) return r;
    struct State {
        std::mutex mutex;
        std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now(), lastLine = start;
        std::string label;
        int lastPercent = -1;
        bool drawn = false;  ///< a bar (terminal) or a line (pipe, log) was written for this label
    };
    auto state = std::make_shared<State>();
    // A bar redrawn in place only on a terminal; a pipe or a log gets plain lines, at most one
    // every kLineSeconds and one at the end (none for work under a second).
    const bool terminal = isatty(STDERR_FILENO) == 1;
    constexpr double kLineSeconds = 5.0;
    r.progress = [state, command, terminal](const std::string& label, double fraction) {
        std::lock_guard<std::mutex> lock(state->mutex);
        const auto now = std::chrono::steady_clock::now();
        if (label != state->label) {
            if (state->drawn && terminal) std::cerr << "\n";
            state->label = label;
            state->start = state->lastLine = now;
            state->lastPercent = -1;
            state->drawn = false;
        }
        const double elapsed = std::chrono::duration<double>(now - state->start).count();
        const int percent = int(std::clamp(fraction, 0.0, 1.0) * 100.0);
        const bool done = percent >= 100;
        if (!terminal) {
            const bool due = std::chrono::duration<double>(now - state->lastLine).count() >= kLineSeconds;
            if (done ? (state->drawn || elapsed >= 1.0) : due) {
                std::cerr << "sphmap " << command << ": " << label << " " << percent << " % (" << int(elapsed) << " s)\n";
                std::cerr.flush();
                state->lastLine = now;
                state->drawn = true;
            }
            if (done) state->label.clear();
            return;
        }
        if (elapsed < 1.0 && !state->drawn) return;  // only work longer than a second gets a bar
        if (percent == state->lastPercent) return;
        state->lastPercent = percent;
        const int width = 30, filled = percent * width / 100;
        std::cerr << "\rsphmap " << command << ": " << label << " [" << std::string(size_t(filled), '#')
                  << std::string(size_t(width - filled), ' ') << "] " << percent << "% " << int(elapsed) << " s";
        state->drawn = true;
        if (done) {
            std::cerr << "\n";
            state->drawn = false;
            state->label.clear();
        }
        std::cerr.flush();
    };
    return r;
}

} // namespace sphmap::cli
