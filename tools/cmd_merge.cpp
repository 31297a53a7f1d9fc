// sphmap merge: bracketed 8-bit exposures → one linear HDR (Debevec & Malik weighting).
#include <chrono>
#include <cmath>

#include "command.h"
#include "sphmap/merge.h"

namespace sphmap::cli {
namespace {

struct MergeArgs {
    std::vector<std::string> inputs;
    std::string output, times, response = "srgb";
    bool align = false, allowMisaligned = false;
    uint64_t maxPixels = uint64_t(1) << 28;
    OutputOptions out;
};

int runMerge(const MergeArgs& a) {
    const std::string cmd = "merge";
    if (a.inputs.size() < 2) throw UsageError("give at least two brackets");
    const CameraResponse response = choiceOption<CameraResponse>(
        a.response, "--response", "response", {{"srgb", CameraResponse::Srgb}, {"calibrate", CameraResponse::Calibrate}});
    const std::vector<double> given =
        a.times.empty() ? std::vector<double>{}
                        : listOption(a.times, "--times",
                                     {.allowed = "t1,t2,... exposure times in seconds, one per bracket (" +
                                                 std::to_string(a.inputs.size()) + ")",
                                      .minCount = a.inputs.size(),
                                      .maxCount = a.inputs.size(),
                                      .item = positiveItem,
                                      .itemWhat = "a positive number of seconds"});
    std::vector<Image> brackets;
    std::vector<double> times;
    for (size_t i = 0; i < a.inputs.size(); ++i) {
        // The codes as the file holds them: the response curve does the linearisation.
        ReadOptions ro{.colorSpace = "linear", .maxPixels = a.maxPixels};
        auto r = readImage(a.inputs[i], ro);
        if (!r) throw RuntimeError(r.message());
        if (r->info.bitsPerSample != 8)
            throw UsageError("merge takes 8-bit brackets; " + a.inputs[i] + " has " + std::to_string(r->info.bitsPerSample) + "-bit samples");
        if (!given.empty()) times.push_back(given[i]);
        else if (r->info.exposureTime && *r->info.exposureTime > 0) times.push_back(*r->info.exposureTime);
        else throw UsageError("no exposure time in " + a.inputs[i] + " (EXIF ExposureTime): give --times t1,t2,...");
        brackets.push_back(std::move(r->image));
    }
    MergeOptions mo;
    mo.response = response;
    mo.align = a.align;
    mo.reporter = makeReporter(cmd);
    const auto t0 = std::chrono::steady_clock::now();
    auto merged = mergeBrackets(brackets, times, mo);
    if (!merged) throw RuntimeError(merged.message());
    for (size_t i = 0; i < merged->shifts.size(); ++i) {
        const auto [dx, dy] = merged->shifts[i];
        if (dx || dy)
            note(cmd, a.inputs[i] + " is shifted by (" + std::to_string(dx) + ", " + std::to_string(dy) +
                          ") px against the middle exposure" + (a.align ? " (aligned)" : ""));
    }
    if (merged->misaligned && !a.align && !a.allowMisaligned)
        throw RuntimeError(std::to_string(merged->misaligned) +
                           " bracket(s) are misaligned by more than 1 px (a moved camera?); add --align to shift them "
                           "back, or --allow-misaligned to merge anyway");
    if (merged->unexposed)
        warn(cmd, std::to_string(merged->unexposed) + " pixels are saturated or black in every bracket (clipped values kept)");
    writeOutput(a.output, merged->hdr, Layout::Sphere, a.out, a.inputs, cmd);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char line[160];
    std::snprintf(line, sizeof line, "%zu brackets, %s response, %.2f s", a.inputs.size(), a.response.c_str(), s);
    note(cmd, std::string(line) + " → " + a.output);
    return kExitOk;
}

std::function<int()> setupMerge(CLI::App& app) {
    auto a = std::make_shared<MergeArgs>();
    app.add_option("brackets", a->inputs, "Bracketed 8-bit exposures (JPEG/PNG/TIFF) of the same view")->required();
    app.add_option("-o,--output", a->output, "Output HDR (EXR or HDR)")->required();
    app.add_option("--times", a->times, "Exposure times t1,t2,... in seconds (default: EXIF ExposureTime)");
    app.add_option("--response", a->response, "Camera response: srgb (assume the sRGB curve) or calibrate (Debevec & Malik, OpenCV)")
        ->capture_default_str();
    app.add_flag("--align", a->align, "Shift misaligned brackets onto the middle one (OpenCV median-threshold bitmaps)");
    app.add_flag("--allow-misaligned", a->allowMisaligned, "Merge even when brackets are misaligned");
    app.add_option("--max-pixels", a->maxPixels, "Refuse inputs with more pixels than this");
    addOutputOptions(app, a->out);
    app.footer(R"(Examples:
  sphmap merge b1.jpg b2.jpg b3.jpg -o ball.exr                  (times from EXIF)
  sphmap merge b*.jpg -o ball.exr --times 0.004,0.016,0.0625 --response calibrate --align)");
    return [a] { return runMerge(*a); };
}

const bool registered = registerCommand({"merge", "Bracketed exposures → one linear HDR (before crop)", 12, setupMerge});

} // namespace
} // namespace sphmap::cli
