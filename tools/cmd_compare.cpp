// sphmap compare: error between two maps of any layouts, with solid-angle weights.
#include <cstdio>

#include "command.h"
#include "sphmap/metrics.h"

namespace sphmap::cli {
namespace {

struct CompareArgs {
    std::string a, b, fromA, fromB;
    bool json = false;
    int grid = 0;
    InputOptions in;
};

Json regionJson(const RegionError& r) {
    return Json{{"rel_rmse", r.relRmse}, {"flux_a", r.fluxA},     {"flux_b", r.fluxB},
                {"flux_error", r.fluxError}, {"max_abs", r.maxAbs}, {"p99_abs", r.p99Abs},
                {"psnr_db", r.psnr},         {"solid_angle_sr", r.solidAngle}, {"samples", r.texels}};
}

int runCompare(const CompareArgs& a) {
    const std::string cmd = "compare";
    // Bad names are refused before reading.
    if (!a.fromA.empty()) layoutOption(a.fromA, "--from-a");
    if (!a.fromB.empty()) layoutOption(a.fromB, "--from-b");
    checkInputOptions(a.in);
    LoadedImage la = loadInput(a.a, a.in, cmd);
    LoadedImage lb = loadInput(a.b, a.in, cmd);
    const Layout layA = resolveLayout(la, a.fromA, cmd, "--from-a"), layB = resolveLayout(lb, a.fromB, cmd, "--from-b");
    auto pa = makeProjection(layA, la.image.width, la.image.height);
    auto pb = makeProjection(layB, lb.image.width, lb.image.height);
    if (!pa) throw UsageError(pa.message());
    if (!pb) throw UsageError(pb.message());
    CompareOptions co;
    co.gridHeight = a.grid;
    co.threads = globals().threads;
    const CompareResult r = compareMaps(la.image, **pa, lb.image, **pb, co);
    if (a.json) {
        printJson(Json{{"a", a.a},
                       {"b", a.b},
                       {"layout_a", std::string(layoutName(layA))},
                       {"layout_b", std::string(layoutName(layB))},
                       {"grid", compareGridName(r.grid)},
                       {"grid_size", {r.gridWidth, r.gridHeight}},
                       {"all", regionJson(r.all)},
                       {"front", regionJson(r.front)},
                       {"rim", regionJson(r.rim)}});
        return kExitOk;
    }
    std::printf("a: %s (%s %d×%d)\nb: %s (%s %d×%d, the reference)\n", a.a.c_str(), std::string(layoutName(layA)).c_str(),
                la.image.width, la.image.height, a.b.c_str(), std::string(layoutName(layB)).c_str(), lb.image.width, lb.image.height);
    std::printf("measured %s (%d×%d)\n", compareGridName(r.grid), r.gridWidth, r.gridHeight);
    std::printf("%-26s %10s %11s %11s %11s %9s %8s\n", "region", "rel RMSE", "flux err", "max |a-b|", "p99 |a-b|", "PSNR dB", "sr");
    const auto row = [](const char* name, const RegionError& e) {
        std::printf("%-26s %10.4g %+11.3e %11.4g %11.4g %9.2f %8.4f\n", name, e.relRmse, e.fluxError, e.maxAbs, e.p99Abs,
                    e.psnr, e.solidAngle);
    };
    row("whole sphere", r.all);
    row("+z hemisphere", r.front);
    row("rim band (>150° from +z)", r.rim);
    return kExitOk;
}

std::function<int()> setupCompare(CLI::App& app) {
    auto a = std::make_shared<CompareArgs>();
    app.add_option("a", a->a, "The map to measure")->required();
    app.add_option("b", a->b, "The reference map")->required();
    app.add_option("--from-a", a->fromA, "Layout of a (default: attribute, else aspect ratio)");
    app.add_option("--from-b", a->fromB, "Layout of b (default: attribute, else aspect ratio)");
    app.add_option("--grid", a->grid, "Sample both maps on a common latlong grid of this height instead")->check(CLI::Range(8, 8192));
    app.add_flag("--json", a->json, "Print the figures as JSON");
    addInputOptions(app, a->in);
    app.footer(R"(Maps of one layout and size are compared texel by texel. Otherwise the coarser map is sampled
(bilinear, seam-aware) at the texel centres of the finer one; --grid H samples both on a latlong
grid 2H×H instead. The output says which. Each texel is weighted by its solid angle.
rel RMSE = sqrt(∫|a−b|²dω / ∫|b|²dω); flux err = (∫a − ∫b)/∫b; PSNR after the tonemap
(x/(1+x))^(1/2.2). Texels with alpha < 0.5 in either map are left out.
Examples:
  sphmap compare probe_latlong.exr reference.exr
  sphmap compare glossy.exr exact.exr --from-a sphere --json
  sphmap compare probe_sphere.exr reference.exr --grid 1024)");
    return [a] { return runCompare(*a); };
}

const bool registered = registerCommand({"compare", "Error between two maps (any layouts), solid-angle weighted", 40, setupCompare});

} // namespace
} // namespace sphmap::cli
