#include "command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>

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
        ->check(CLI::IsMember({"error", "zero", "fill"}))
        ->capture_default_str();
    app.add_option("--max-pixels", o.maxPixels, "Refuse inputs with more pixels than this (checked before reading)")
        ->check(CLI::Range(uint64_t(1), uint64_t(1) << 40))
        ->capture_default_str();
}

void addOutputOptions(CLI::App& app, OutputOptions& o) {
    app.add_flag("--half", o.half, "Write EXR as half float (values beyond ±65504 are clamped and reported)");
    app.add_option("--exposure", o.exposure, "Exposure in stops applied to PNG/JPEG previews")
        ->check(finiteNumber())
        ->check(CLI::Range(-64.0, 64.0))
        ->capture_default_str();
}

static LoadedImage loadFaces(const std::vector<std::string>& paths, const InputOptions& options) {
    LoadedImage all;
    for (size_t f = 0; f < paths.size(); ++f) {
        ReadOptions ro{.colorSpace = options.colorSpace, .maxPixels = options.maxPixels};
        auto r = readImage(paths[f], ro);
        if (!r) throw RuntimeError(r.message());
        const Image& face = r->image;
        if (face.width != face.height) throw RuntimeError("a cube face must be square (" + paths[f] + ")");
        if (f == 0) {
            all.info = r->info;
            all.image = Image(face.width, face.width * 6, face.channels);
        } else if (face.width != all.image.width || face.channels != all.image.channels) {
            throw RuntimeError("cube faces differ in size or channels (" + paths[f] + " vs " + paths[0] + ")");
        }
        std::copy(face.pixels.begin(), face.pixels.end(), all.image.pixels.begin() + long(f * face.pixels.size()));
    }
    all.info.layoutAttribute = Layout::CubeFaces;
    all.info.height = all.image.height;
    return all;
}

LoadedImage loadInput(const std::string& path, const InputOptions& options, const std::string& command) {
    checkColorSpaceOption(options.colorSpace);
    LoadedImage loaded;
    // Six face files named *_px.* ... *_nz.* are read as one cube.
    const std::string marker = "_px.";
    const auto pos = path.rfind(marker);
    if (pos != std::string::npos && std::filesystem::exists(path.substr(0, pos) + "_nx" + path.substr(pos + 3))) {
        std::string base = path.substr(0, pos) + path.substr(pos + 3);
        loaded = loadFaces(cubeFacePaths(base), options);
    } else {
        ReadOptions ro{.colorSpace = options.colorSpace, .maxPixels = options.maxPixels};
        auto r = readImage(path, ro);
        if (!r) throw RuntimeError(r.message());
        loaded = std::move(r.value());
    }
    const BadPixelCounts bad = countBadPixels(loaded.image);
    if (bad.total() > 0) {
        std::ostringstream msg;
        msg << bad.nan << " NaN and " << bad.inf << " Inf values, the first at pixel (" << bad.firstBadX << ", "
            << bad.firstBadY << ")";
        if (options.badPixels == "error")
            throw RuntimeError(msg.str() + "; --bad-pixels zero or fill would repair them (" + path + ")");
        const auto policy = options.badPixels == "zero" ? BadPixelPolicy::Zero : BadPixelPolicy::Fill;
        const size_t changed = fixBadPixels(loaded.image, policy);
        warn(command, msg.str() + ": " + std::to_string(changed) + " values " +
                          (policy == BadPixelPolicy::Zero ? "set to 0" : "filled from finite neighbours") + " (" + path + ")");
    }
    if (bad.negative > 0)
        note(command, std::to_string(bad.negative) + " negative values in the input (kept) (" + path + ")");
    return loaded;
}

Layout resolveLayout(const LoadedImage& loaded, const std::string& fromOption, const std::string& command) {
    const int w = loaded.image.width, h = loaded.image.height;
    Layout layout;
    if (!fromOption.empty()) {
        layout = layoutOption(fromOption, "--from");
    } else if (loaded.info.layoutAttribute) {
        layout = *loaded.info.layoutAttribute;
    } else if (auto g = guessLayoutFromSize(w, h)) {
        layout = *g;
        note(command, "guessed layout '" + std::string(layoutName(layout)) + "' from the " + std::to_string(w) + "×" +
                          std::to_string(h) + " size (" + loaded.info.path + "); give --from to choose another");
    } else {
        throw UsageError("cannot tell the layout of a " + std::to_string(w) + "×" + std::to_string(h) +
                         " image; give --from (one of " + layoutNameList() + ") (" + loaded.info.path + ")");
    }
    if (layout == Layout::CubeFaces && loaded.info.layoutAttribute != Layout::CubeFaces) layout = Layout::CubeStrip;
    if (Status s = checkLayoutSize(layout, w, h); !s) throw UsageError(s.message() + " (" + loaded.info.path + ")");
    return layout;
}

void writeOutput(const std::string& path, const Image& image, Layout layout, const OutputOptions& options,
                 const std::vector<std::string>& inputs, const std::string& command) {
    std::vector<std::string> targets = layout == Layout::CubeFaces ? cubeFacePaths(path) : std::vector<std::string>{path};
    for (const auto& t : targets)
        for (const auto& in : inputs)
            if (t == in || sameFile(t, in))
                throw UsageError("the output would overwrite the input " + in + "; choose another -o");
    WriteOptions wo;
    wo.half = options.half;
    wo.exposureStops = options.exposure;
    wo.layout = layout;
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

std::optional<glm::ivec2> parseSize(const std::string& text, Layout layout) {
    int a = 0, b = 0;
    char x = 0, extra = 0;
    std::istringstream in(text);
    if (std::sscanf(text.c_str(), "%d%c%d%c", &a, &x, &b, &extra) == 3 && (x == 'x' || x == 'X')) {
        if (a < 1 || b < 1 || a > 65536 || b > 65536) return std::nullopt;
        return glm::ivec2(a, b);
    }
    if (std::sscanf(text.c_str(), "%d%c", &a, &extra) == 1) {
        if (a < 1 || a > 65536) return std::nullopt;
        // N is the width for a latlong (N × N/2) and the natural size otherwise.
        if (layout == Layout::LatLong) return glm::ivec2(a, std::max(1, a / 2));
        return layoutSizeFor(layout, a);
    }
    return std::nullopt;
}

std::optional<glm::dvec3> parseTriple(const std::string& text) {
    double v[3];
    char extra = 0;
    if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &extra) != 3) return std::nullopt;
    for (double d : v)
        if (!std::isfinite(d)) return std::nullopt;
    return glm::dvec3(v[0], v[1], v[2]);
}

Mat3 rotationOption(const std::string& value, const std::string& option) {
    if (value.empty()) return Mat3(1.0);
    const auto r = parseTriple(value);
    if (!r) throw UsageError(option + ": expected yaw,pitch,roll in degrees, got '" + value + "'");
    return rotationFromYawPitchRoll(r->x, r->y, r->z);
}

std::optional<glm::ivec2> sizeOption(const std::string& value, Layout to, const std::string& option) {
    if (value.empty()) return std::nullopt;
    const auto size = parseSize(value, to);
    if (!size) throw UsageError(option + ": expected N or WxH with 1 ≤ N ≤ 65536, got '" + value + "'");
    if (Status s = checkLayoutSize(to, size->x, size->y); !s) throw UsageError(option + ": " + s.message());
    return size;
}

Layout layoutOption(const std::string& value, const std::string& option) {
    if (auto l = parseLayout(value)) return *l;
    throw UsageError(option + ": unknown layout '" + value + "' (allowed: " + layoutNameList() + ")");
}

Filter filterOption(const std::string& value, const std::string& option) {
    if (auto f = parseFilter(value)) return *f;
    throw UsageError(option + ": unknown filter '" + value + "' (allowed: " + filterNameList() + ")");
}

Reporter makeReporter(const std::string& command) {
    Reporter r;
    r.warn = [command](const std::string& s) { warn(command, s); };
    if (globals().quiet) return r;
    struct State {
        std::mutex mutex;
        std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
        std::string label;
        int lastPercent = -1;
        bool drawn = false;
    };
    auto state = std::make_shared<State>();
    r.progress = [state, command](const std::string& label, double fraction) {
        std::lock_guard<std::mutex> lock(state->mutex);
        const auto now = std::chrono::steady_clock::now();
        if (label != state->label) {
            if (state->drawn) std::cerr << "\n";
            state->label = label;
            state->start = now;
            state->lastPercent = -1;
            state->drawn = false;
        }
        const double elapsed = std::chrono::duration<double>(now - state->start).count();
        const int percent = int(std::clamp(fraction, 0.0, 1.0) * 100.0);
        if (elapsed < 1.0 && !state->drawn) return;  // only work longer than a second gets a bar
        if (percent == state->lastPercent) return;
        state->lastPercent = percent;
        const int width = 30, filled = percent * width / 100;
        std::cerr << "\rsphmap " << command << ": " << label << " [" << std::string(size_t(filled), '#')
                  << std::string(size_t(width - filled), ' ') << "] " << percent << "% " << int(elapsed) << " s";
        state->drawn = true;
        if (percent >= 100) {
            std::cerr << "\n";
            state->drawn = false;
            state->label.clear();
        }
        std::cerr.flush();
    };
    return r;
}

} // namespace sphmap::cli
