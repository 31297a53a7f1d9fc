// sphmap sh: spherical-harmonic coefficients of an environment (radiance or irradiance), and
// their reconstruction as a map.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <sstream>

#include "command.h"
#include "sphmap/sh.h"

namespace sphmap::cli {
namespace {

struct ShArgs {
    std::string input, output, to, from, size, format, convention = "threejs", window = "none", rotate;
    int bands = 3;
    double windowWidth = std::numeric_limits<double>::quiet_NaN();  // NaN: not given (so that 0 is an error)
    bool irradiance = false, json = false;
    InputOptions in;
    OutputOptions out;
};

const char* kBasis =
    "real orthonormal SH without the Condon-Shortley phase, polar axis +z, index l(l+1)+m "
    "(Ramamoorthi-Hanrahan, three.js SphericalHarmonics3)";

std::string coefficientName(int i) {
    const int l = int(std::sqrt(double(i)));
    return "L" + std::to_string(l) + std::to_string(i - l * (l + 1));
}

std::string number(double v) {
    if (v == 0) v = 0.0;  // no "-0" for the zero bands
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

int runSh(const ShArgs& a) {
    const std::string cmd = "sh";
    if (a.bands < 1 || a.bands > kMaxShBands)
        throw UsageError("--bands: expected 1 to " + std::to_string(kMaxShBands) + " bands (bands² coefficients), got " +
                         std::to_string(a.bands));
    std::string format = a.format.empty() ? (a.json ? "json" : "text") : a.format;
    choiceOption<int>(format, "--format", "format", {{"text", 0}, {"json", 1}, {"cpp", 2}});
    if (a.json && format != "json") throw UsageError("--json and --format " + format + " disagree; give one of them");
    const ShConvention convention = choiceOption<ShConvention>(
        a.convention, "--convention", "convention",
        {{"threejs", ShConvention::ThreeJs}, {"filament", ShConvention::Filament}, {"filament-shader", ShConvention::FilamentShader}});
    if (convention == ShConvention::FilamentShader && (a.bands != 3 || !a.irradiance))
        throw UsageError("--convention filament-shader: Filament's pre-scaled form is 3 bands of irradiance; give --bands 3 "
                         "--irradiance");
    const ShWindow window = choiceOption<ShWindow>(
        a.window, "--window", "window", {{"none", ShWindow::None}, {"hanning", ShWindow::Hanning}, {"lanczos", ShWindow::Lanczos}});
    const bool widthGiven = !std::isnan(a.windowWidth);
    if (widthGiven && !(a.windowWidth > 0 && std::isfinite(a.windowWidth)))
        throw UsageError("--window-width: expected a positive band count, got " + number(a.windowWidth));
    if (widthGiven && window == ShWindow::None) throw UsageError("--window-width needs --window hanning or lanczos");
    const Mat3 rotation = rotationOption(a.rotate, "--rotate");
    if (!a.from.empty()) layoutOption(a.from, "--from");
    if (a.output.empty() && (!a.to.empty() || !a.size.empty()))
        throw UsageError(std::string(!a.to.empty() ? "--to" : "--size") + " sets the reconstructed map; give -o FILE to write it");
    if (!a.to.empty()) sizeOption(a.size, layoutOption(a.to, "--to"), "--size");  // bad values before reading

    LoadedImage loaded = loadInput(a.input, a.in, cmd);
    const Layout from = resolveLayout(loaded, a.from, cmd);
    auto srcProj = makeProjection(from, loaded.image.width, loaded.image.height);
    if (!srcProj) throw UsageError(srcProj.message());
    const auto t0 = std::chrono::steady_clock::now();
    auto radiance = projectSH(loaded.image, **srcProj, a.bands, rotation, globals().threads);
    if (!radiance) throw RuntimeError(radiance.message() + " (" + a.input + ")");
    const double width = widthGiven ? a.windowWidth : double(a.bands);
    const ShCoefficients windowed = applyWindow(*radiance, window, width);
    const ShCoefficients sh = a.irradiance ? irradianceSH(windowed) : windowed;
    const ShCoefficients printed = toConvention(sh, convention, a.irradiance);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const std::string quantity = !a.irradiance                              ? "radiance"
                                 : convention == ShConvention::ThreeJs ? "irradiance"
                                 : convention == ShConvention::Filament ? "irradiance/pi"
                                                                        : "irradiance/pi, pre-scaled by the basis constants";
    const std::string basis =
        convention == ShConvention::ThreeJs ? kBasis
        : convention == ShConvention::Filament
            ? "real orthonormal SH with the Condon-Shortley phase (odd m negated), polar axis +z, index l(l+1)+m "
              "(Filament cmgen --sh)"
            : "bare polynomials 1, y, z, x, xy, yz, 3z^2-1, xz, x^2-y^2 (Filament cmgen --sh-shader, "
              "IndirectLight::Builder::irradiance)";
    const int count = printed.bands * printed.bands;
    if (format == "json") {
        Json j{{"file", a.input},
               {"layout", std::string(layoutName(from))},
               {"bands", a.bands},
               {"coefficient_count", count},
               {"quantity", quantity},
               {"convention", a.convention},
               {"basis", basis},
               {"frame", "sphmap world: right-handed, +y up, a latlong's centre is +z"},
               {"window", a.window}};
        if (window != ShWindow::None) j["window_width"] = width;
        if (!a.rotate.empty()) j["rotate"] = a.rotate;
        Json names = Json::array(), coeffs = Json::array();
        for (int i = 0; i < count; ++i) {
            names.push_back(coefficientName(i));
            coeffs.push_back(Json::array({printed.c[i].x + 0.0, printed.c[i].y + 0.0, printed.c[i].z + 0.0}));
        }
        j["names"] = std::move(names);
        j["coefficients"] = std::move(coeffs);
        printJson(j);
    } else if (format == "cpp") {
        std::printf("// sphmap sh %s: %d bands, %d coefficients of %s\n// basis: %s\n// frame: sphmap world (right-handed, +y up, a latlong's centre +z)\n",
                    a.input.c_str(), printed.bands, count, quantity.c_str(), basis.c_str());
        std::printf("const float kSphericalHarmonics[%d][3] = {\n", count);
        for (int i = 0; i < count; ++i)
            std::printf("    {%s, %s, %s},  // %s\n", number(printed.c[i].x).c_str(), number(printed.c[i].y).c_str(),
                        number(printed.c[i].z).c_str(), coefficientName(i).c_str());
        std::printf("};\n");
    } else {
        for (int i = 0; i < count; ++i)
            std::printf("%-5s %15s %15s %15s\n", coefficientName(i).c_str(), number(printed.c[i].x).c_str(),
                        number(printed.c[i].y).c_str(), number(printed.c[i].z).c_str());
    }
    std::fflush(stdout);
    char line[512];
    std::snprintf(line, sizeof line, "%s %d×%d, %d bands (%d coefficients) of %s, %s convention%s, %.3f s",
                  std::string(layoutName(from)).c_str(), loaded.image.width, loaded.image.height, a.bands, count,
                  quantity.c_str(), a.convention.c_str(),
                  window == ShWindow::None ? "" : (", " + a.window + " window of width " + number(width)).c_str(), seconds);
    note(cmd, line);

    if (!a.output.empty()) {
        const Layout to = a.to.empty() ? from : layoutOption(a.to, "--to");
        glm::ivec2 outSize(loaded.image.width, loaded.image.height);
        if (const auto size = sizeOption(a.size, to, "--size")) outSize = *size;
        else if (to != from) outSize = layoutSizeFor(to, 64);
        auto dstProj = makeProjection(to, outSize.x, outSize.y);
        if (!dstProj) throw UsageError("--size: " + dstProj.message());
        // Irradiance maps hold E/π, the radiance of a white Lambertian surface: what
        // `sphmap blur --irradiance` writes.
        const Image map = renderSH(sh, **dstProj, a.irradiance ? 1.0 / 3.14159265358979323846 : 1.0, globals().threads);
        size_t negative = 0;
        for (float v : map.pixels) negative += v < 0;
        writeOutput(a.output, map, to, a.out, {a.input}, cmd);
        if (negative)
            warn(cmd, std::to_string(negative) + " values below 0 in the reconstruction (ringing of a truncated series; "
                                                 "--window hanning or lanczos damps it) (" + a.output + ")");
        note(cmd, std::string("reconstruction: ") + std::string(layoutName(to)) + " " + std::to_string(outSize.x) + "×" +
                      std::to_string(outSize.y) + (a.irradiance ? ", irradiance/π" : ", radiance") + " → " + a.output);
    }
    return kExitOk;
}

std::function<int()> setupSh(CLI::App& app) {
    auto a = std::make_shared<ShArgs>();
    app.add_option("input", a->input, "Input map (EXR, HDR, PNG, JPEG, TIFF), any layout")->required();
    app.add_option("--bands", a->bands, "Number of bands, 1 to 8 (bands² coefficients; 3 gives the usual 9)")->capture_default_str();
    app.add_flag("--irradiance", a->irradiance,
                 "Convolve with the clamped cosine (Ramamoorthi-Hanrahan): E_lm = A_l·L_lm, so that Σ E_lm·Y_lm(n) is the "
                 "irradiance at normal n");
    app.add_flag("--json", a->json, "Print the coefficients as JSON (the same as --format json)");
    app.add_option("--format", a->format, "How to print the coefficients: text (default), json, cpp (a C++ array)");
    app.add_option("--convention", a->convention,
                   "threejs: this basis, without the Condon-Shortley phase (three.js LightProbe.sh takes the radiance "
                   "coefficients); filament: odd m negated, irradiance divided by π (cmgen --sh --sh-irradiance); "
                   "filament-shader: with --bands 3 --irradiance, cmgen's --sh-shader form for "
                   "IndirectLight::Builder::irradiance")
        ->capture_default_str();
    app.add_option("--window", a->window, "Damp the higher bands against ringing: none, hanning, lanczos (σ factors)")
        ->capture_default_str();
    app.add_option("--window-width", a->windowWidth, "The window's width W in bands (default: --bands); bands l ≥ W are cut")
        ->check(finiteNumber());
    app.add_option("--rotate", a->rotate,
                   "Turn the environment first by yaw,pitch,roll degrees (as convert --rotate); 90,0,0 matches "
                   "three.js's equirectangular mapping (docs/engine.md)");
    app.add_option("--from", a->from, "Input layout (default: the file's envmap attribute, else a guess from the aspect ratio)");
    app.add_option("-o,--output", a->output, "Also write the map the coefficients reconstruct (irradiance maps hold E/π, as "
                                             "blur --irradiance)");
    app.add_option("--to", a->to, "Layout of the reconstruction (default: the input's): " + layoutNameList());
    app.add_option("--size", a->size, "Size of the reconstruction: N or WxH (default: the input's; for another layout 64: a 128×64 latlong, "
                                  "64-texel cube faces, a 64×64 sphere or angular map)");
    addInputOptions(app, a->in);
    addOutputOptions(app, a->out);
    app.footer(R"(Basis: real orthonormal spherical harmonics in sphmap's world frame (right-handed, +y up, the
latlong's centre +z), polar axis +z, coefficient l(l+1)+m: L00, L1-1 (y), L10 (z), L11 (x), L2-2 (xy),
L2-1 (yz), L20 (3z²-1), L21 (xz), L22 (x²-y²), ... (three.js's SphericalHarmonics3 order and signs).

Examples:
  sphmap sh probe.exr --bands 3                   (radiance: what three.js's LightProbe.sh holds)
  sphmap sh probe.exr --bands 3 --json            (its "coefficients", flattened, for LightProbe.sh.fromArray)
  sphmap sh probe.exr --bands 3 --irradiance --json
  sphmap sh probe.exr --bands 3 --irradiance --convention filament-shader --format cpp
  sphmap sh probe.exr --bands 3 --to latlong --size 256x128 -o rec.exr
  sphmap sh sunny.exr --bands 5 --irradiance --window hanning -o irr.exr --to latlong --size 64x32)");
    return [a] { return runSh(*a); };
}

const bool registered = registerCommand({"sh", "Spherical harmonics of a map: radiance or irradiance coefficients, and the map they make", 45, setupSh});

} // namespace
} // namespace sphmap::cli
