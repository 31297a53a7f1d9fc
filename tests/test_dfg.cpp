// The DFG table against closed-form endpoints, an independent brute-force integration on a
// 16×16 grid of (n·v, roughness), its own quadrature refined, the table's axes, and the sphmap
// dfg command.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "sphmap/dfg.h"
#include "sphmap/io.h"
#include "test_support.h"

using namespace sphmap;

namespace {

constexpr double kPi = std::numbers::pi;

/// Independent brute force, written from the BRDF's parts rather than from V: D (GGX), Smith's
/// height-correlated G₂ = 1/(1 + Λ(v) + Λ(l)) with Λ(μ) = (√(1 + α² tan²θ) − 1)/2, Schlick's
/// Fc, integrated over the half vector h with dω_l = 4(v·h) dω_h by the midpoint rule on
/// θh = 90°·s³ (s uniform: cells of 1e-4 rad near n·h = 1, where a small α's peak is) and on
/// φ ∈ [0, 2π), n × 2n points, the BRDF cut where n·l ≤ 0.
glm::dvec2 bruteForce(double mu, double roughness, int n) {
    const double a = roughness * roughness, a2 = a * a, sinV = std::sqrt(1 - mu * mu);
    const auto lambda = [&](double c) { return 0.5 * (std::sqrt(1 + a2 * (1 - c * c) / (c * c)) - 1); };
    double x = 0, y = 0;
    for (int i = 0; i < n; ++i) {
        const double s = (i + 0.5) / n, th = 0.5 * kPi * s * s * s, dth = 1.5 * kPi * s * s / n;
        const double ch = std::cos(th), sh = std::sin(th);
        const double d = a2 / (kPi * std::pow(ch * ch * (a2 - 1) + 1, 2));
        for (int j = 0; j < 2 * n; ++j) {
            const double phi = (j + 0.5) / (2 * n) * 2 * kPi, dphi = kPi / n;
            const double vh = sinV * sh * std::cos(phi) + mu * ch;
            const double nl = 2 * vh * ch - mu;
            if (vh <= 0 || nl <= 0) continue;
            const double g2 = 1 / (1 + lambda(mu) + lambda(nl));
            const double brdfCos = d * g2 / (4 * mu * nl) * nl;  // f·(n·l) without Fresnel
            const double w = brdfCos * 4 * vh * sh * dth * dphi;
            const double fc = std::pow(1 - vh, 5);
            x += w * (1 - fc);
            y += w * fc;
        }
    }
    return {x, y};
}

} // namespace

// Endpoints in closed form. A mirror (roughness 0): D is a delta at h = n, G₂ = 1, so the
// integrals are Schlick's weights at v·h = n·v: x = 1 − (1 − μ)⁵, y = (1 − μ)⁵ (exact, 1e-12).
// Roughness 1 (α = 1): D = 1/π and V = 1/(2(μ + n·l)), so x + y = ∫₀¹ t/(μ + t) dt
// = 1 − μ·ln(1 + 1/μ) (1 − ln 2 = 0.30685 at μ = 1); the quadrature is converged to 1e-6
// (DfgQuadrature below), so 1e-5. Multiscatter stores (y, x + y) of the same integrals (1e-12).
TEST(Dfg, ClosedFormEndpoints) {
    double worstMirror = 0, worstRough = 0;
    for (double mu : {0.05, 0.25, 0.5, 0.75, 1.0}) {
        const glm::dvec2 m = dfgIntegral(mu, 0.0);
        EXPECT_NEAR(m.x, 1 - std::pow(1 - mu, 5), 1e-12) << mu;
        EXPECT_NEAR(m.y, std::pow(1 - mu, 5), 1e-12) << mu;
        worstMirror = std::max({worstMirror, std::abs(m.x - (1 - std::pow(1 - mu, 5))), std::abs(m.y - std::pow(1 - mu, 5))});
        const glm::dvec2 r = dfgIntegral(mu, 1.0);
        EXPECT_NEAR(r.x + r.y, 1 - mu * std::log(1 + 1 / mu), 1e-5) << mu;
        worstRough = std::max(worstRough, std::abs(r.x + r.y - (1 - mu * std::log(1 + 1 / mu))));
        for (double rough : {0.0, 0.3, 1.0}) {
            const glm::dvec2 s = dfgIntegral(mu, rough), ms = dfgIntegral(mu, rough, true);
            EXPECT_NEAR(ms.x, s.y, 1e-12);
            EXPECT_NEAR(ms.y, s.x + s.y, 1e-12);
        }
    }
    EXPECT_NEAR(dfgIntegral(1.0, 1.0).x + dfgIntegral(1.0, 1.0).y, 1 - std::log(2.0), 1e-5);
    std::printf("[ dfg ] closed-form endpoints: mirror worst %.2e, roughness 1 worst %.2e\n", worstMirror, worstRough);
}

// The check: within 1e-3 of an independent brute-force integration on a 16×16 grid of
// (n·v, roughness) at the texel centres of a 16² table. The brute force's own error, from its
// midpoint rule at n = 200 where n·l crosses 0 inside cells, is 1.8e-4 at worst (9.6e-4 at
// n = 100: second order), so 1e-3 is what the issue asks with room for it.
TEST(Dfg, AgainstIndependentBruteForceOn16x16Grid) {
    double worst = 0;
    for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) {
            const double mu = (i + 0.5) / 16, rough = 1 - (j + 0.5) / 16;
            const glm::dvec2 lib = dfgIntegral(mu, rough), ref = bruteForce(mu, rough, 200);
            const double e = std::max(std::abs(lib.x - ref.x), std::abs(lib.y - ref.y));
            worst = std::max(worst, e);
            EXPECT_LT(e, 1e-3) << "n·v " << mu << " roughness " << rough << ": " << lib.x << ", " << lib.y << " vs "
                               << ref.x << ", " << ref.y;
        }
    std::printf("[ dfg ] 16x16 grid against the brute force: worst difference %.2e\n", worst);
}

// The table's quadrature against one 6× finer in θh and 6× in φ, on a 32² grid that reaches
// n·v = 1/64 (the grazing corner, where the visible azimuths close fastest): the measured worst
// is 3.2e-7; 1e-5 keeps the table's stated accuracy.
TEST(Dfg, QuadratureConverged) {
    const DfgQuadrature fine{12, 4, 96};
    double worst = 0;
    for (int j = 0; j < 32; j += 3)
        for (int i = 0; i < 32; ++i) {
            const double mu = (i + 0.5) / 32, rough = 1 - (j + 0.5) / 32;
            const glm::dvec2 a = dfgIntegral(mu, rough), b = dfgIntegral(mu, rough, false, fine);
            worst = std::max({worst, std::abs(a.x - b.x), std::abs(a.y - b.y)});
        }
    std::printf("[ dfg ] default quadrature against a 6x finer one: worst %.2e\n", worst);
    EXPECT_LT(worst, 1e-5);
}

// The table's axes: column x is n·v = (x + 0.5)/size, row y is roughness 1 − (y + 0.5)/size
// (row 0 the roughest), blue 0; exact up to float rounding (1e-7).
TEST(Dfg, TableAxes) {
    auto t = dfgTable(8);
    ASSERT_TRUE(t.ok());
    ASSERT_EQ(t->width, 8);
    ASSERT_EQ(t->channels, 3);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            const glm::dvec2 v = dfgIntegral((x + 0.5) / 8, 1 - (y + 0.5) / 8);
            EXPECT_NEAR(t->at(x, y)[0], v.x, 1e-7);
            EXPECT_NEAR(t->at(x, y)[1], v.y, 1e-7);
            EXPECT_EQ(t->at(x, y)[2], 0.0f);
        }
    // The mirror-like bottom row keeps nearly all the energy; the rough top row loses some.
    EXPECT_GT(t->at(7, 7)[0] + t->at(7, 7)[1], 0.99f);
    EXPECT_LT(t->at(7, 0)[0] + t->at(7, 0)[1], 0.5f);
    EXPECT_FALSE(dfgTable(0).ok());
}

// `sphmap dfg -o dfg.exr --size 64` as written: a 64×64 float EXR with the table in R and G
// (float: 1e-6); PNG holds the values linearly in 8 bits (half a code, 0.5/255); bad options
// are usage errors (exit 2).
TEST(DfgCli, SpellingWorksAsWritten) {
    const std::string dir = test::scratch("dfg_cli");
    const auto r = test::sphmap("dfg -o " + dir + "/dfg.exr --size 64");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    auto back = readImage(dir + "/dfg.exr");
    ASSERT_TRUE(back.ok()) << back.message();
    ASSERT_EQ(back->image.width, 64);
    ASSERT_EQ(back->image.height, 64);
    for (const auto& [x, y] : std::vector<std::pair<int, int>>{{0, 0}, {63, 63}, {10, 40}, {63, 0}, {0, 63}}) {
        const glm::dvec2 v = dfgIntegral((x + 0.5) / 64, 1 - (y + 0.5) / 64);
        EXPECT_NEAR(back->image.at(x, y)[0], v.x, 1e-6);
        EXPECT_NEAR(back->image.at(x, y)[1], v.y, 1e-6);
    }
    const auto png = test::sphmap("dfg -o " + dir + "/dfg.png --size 16 -q");
    ASSERT_EQ(png.exitCode, 0) << png.output;
    ReadOptions linear;
    linear.colorSpace = "linear";
    auto p = readImage(dir + "/dfg.png", linear);
    ASSERT_TRUE(p.ok()) << p.message();
    const glm::dvec2 v = dfgIntegral(5.5 / 16, 1 - 9.5 / 16);
    EXPECT_NEAR(p->image.at(5, 9)[0], v.x, 0.5 / 255 + 1e-6);
    EXPECT_NEAR(p->image.at(5, 9)[1], v.y, 0.5 / 255 + 1e-6);
    const auto ms = test::sphmap("dfg -o " + dir + "/ms.exr --size 8 --multiscatter -q");
    ASSERT_EQ(ms.exitCode, 0) << ms.output;
    for (const auto& [args, word] : std::vector<std::pair<std::string, std::string>>{
             {"-o " + dir + "/a.exr --size 0", "--size"},
             {"-o " + dir + "/a.exr --size 2000", "--size"},
             {"-o " + dir + "/a.xyz", "-o"},
             {"-o " + dir + "/a.png --half", "--half"},
             {"--size 8", "output"},
             {"-o " + dir + "/a.exr --roughness 2", "roughness"}}) {
        const auto b = test::sphmap("dfg " + args);
        EXPECT_EQ(b.exitCode, 2) << args << ": " << b.output;
        EXPECT_NE(b.output.find(word), std::string::npos) << args << ": " << b.output;
    }
    // An output that is a folder: refused with the file named (exit 1), nothing left beside it.
    const std::string folder = test::scratch("dfg_cli_folder");
    std::filesystem::create_directory(folder + "/t.exr");
    const auto f = test::sphmap("dfg -o " + folder + "/t.exr --size 4 -q");
    EXPECT_EQ(f.exitCode, 1) << f.output;
    EXPECT_NE(f.output.find("t.exr"), std::string::npos) << f.output;
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(folder), std::filesystem::directory_iterator()), 1);
    EXPECT_TRUE(std::filesystem::is_empty(folder + "/t.exr"));
    const auto help = test::sphmap("dfg --help");
    EXPECT_EQ(help.exitCode, 0);
    EXPECT_NE(help.output.find("Examples:"), std::string::npos);
}
