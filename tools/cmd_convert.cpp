// sphmap convert: any layout to any other, with rotation and a choice of filter.
#include <chrono>
#include <cmath>

#include "chain_output.h"
#include "command.h"
#include "sphmap/resample.h"

namespace sphmap::cli {
namespace {

struct ConvertArgs {
    std::string input, output, to, from, size, filter = "area", rotate;
    bool alpha = false;
    bool sizeGiven = false;
    InputOptions in;
    OutputOptions out;
};

int runConvert(const ConvertArgs& a) {
    const std::string cmd = "convert";
    // Without --to the output keeps the input's layout (known once it is read).
    const bool toGiven = !a.to.empty();
    if (toGiven) layoutOption(a.to, "--to");
    const Filter filter = filterOption(a.filter, "--filter");
    const Mat3 rotation = rotationOption(a.rotate, "--rotate");
    if (a.sizeGiven && a.size.empty()) badValue("--size", a.size, "empty", "N or WxH, whole numbers from 1 to 65536");
    if (toGiven) sizeOption(a.size, layoutOption(a.to, "--to"), "--size");  // reject bad values before reading
    if (!a.from.empty()) layoutOption(a.from, "--from");  // reject a bad name before reading
    const bool ktx2 = isKtx2Path(a.output);
    if (ktx2 && toGiven && layoutOption(a.to, "--to") != Layout::CubeStrip)
        throw UsageError("-o: a .ktx2 output is a cube map: use --to cube (got --to " + a.to + ")");

    LoadedImage loaded = loadInput(a.input, a.in, cmd);
    const Layout from = resolveLayout(loaded, a.from, cmd);
    const Layout to = toGiven ? layoutOption(a.to, "--to") : from;
    if (ktx2 && to != Layout::CubeStrip)
        throw UsageError("-o: a .ktx2 output is a cube map; the input is a " + std::string(layoutName(from)) + ": add --to cube");
    // KTX2 (a cube, faces in Vulkan's order and orientation) or any format writeImage knows.
    auto emit = [&](const Image& image) {
        if (ktx2) writeKtx2Output(a.output, {image}, a.out, {a.input}, cmd);
        else writeOutput(a.output, image, to, a.out, {a.input}, cmd);
    };
    const std::optional<glm::ivec2> size = sizeOption(a.size, to, "--size");
    auto srcProj = makeProjection(from, loaded.image.width, loaded.image.height);
    if (!srcProj) throw UsageError(srcProj.message());
    // Default size: the input's own in its own layout, else the one keeping its angular resolution.
    const glm::ivec2 outSize = size ? *size
                               : to == from ? glm::ivec2(loaded.image.width, loaded.image.height)
                                            : matchingSize(from, loaded.image.width, loaded.image.height, to);
    auto dstProj = makeProjection(to, outSize.x, outSize.y);
    if (!dstProj) throw UsageError("--size: " + dstProj.message());

    // Same layout, same size, no rotation: a plain format change, the pixels as they are.
    if (to == from && outSize == glm::ivec2(loaded.image.width, loaded.image.height) && rotation == Mat3(1.0)) {
        Image out = std::move(loaded.image);
        if (a.alpha && !out.hasAlpha()) {
            // --alpha: 1 where the layout holds a direction (a sphere map's disc), 0 elsewhere.
            Image withAlpha(out.width, out.height, out.channels + 1);
            for (int y = 0; y < out.height; ++y)
                for (int x = 0; x < out.width; ++x) {
                    const float* s = out.at(x, y);
                    float* d = withAlpha.at(x, y);
                    for (int c = 0; c < out.channels; ++c) d[c] = s[c];
                    d[out.channels] = (*dstProj)->texelValid(x, y) ? 1.0f : 0.0f;
                }
            out = std::move(withAlpha);
        }
        emit(out);
        note(cmd, std::string(layoutName(from)) + " " + std::to_string(outSize.x) + "×" + std::to_string(outSize.y) +
                      ", layout and size kept (no resampling) → " + a.output);
        return kExitOk;
    }

    ResampleOptions ro;
    ro.filter = filter;
    // --rotate turns the environment: what the input sees in direction d the output sees in R·d.
    ro.sourceFromDest = glm::transpose(rotation);
    ro.threads = globals().threads;
    ro.addAlpha = a.alpha;
    ro.reporter = makeReporter(cmd);
    ResampleStats stats;
    const auto t0 = std::chrono::steady_clock::now();
    auto result = resample(loaded.image, **srcProj, **dstProj, ro, &stats);
    if (!result) throw RuntimeError(result.message());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats.negativeClamped)
        note(cmd, std::to_string(stats.negativeClamped) + " bicubic samples undershot below 0 and were clamped to their smallest neighbour");
    emit(*result);
    char line[256];
    std::snprintf(line, sizeof line, "%s %d×%d → %s %d×%d, %s, %.3f s", std::string(layoutName(from)).c_str(),
                  loaded.image.width, loaded.image.height, std::string(layoutName(to)).c_str(), outSize.x, outSize.y,
                  std::string(filterName(filter)).c_str(), seconds);
    note(cmd, std::string(line) + " → " + a.output);
    return kExitOk;
}

std::function<int()> setupConvert(CLI::App& app) {
    auto a = std::make_shared<ConvertArgs>();
    app.add_option("input", a->input, "Input map (EXR, HDR, PNG, JPEG, TIFF; *_px.ext reads six face files)")->required();
    app.add_option("-o,--output", a->output, "Output file (the format follows the extension; .ktx2: a cube map, RGBA32F or with --half RGBA16F)")->required();
    app.add_option("--to", a->to,
                   "Output layout: " + layoutNameList() + " (default: the input's, and its size: a plain format change)");
    app.add_option("--from", a->from, "Input layout (default: the file's envmap attribute, else a guess from the aspect ratio)");
    app.add_option_function<std::string>("--size", [a](const std::string& v) { a->size = v; a->sizeGiven = true; },
                   "Output size: N (the disc / face / height, or the width of a latlong) or WxH; default keeps the input's "
                   "angular resolution");
    app.add_option("--filter", a->filter, "Filter: " + filterNameList() + " (area integrates each output texel's footprint)")
        ->capture_default_str();
    app.add_option("--rotate", a->rotate,
                   "Rotate the environment by yaw,pitch,roll degrees (about +y, +x, +z; applied roll, then pitch, then yaw)");
    app.add_flag("--alpha", a->alpha, "Add an alpha channel: 0 where the output has no source data");
    addInputOptions(app, a->in);
    addOutputOptions(app, a->out);
    app.footer(R"(Examples:
  sphmap convert env.exr -o env_sphere.exr --to sphere --size 1024
  sphmap convert probe.exr -o probe.png --to latlong --exposure -1       (a PNG preview)
  sphmap convert env.hdr -o cube.exr --to cube --filter bicubic --rotate 180,0,0
  sphmap convert env.exr -o sky.exr --to faces      (writes sky_px.exr ... sky_nz.exr)
  sphmap convert probe.exr -o probe.png              (same layout and size: a format change)
  sphmap convert env.exr -o env.ktx2 --to cube --size 256 --half   (KTX2 cube, RGBA16F))");
    return [a] { return runConvert(*a); };
}

const bool registered = registerCommand({"convert", "Convert between sphere map, latlong, angular and cube layouts", 20, setupConvert});

} // namespace
} // namespace sphmap::cli
