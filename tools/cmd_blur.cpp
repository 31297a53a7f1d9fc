// sphmap blur: glossy maps, one level or a chain, in any layout.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "command.h"
#include "sphmap/blur.h"
#include "sphmap/kernel.h"

namespace sphmap::cli {
namespace {

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
bool given(double v) { return !std::isnan(v); }

struct BlurArgs {
    std::string input, output, to, from, size, method = "auto", sigma, sigmas;
    // NaN = not given (so that --phong 0 or --phong -5 is an error, not an absent option).
    double imageSigma = kUnset, kappa = kUnset, phong = kUnset, blinn = kUnset, ggx = kUnset, maxError = 0.005, tail = 0;
    bool irradiance = false;
    int levels = 0;
    InputOptions in;
    OutputOptions out;
};

double positive(double v, const std::string& option, const std::string& what) {
    if (!(v > 0) || !std::isfinite(v)) throw UsageError(option + ": expected " + what + ", got " + std::to_string(v));
    return v;
}

const char* kAngleAllowed = "angles in (0, 180] degrees such as 8, 8deg or 0.14rad";

/// --sigma (one angle) and --sigmas (a list of them): Gaussian kernels.
std::vector<std::unique_ptr<Kernel>> sigmaKernels(const std::string& text, const std::string& option, size_t maxCount) {
    std::vector<std::unique_ptr<Kernel>> kernels;
    for (double deg : listOption(text, option,
                                 {.allowed = maxCount == 1 ? std::string("an angle in (0, 180] degrees such as 8, 8deg or 0.14rad")
                                                           : std::string("σ1,σ2,... ") + kAngleAllowed,
                                  .minCount = 1,
                                  .maxCount = maxCount,
                                  .item = angleDegItem,
                                  .itemWhat = "an angle in (0, 180] degrees"}))
        kernels.push_back(makeGaussianKernel(kappaFromSigmaDeg(deg)));
    return kernels;
}

/// The kernels the options ask for, one per level.
std::vector<std::unique_ptr<Kernel>> kernelsFrom(const BlurArgs& a, BlurOptions& options) {
    std::vector<std::string> list;
    if (given(a.imageSigma)) list.push_back("--image-sigma");
    if (!a.sigma.empty()) list.push_back("--sigma");
    if (given(a.kappa)) list.push_back("--kappa");
    if (given(a.phong)) list.push_back("--phong");
    if (given(a.blinn)) list.push_back("--blinn");
    if (given(a.ggx)) list.push_back("--ggx");
    if (a.irradiance) list.push_back("--irradiance");
    if (!a.sigmas.empty()) list.push_back("--sigmas");
    if (a.levels != 0) list.push_back("--levels");
    if (list.size() != 1) {
        std::string names;
        for (const auto& g : list) names += (names.empty() ? "" : ", ") + g;
        throw UsageError(list.empty() ? std::string("give one kernel: --sigma DEG, --kappa K, --phong N, --blinn N, --ggx ALPHA, "
                                                     "--irradiance, --image-sigma PX, or a chain: --levels N, --sigmas a,b,c")
                                       : "give one kernel or chain, not " + names);
    }
    std::vector<std::unique_ptr<Kernel>> kernels;
    if (given(a.imageSigma)) {
        positive(a.imageSigma, "--image-sigma", "a positive number of pixels");
        options.method = BlurMethod::Image;
        options.imageSigmaPx = a.imageSigma;
        // The kernel only names the level; the image method uses the pixel σ.
        kernels.push_back(makeGaussianKernel(1.0));
    } else if (!a.sigma.empty()) {
        kernels = sigmaKernels(a.sigma, "--sigma", 1);
    } else if (given(a.kappa)) {
        kernels.push_back(makeGaussianKernel(positive(a.kappa, "--kappa", "a positive concentration")));
    } else if (given(a.phong)) {
        kernels.push_back(makePhongKernel(positive(a.phong, "--phong", "a positive exponent")));
    } else if (given(a.blinn)) {
        kernels.push_back(makeBlinnKernel(positive(a.blinn, "--blinn", "a positive exponent")));
    } else if (given(a.ggx)) {
        if (!(a.ggx > 0 && a.ggx <= 1.0)) throw UsageError("--ggx: expected a roughness α in (0, 1], got " + std::to_string(a.ggx));
        kernels.push_back(makeGgxKernel(a.ggx));
    } else if (a.irradiance) {
        kernels.push_back(makeCosineKernel());
    } else if (!a.sigmas.empty()) {
        kernels = sigmaKernels(a.sigmas, "--sigmas", 64);
    } else {
        if (a.levels < 1 || a.levels > 32) throw UsageError("--levels: expected 1 to 32 levels, got " + std::to_string(a.levels));
        kernels = roughnessSchedule(a.levels);
    }
    return kernels;
}

int runBlur(const BlurArgs& a) {
    const std::string cmd = "blur";
    BlurOptions options;
    options.method = choiceOption(a.method, "--method", "method", parseBlurMethod, blurMethodList());
    options.maxError = positive(a.maxError, "--max-error", "a positive relative RMSE such as 0.005");
    if (a.tail != 0) {
        if (!(a.tail > 0 && a.tail < 0.5)) throw UsageError("--tail: expected an energy fraction in (0, 0.5), got " + std::to_string(a.tail));
        options.tail = a.tail;
    }
    const auto kernels = kernelsFrom(a, options);
    const bool chain = kernels.size() > 1 || a.levels > 0 || !a.sigmas.empty();
    if (chain && kernels.size() > 1 && !levelPath(a.output, 0))
        throw UsageError("-o: a chain of " + std::to_string(kernels.size()) +
                         " levels needs a pattern with one %d such as glossy_%d.exr, got '" + a.output + "'");
    if (!a.from.empty()) layoutOption(a.from, "--from");
    if (!a.to.empty()) sizeOption(a.size, layoutOption(a.to, "--to"), "--size");  // bad values before reading

    LoadedImage loaded = loadInput(a.input, a.in, cmd);
    const Layout from = resolveLayout(loaded, a.from, cmd);
    const Layout to = a.to.empty() ? from : layoutOption(a.to, "--to");
    auto srcProj = makeProjection(from, loaded.image.width, loaded.image.height);
    if (!srcProj) throw UsageError(srcProj.message());
    glm::ivec2 outSize(loaded.image.width, loaded.image.height);
    if (const auto size = sizeOption(a.size, to, "--size")) {
        outSize = *size;
    } else if (to != from) {
        outSize = matchingSize(from, loaded.image.width, loaded.image.height, to);
    }
    auto dstProj = makeProjection(to, outSize.x, outSize.y);
    if (!dstProj) throw UsageError("--size: " + dstProj.message());

    options.threads = globals().threads;
    options.reporter = makeReporter(cmd);
    std::vector<BlurStats> stats;
    const auto t0 = std::chrono::steady_clock::now();
    auto levels = blurChain(loaded.image, **srcProj, kernels, **dstProj, options, &stats);
    if (!levels) throw RuntimeError(levels.message() + " (" + a.input + ")");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::vector<std::string> written;
    for (size_t l = 0; l < levels->size(); ++l) {
        const std::string path = levels->size() > 1 || levelPath(a.output, 0) ? *levelPath(a.output, int(l)) : a.output;
        writeOutput(path, (*levels)[l], to, a.out, {a.input}, cmd);
        written.push_back(path);
    }
    for (size_t l = 0; l < levels->size(); ++l) {
        const BlurStats& s = stats[l];
        char line[512];
        if (s.workHeight > 0)
            std::snprintf(line, sizeof line, "%s: %s, working latlong %d×%d (%.1f texels/σ), support %.1f°", written.size() > l ? written[l].c_str() : a.output.c_str(),
                          kernels[l]->name().c_str(), 2 * s.workHeight, s.workHeight, s.texelsPerSigma, s.truncationDeg);
        else
            std::snprintf(line, sizeof line, "%s: %s, %s", written.size() > l ? written[l].c_str() : a.output.c_str(),
                          options.method == BlurMethod::Image ? "image-space Gaussian (the lecture's approximation)" : kernels[l]->name().c_str(),
                          s.tier.c_str());
        note(cmd, line);
        if (s.negativeClamped) warn(cmd, std::to_string(s.negativeClamped) + " bicubic undershoots below 0 clamped to 0");
    }
    // The tier of the levels that were computed (level 0 of a chain is usually a copy).
    std::string methodUsed = stats.empty() ? "?" : stats.front().tier;
    for (const auto& s : stats)
        if (s.tier != "copy") {
            methodUsed = std::string(blurMethodName(options.method)) + " → " + s.tier;
            break;
        }
    char line[256];
    std::snprintf(line, sizeof line, "%s %d×%d → %s %d×%d, %zu level%s, method %s, %.3f s",
                  std::string(layoutName(from)).c_str(), loaded.image.width, loaded.image.height,
                  std::string(layoutName(to)).c_str(), outSize.x, outSize.y, levels->size(), levels->size() == 1 ? "" : "s",
                  methodUsed.c_str(), seconds);
    note(cmd, line);
    return kExitOk;
}

std::function<int()> setupBlur(CLI::App& app) {
    auto a = std::make_shared<BlurArgs>();
    app.add_option("input", a->input, "Input map (EXR, HDR, PNG, JPEG, TIFF), any layout")->required();
    app.add_option("-o,--output", a->output, "Output file; for a chain a pattern with %d (glossy_%d.exr)")->required();
    app.add_option("--sigma", a->sigma, "Gaussian on the sphere (vMF, κ = 1/σ²): σ in degrees (8, 8deg, 0.14rad)");
    app.add_option("--kappa", a->kappa, "The same Gaussian lobe by its concentration κ");
    app.add_option("--phong", a->phong, "Phong lobe cosⁿ around the reflection (≈ Gaussian κ = n)");
    app.add_option("--blinn", a->blinn, "Blinn–Phong lobe cosⁿ of the half angle (≈ Phong n/4)");
    app.add_option("--ggx", a->ggx, "GGX lobe of roughness α in (0, 1] (view along the normal)");
    app.add_flag("--irradiance", a->irradiance, "Clamped-cosine lobe: the diffuse irradiance map");
    app.add_option("--image-sigma", a->imageSigma,
                   "The lecture's method: a 2-D Gaussian of σ pixels on the output image (approximate: ignores the "
                   "projection); another input layout is converted to --to first, then blurred");
    app.add_option("--levels", a->levels, "A chain of N GGX levels, sharp to rough: α = (level/(N−1))² (cmgen's schedule)");
    app.add_option("--sigmas", a->sigmas, "A chain of Gaussian levels with these σ in degrees: 1,2,4,8");
    app.add_option("--method", a->method,
                   "auto (cheapest tier meeting --max-error), exact (the reference), fast, image (the lecture's)")
        ->capture_default_str();
    app.add_option("--max-error", a->maxError, "For --method auto: the largest relative RMSE acceptable")->capture_default_str();
    app.add_option("--tail", a->tail, "Energy fraction the kernel truncation may drop (default 1e-6, GGX 1e-3)");
    app.add_option("--to", a->to, "Output layout (default: the input's): " + layoutNameList());
    app.add_option("--from", a->from, "Input layout (default: the file's envmap attribute, else a guess from the aspect ratio)");
    app.add_option("--size", a->size, "Output size: N or WxH (default: the input's, or its angular resolution in --to)");
    addInputOptions(app, a->in);
    addOutputOptions(app, a->out);
    app.footer(R"(Examples:
  sphmap blur probe.exr -o glossy.exr --sigma 8
  sphmap blur probe.exr -o rough.exr --ggx 0.3 --to cube --size 256
  sphmap blur probe.exr -o glossy_%d.exr --levels 6
  sphmap blur probe.exr -o lecture.exr --image-sigma 20      (the lecture's image-space blur)
  sphmap blur env.hdr -o irradiance.exr --irradiance --to latlong --size 64)");
    return [a] { return runBlur(*a); };
}

const bool registered = registerCommand({"blur", "Glossy maps: blur on the sphere with a Gaussian, Phong, Blinn, GGX or cosine lobe", 40, setupBlur});

} // namespace
} // namespace sphmap::cli
