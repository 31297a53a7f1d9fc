// sphmap dfg: the split-sum DFG lookup table for GGX with height-correlated Smith visibility.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "command.h"
#include "sphmap/dfg.h"

namespace sphmap::cli {
namespace {

struct DfgArgs {
    std::string output;
    int size = 128;
    bool multiscatter = false, half = false;
};

int runDfg(const DfgArgs& a) {
    const std::string cmd = "dfg";
    if (a.size < 1 || a.size > 1024) throw UsageError("--size: expected 1 to 1024 texels, got " + std::to_string(a.size));
    std::string ext = std::filesystem::path(a.output).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".exr" && ext != ".png" && ext != ".hdr" && ext != ".tif" && ext != ".tiff")
        throw UsageError("-o: the table is written as .exr (float), .png (8-bit, linear), .hdr or .tif, not '" + a.output + "'");
    if (a.half && ext != ".exr") throw UsageError("--half is for .exr outputs");

    const auto t0 = std::chrono::steady_clock::now();
    auto table = dfgTable(a.size, a.multiscatter, globals().threads, makeReporter(cmd));
    if (!table) throw RuntimeError(table.message());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    WriteOptions wo;
    wo.half = a.half;
    // A lookup table, not a picture: PNG gets the values as they are (0..1 → 0..255), no sRGB curve.
    wo.displayColorSpace = "linear";
    wo.reporter.warn = [cmd](const std::string& s) { warn(cmd, s); };
    if (Status s = writeImage(a.output, *table, wo); !s) throw RuntimeError(s.message());
    char line[512];
    std::snprintf(line, sizeof line,
                  "%d×%d %s DFG (R = %s, G = %s, B = 0); columns n·v = (x+0.5)/%d, rows perceptual roughness "
                  "1 − (y+0.5)/%d (row 0 at the top is the roughest), GGX α = roughness², %.2f s → %s",
                  a.size, a.size, a.multiscatter ? "multiscatter" : "single-scatter",
                  a.multiscatter ? "∫Fc·DV·cos" : "scale (f0)", a.multiscatter ? "∫DV·cos" : "bias (f90)", a.size, a.size,
                  seconds, a.output.c_str());
    note(cmd, line);
    return kExitOk;
}

std::function<int()> setupDfg(CLI::App& app) {
    auto a = std::make_shared<DfgArgs>();
    app.add_option("-o,--output", a->output, "Output table: .exr (float), .png (8-bit, linear values), .hdr, .tif")->required();
    app.add_option("--size", a->size, "Table size in texels (square), 1 to 1024 (128: about 2 s, 1.7 s of CPU; the time grows with size²)")->capture_default_str();
    app.add_flag("--multiscatter", a->multiscatter,
                 "Store (∫Fc·DV·cos, ∫DV·cos) instead of (scale, bias): for mix(x, y, f0) and the energy compensation "
                 "1 + f0·(1/y − 1), as Filament's multiscatter DFG");
    app.add_flag("--half", a->half, "Write EXR as half float (an RG16F texture's precision)");
    app.footer(R"(The split-sum DFG table of GGX with Smith height-correlated visibility, as Filament defines it:
R = ∫ D·V·(1 − Fc)·(n·l) dω, G = ∫ D·V·Fc·(n·l) dω, Fc = (1 − v·h)⁵, so specular = prefiltered ·
(f0·R + f90·G). Column x: n·v = (x + 0.5)/size. Row y (row 0 at the top of the image): perceptual
roughness 1 − (y + 0.5)/size, GGX α = roughness². Uploaded bottom row first (as GL does), it is
sampled at (n·v, perceptual roughness).

Examples:
  sphmap dfg -o dfg.exr --size 64
  sphmap dfg -o dfg.png --size 128                (an 8-bit preview)
  sphmap dfg -o dfg_ms.exr --size 128 --multiscatter --half)");
    return [a] { return runDfg(*a); };
}

const bool registered = registerCommand({"dfg", "The split-sum DFG lookup table (GGX, height-correlated Smith) for image-based lighting", 46, setupDfg});

} // namespace
} // namespace sphmap::cli
