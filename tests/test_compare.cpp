// compareMaps and `sphmap compare`: which grid the error is integrated over, and that the
// texel-by-texel figure is the exact one where both maps share a grid.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include "sphmap/analytic.h"
#include "sphmap/io.h"
#include "sphmap/metrics.h"
#include "test_support.h"

namespace sphmap {
namespace {

std::unique_ptr<Projection> proj(Layout layout, int w, int h) { return std::move(*makeProjection(layout, w, h)); }

// b = 1 everywhere, a = 1 ± 0.1 in a checkerboard of texels: the texel-by-texel relative RMSE is
// 0.1 exactly (every texel is off by 0.1 of b), whatever the weights.
TEST(Compare, TexelByTexelIsExactWhereResamplingHidesTheError) {
    const int n = 256;
    auto p = proj(Layout::Sphere, n, n);
    Image b(n, n, 3, 1.0f), a(n, n, 3);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x)
            for (int c = 0; c < 3; ++c) a.at(x, y)[c] = ((x + y) % 2) ? 1.1f : 0.9f;
    const CompareResult exact = compareMaps(a, *p, b, *p);
    EXPECT_EQ(exact.grid, CompareGrid::TexelByTexel);
    EXPECT_EQ(exact.gridWidth, n);
    // float 1.1f and 0.9f are within 3e-8 of 1.1 and 0.9.
    EXPECT_NEAR(exact.all.relRmse, 0.1, 1e-6);
    // The same figures as the tests' exact comparison.
    const CompareResult same = compareSameLayout(a, b, *p);
    EXPECT_NEAR(same.all.relRmse, exact.all.relRmse, 1e-12);
    EXPECT_NEAR(same.all.solidAngle, exact.all.solidAngle, 1e-9);
    // Bilinear samples on a latlong grid average neighbouring texels of opposite sign: they
    // report a fraction of the true error (that is what texel by texel removes).
    CompareOptions latlong;
    latlong.gridHeight = n;
    const CompareResult resampled = compareMaps(a, *p, b, *p, latlong);
    EXPECT_EQ(resampled.grid, CompareGrid::CommonLatLong);
    std::printf("checkerboard ±0.1: texel by texel %.4f, common latlong grid %.4f\n", exact.all.relRmse,
                resampled.all.relRmse);
    EXPECT_LT(resampled.all.relRmse, 0.08);  // measured 0.034
}

// Maps of different sizes or layouts: the coarser is sampled on the finer one's grid, and an
// analytic environment rendered into both compares closely either way round.
TEST(Compare, CoarserMapIsSampledOnTheFinerGrid) {
    const AnalyticEnvironment env = AnalyticEnvironment::random(7, 8, 5, 60);  // smooth lobes
    auto fine = proj(Layout::LatLong, 512, 256);
    auto coarse = proj(Layout::CubeStrip, 64, 384);
    const Image f = renderAnalytic(env, *fine), c = renderAnalytic(env, *coarse);
    const CompareResult onB = compareMaps(c, *coarse, f, *fine);
    EXPECT_EQ(onB.grid, CompareGrid::OnB);
    EXPECT_EQ(onB.gridWidth, 512);
    EXPECT_EQ(onB.gridHeight, 256);
    const CompareResult onA = compareMaps(f, *fine, c, *coarse);
    EXPECT_EQ(onA.grid, CompareGrid::OnA);
    EXPECT_EQ(onA.gridWidth, 512);
    // The whole sphere is covered: the fine latlong's solid angles sum to 4π (to float rounding).
    EXPECT_NEAR(onB.all.solidAngle, 4 * M_PI, 1e-6);
    // Bilinear reads of a 64² cube face of lobes at least ~7° wide (λ ≤ 60): measured 1.9e-3 both
    // ways round; the bound is that with a margin of 2.6×.
    std::printf("cube 64² vs latlong 512×256: rel RMSE on the latlong's grid %.3g, either way round %.3g\n",
                onB.all.relRmse, onA.all.relRmse);
    EXPECT_LT(onB.all.relRmse, 5e-3) << onB.all.relRmse;
    EXPECT_LT(onA.all.relRmse, 5e-3) << onA.all.relRmse;
    // Flux is the solid-angle integral of either map: the cube's texel averages carry it.
    EXPECT_LT(std::abs(onB.all.fluxError), 1e-3);
}

TEST(Compare, TheCommandSaysWhichGridItUsed) {
    const std::string dir = test::scratch("compare_grid");
    const AnalyticEnvironment env = AnalyticEnvironment::random(3, 6, 5, 60);
    auto ll = proj(Layout::LatLong, 256, 128);
    auto cube = proj(Layout::CubeStrip, 48, 288);
    WriteOptions wo;
    wo.layout = Layout::LatLong;
    ASSERT_TRUE(writeImage(dir + "/ll.exr", renderAnalytic(env, *ll), wo));
    wo.layout = Layout::CubeStrip;
    ASSERT_TRUE(writeImage(dir + "/cube.exr", renderAnalytic(env, *cube), wo));
    const auto json = [&](const std::string& args) {
        const auto r = test::sphmap("compare " + args + " --json -q");
        EXPECT_EQ(r.exitCode, 0) << r.output;
        return nlohmann::json::parse(r.output.substr(r.output.find('{')));
    };
    const auto same = json(dir + "/ll.exr " + dir + "/ll.exr");
    EXPECT_EQ(same["grid"], "texel by texel");
    EXPECT_EQ(same["all"]["rel_rmse"], 0.0);
    const auto onB = json(dir + "/cube.exr " + dir + "/ll.exr");
    EXPECT_EQ(onB["grid"], "on b's grid");
    EXPECT_EQ(onB["grid_size"], nlohmann::json::array({256, 128}));
    const auto common = json(dir + "/cube.exr " + dir + "/ll.exr --grid 64");
    EXPECT_EQ(common["grid"], "common latlong grid");
    EXPECT_EQ(common["grid_size"], nlohmann::json::array({128, 64}));
    const auto text = test::sphmap("compare " + dir + "/cube.exr " + dir + "/ll.exr -q");
    EXPECT_NE(text.output.find("measured on b's grid (256×128)"), std::string::npos) << text.output;
}

} // namespace
} // namespace sphmap
