// sphmap blur: glossy maps, one level or a chain, in any layout.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "chain_output.h"
#include "command.h"
#include "sphmap/blur.h"
#include "sphmap/kernel.h"
#include "sphmap/mip_chain.h"

namespace sphmap::cli {
namespace {

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
bool given(double v) { return !std::isnan(v); }

struct BlurArgs {
    std::string input, output, to, from, size, method = "auto", sigma, sigmas;
    // NaN = not given (so that --phong 0 or --phong -5 is an error, not an absent option).
    double imageSigma = kUnset, kappa = kUnset, phong = kUnset, blinn = kUnset, ggx = kUnset, maxError = 0.005, tail = 0;
    bool irradiance = false, mips = false;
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

/// --mips: the chain as the mip levels of one file (docs/blur.md, "Prefiltered chains"). The
/// levels are blurred at the full size (sharing reduced maps, exactly as --levels writes them),
/// then each is reduced to its mip size by the solid-angle mean over the texels it covers.
int runMips(const BlurArgs& a, BlurOptions& options, const std::vector<std::unique_ptr<Kernel>>& kernels) {
    const std::string cmd = "blur";
    if (a.levels == 0) throw UsageError("--mips: needs a roughness chain, --levels N (N ≥ 2)");
    if (a.levels < 2) throw UsageError("--mips: needs at least 2 levels, got --levels " + std::to_string(a.levels));
    if (levelPath(a.output, 0))
        throw UsageError("-o: --mips writes one file (chain.exr or chain.ktx2), not a pattern: '" + a.output + "'");
    const bool ktx2 = isKtx2Path(a.output);
    std::string ext = std::filesystem::path(a.output).extension().string();
    for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (!ktx2 && ext != ".exr")
        throw UsageError("-o: --mips writes OpenEXR (.exr) or KTX2 (.ktx2), got '" + a.output + "'");
    if (a.to.empty()) throw UsageError("--mips: say the layout of the chain: --to cube or --to latlong");
    const Layout to = layoutOption(a.to, "--to");
    if (to != Layout::CubeStrip && to != Layout::LatLong)
        throw UsageError("--to: a mip-mapped chain is a cube or a latlong (--to cube, --to latlong), got '" + a.to + "'");
    if (ktx2 && to != Layout::CubeStrip) throw UsageError("--to: a .ktx2 chain is a cube map: use --to cube (got '" + a.to + "')");
    std::optional<glm::ivec2> size = sizeOption(a.size, to, "--size");
    if (size)
        if (Status s = checkMipBase(to, *size); !s) throw UsageError("--size: " + s.message());
    if (!a.from.empty()) layoutOption(a.from, "--from");

    LoadedImage loaded = loadInput(a.input, a.in, cmd);
    refuseOverwritingInputs(a.output, {a.input});
    const Layout from = resolveLayout(loaded, a.from, cmd);
    auto srcProj = makeProjection(from, loaded.image.width, loaded.image.height);
    if (!srcProj) throw UsageError(srcProj.message());
    // Without --size: the power of two nearest to the size that keeps the input's resolution.
    const glm::ivec2 base = size ? *size : nearestMipBase(to, matchingSize(from, loaded.image.width, loaded.image.height, to));
    const int usable = layoutMipCount(to, base);
    if (a.levels > usable)
        throw UsageError("--levels: " + std::to_string(a.levels) + " levels do not fit the mips of a " + std::string(layoutName(to)) +
                         " of " + std::to_string(base.x) + "×" + std::to_string(base.y) + " (at most " + std::to_string(usable) +
                         "); choose a larger --size or fewer levels");
    auto dstProj = makeProjection(to, base.x, base.y);
    if (!dstProj) throw UsageError("--size: " + dstProj.message());

    options.threads = globals().threads;
    options.reporter = makeReporter(cmd);
    std::vector<BlurStats> stats;
    const auto t0 = std::chrono::steady_clock::now();
    auto full = blurChain(loaded.image, **srcProj, kernels, **dstProj, options, &stats);
    if (!full) throw RuntimeError(full.message() + " (" + a.input + ")");
    // KTX2 holds the prefiltered levels only; OpenEXR's MIPMAP_LEVELS mode needs every level down
    // to 1×1, and the ones past the chain repeat its last (roughest) level at their size.
    const int mipCount = ktx2 ? a.levels : fullMipCount(base);
    std::vector<Image> mips;
    for (int l = 0; l < mipCount; ++l) {
        auto level = downsampleToMip((*full)[size_t(std::min(l, a.levels - 1))], to, l);
        if (!level) throw RuntimeError(level.message());
        mips.push_back(std::move(*level));
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const std::vector<double> alpha = chainRoughness(a.levels, mipCount);
    std::string alphaList;
    for (double v : alpha) {
        char item[32];
        std::snprintf(item, sizeof item, "%s%.6g", alphaList.empty() ? "" : " ", v);
        alphaList += item;
    }
    const std::vector<std::pair<std::string, std::string>> attributes = {
        {"sphmap:roughness", alphaList},
        {"sphmap:roughnessRule", chainRoughnessRule(a.levels)},
        {"sphmap:prefilteredLevels", std::to_string(a.levels)}};
    if (ktx2) {
        writeKtx2Output(a.output, mips, a.out, {a.input}, cmd, attributes);
    } else {
        MipChainWriteOptions wo;
        wo.half = a.out.half;
        wo.layout = to;
        wo.attributes = attributes;
        wo.reporter.warn = [cmd](const std::string& s) { warn(cmd, s); };
        if (Status s = writeMipChainExr(a.output, mips, wo); !s) throw RuntimeError(s.message());
    }
    for (int l = 0; l < mipCount; ++l) {
        char line[256];
        const BlurStats& s = stats[size_t(std::min(l, a.levels - 1))];
        std::snprintf(line, sizeof line, "%s: mip %d, %d×%d, GGX alpha %.4g%s", a.output.c_str(), l, mips[size_t(l)].width,
                      mips[size_t(l)].height, alpha[size_t(l)],
                      l >= a.levels ? " (past the chain: its last level, smaller)" : s.tier == "copy" ? " (the sharp map)" : "");
        note(cmd, line);
    }
    char line[256];
    std::snprintf(line, sizeof line, "%s %d×%d → %s %d×%d, %d levels in %d mips (%s), %.3f s", std::string(layoutName(from)).c_str(),
                  loaded.image.width, loaded.image.height, std::string(layoutName(to)).c_str(), base.x, base.y, a.levels, mipCount,
                  ktx2 ? (a.out.half ? "KTX2 RGBA16F" : "KTX2 RGBA32F") : (a.out.half ? "OpenEXR half" : "OpenEXR float"), seconds);
    note(cmd, line);
    return kExitOk;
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
    const bool ktx2 = isKtx2Path(a.output);
    if (a.mips) return runMips(a, options, kernels);
    if (ktx2)
        throw UsageError("-o: a .ktx2 output is a prefiltered cube chain: give --levels N --mips --to cube (got '" + a.output + "')");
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
    app.add_flag("--mips", a->mips,
                 "With --levels: write the chain as the mip levels of one file, -o chain.exr (tiled, mip-mapped "
                 "OpenEXR) or chain.ktx2 (KTX2 cube); needs --to cube or --to latlong");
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
  sphmap blur probe.exr -o chain.exr --levels 6 --mips --to cube      (one mip-mapped EXR)
  sphmap blur probe.exr -o chain.ktx2 --levels 5 --mips --to cube --half   (KTX2, RGBA16F)
  sphmap blur probe.exr -o lecture.exr --image-sigma 20      (the lecture's image-space blur)
  sphmap blur env.hdr -o irradiance.exr --irradiance --to latlong --size 64)");
    return [a] { return runBlur(*a); };
}

const bool registered = registerCommand({"blur", "Glossy maps: blur on the sphere with a Gaussian, Phong, Blinn, GGX or cosine lobe", 40, setupBlur});

} // namespace
} // namespace sphmap::cli
