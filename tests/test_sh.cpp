// Spherical harmonics against closed forms: the basis (Ramamoorthi–Hanrahan's table,
// orthonormality), the clamped-cosine bands, a spherical Gaussian's coefficients (Funk–Hecke),
// the projection of rendered maps in several layouts, order-2 irradiance of an analytic
// environment, rotation, conventions, windows, and the sphmap sh command against sphmap blur
// --irradiance.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>

#include "sphmap/analytic.h"
#include "sphmap/io.h"
#include "sphmap/metrics.h"
#include "sphmap/sh.h"
#include "test_support.h"

using namespace sphmap;

namespace {

constexpr double kPi = std::numbers::pi;

std::unique_ptr<Projection> proj(Layout layout, int w, int h) {
    auto p = makeProjection(layout, w, h);
    EXPECT_TRUE(p.ok()) << p.message();
    return std::move(*p);
}

/// Legendre polynomial P_l(t) by the three-term recurrence.
double legendre(int l, double t) {
    double p0 = 1, p1 = t;
    if (l == 0) return 1;
    for (int k = 2; k <= l; ++k) {
        const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    return p1;
}

/// ∫ f over [a, b] by composite Simpson with n (even) intervals.
template <class F>
double simpson(F f, double a, double b, int n) {
    const double h = (b - a) / n;
    double s = f(a) + f(b);
    for (int i = 1; i < n; ++i) s += f(a + i * h) * (i % 2 ? 4.0 : 2.0);
    return s * h / 3.0;
}

/// The relative L2 error over the sphere of coefficients `a` against `b`, per channel, worst
/// channel: by Parseval (orthonormal basis) ‖a − b‖/‖b‖ is the relative RMS of the functions.
double relativeL2(const ShCoefficients& a, const ShCoefficients& b) {
    double worst = 0;
    for (int c = 0; c < 3; ++c) {
        double d = 0, n = 0;
        for (size_t i = 0; i < b.c.size(); ++i) {
            d += (a.c[i][c] - b.c[i][c]) * (a.c[i][c] - b.c[i][c]);
            n += b.c[i][c] * b.c[i][c];
        }
        worst = std::max(worst, std::sqrt(d / n));
    }
    return worst;
}

Vec3 randomDir(std::mt19937& rng) {
    std::normal_distribution<double> n;
    return glm::normalize(Vec3(n(rng), n(rng), n(rng)));
}

bool writeExr(const std::string& path, const Image& img, Layout layout) {
    WriteOptions wo;
    wo.layout = layout;
    const Status s = writeImage(path, img, wo);
    EXPECT_TRUE(s.ok()) << s.message();
    return s.ok();
}

} // namespace

// Bands 0–2 are Ramamoorthi and Hanrahan's table (and three.js's SphericalHarmonics3), with the
// constants written exactly; the recurrence must reproduce them to rounding (1e-12).
TEST(ShBasis, MatchesRamamoorthiHanrahanTable) {
    std::mt19937 rng(7);
    for (int k = 0; k < 100; ++k) {
        const Vec3 d = randomDir(rng);
        double y[64];
        shBasis(3, d * 3.0, y);  // any length: normalised
        const double x = d.x, yy = d.y, z = d.z;
        const double expected[9] = {0.5 * std::sqrt(1 / kPi),
                                    std::sqrt(3 / (4 * kPi)) * yy,
                                    std::sqrt(3 / (4 * kPi)) * z,
                                    std::sqrt(3 / (4 * kPi)) * x,
                                    0.5 * std::sqrt(15 / kPi) * x * yy,
                                    0.5 * std::sqrt(15 / kPi) * yy * z,
                                    0.25 * std::sqrt(5 / kPi) * (3 * z * z - 1),
                                    0.5 * std::sqrt(15 / kPi) * x * z,
                                    0.25 * std::sqrt(15 / kPi) * (x * x - yy * yy)};
        for (int i = 0; i < 9; ++i) EXPECT_NEAR(y[i], expected[i], 1e-12) << "coefficient " << i;
    }
    // The 6-digit constants three.js prints (0.282095, 0.488603, 1.092548, 0.315392, 0.546274).
    double y[64];
    shBasis(3, Vec3(0, 0, 1), y);
    EXPECT_NEAR(y[0], 0.282095, 1e-6);
    EXPECT_NEAR(y[2], 0.488603, 1e-6);
    EXPECT_NEAR(y[6], 0.315392 * 2, 1e-6);
}

// ∫ Y_i Y_j dω = δ_ij for all 8 bands: Gauss–Legendre in z (16 nodes, exact to degree 31) times
// 32 equal steps in φ (exact for trigonometric degree < 32) integrates the degree-14 products
// exactly, so the bound is rounding (1e-12).
TEST(ShBasis, OrthonormalUpToEightBands) {
    const int bands = kMaxShBands, n = bands * bands, nz = 16, nphi = 32;
    std::vector<double> gram(size_t(n) * n, 0.0);
    // Gauss–Legendre nodes on [−1, 1] by Newton on P_16.
    std::vector<double> zs, ws;
    for (int i = 0; i < nz; ++i) {
        double t = std::cos(kPi * (i + 0.75) / (nz + 0.5)), dp = 1;
        for (int it = 0; it < 100; ++it) {
            const double p = legendre(nz, t), q = legendre(nz - 1, t);
            dp = nz * (t * p - q) / (t * t - 1);
            t -= p / dp;
        }
        zs.push_back(t);
        ws.push_back(2 / ((1 - t * t) * dp * dp));
    }
    double y[64];
    for (int i = 0; i < nz; ++i)
        for (int j = 0; j < nphi; ++j) {
            const double phi = 2 * kPi * j / nphi, s = std::sqrt(1 - zs[i] * zs[i]);
            shBasis(bands, Vec3(s * std::cos(phi), s * std::sin(phi), zs[i]), y);
            const double w = ws[i] * 2 * kPi / nphi;
            for (int a = 0; a < n; ++a)
                for (int b = 0; b < n; ++b) gram[size_t(a) * n + b] += w * y[a] * y[b];
        }
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) EXPECT_NEAR(gram[size_t(a) * n + b], a == b ? 1.0 : 0.0, 1e-12) << a << "," << b;
}

// Â_l = 2π ∫₀¹ t·P_l(t) dt: Simpson with 20000 intervals on a polynomial of degree ≤ 8 errs by
// h⁴·max|f⁗|/180 < 1e-14; the rest is rounding.
TEST(ShClosedForm, ClampedCosineBands) {
    EXPECT_NEAR(clampedCosineBand(0), kPi, 1e-15);
    EXPECT_NEAR(clampedCosineBand(1), 2 * kPi / 3, 1e-15);
    EXPECT_NEAR(clampedCosineBand(2), kPi / 4, 1e-15);
    EXPECT_NEAR(clampedCosineBand(4), -kPi / 24, 1e-15);
    for (int l = 0; l < kMaxShBands; ++l)
        EXPECT_NEAR(clampedCosineBand(l), 2 * kPi * simpson([l](double t) { return t * legendre(l, t); }, 0, 1, 20000), 1e-12)
            << "l = " << l;
}

// g_l(λ) = 2π ∫ e^{λ(t−1)} P_l(t) dt by Simpson on cells that shrink toward t = 1 (the lobe's
// width is 1/λ): 1e-10 of g_0 covers that quadrature; the closed form switches from the series
// to the finite sum at λ = 30, so both sides of it are checked.
TEST(ShClosedForm, SphericalGaussianBandsAgainstQuadrature) {
    for (double lambda : {0.01, 0.5, 5.0, 29.5, 30.5, 200.0, 2000.0}) {
        for (int l = 0; l < kMaxShBands; ++l) {
            const auto f = [&](double t) { return std::exp(lambda * (t - 1)) * legendre(l, t); };
            // Cells of width 0.25/λ next to t = 1, doubling away from it, down to −1.
            double sum = 0, hi = 1, width = 0.25 / std::max(lambda, 1.0);
            while (hi > -1) {
                const double lo = std::max(-1.0, hi - width);
                sum += simpson(f, lo, hi, 2000);
                hi = lo;
                width *= 2;
            }
            const double expected = 2 * kPi * sum;
            EXPECT_NEAR(sphericalGaussianBand(lambda, l), expected, 1e-10 * sphericalGaussianBand(lambda, 0))
                << "lambda " << lambda << " l " << l;
        }
    }
}

// The projection of maps rendered from an analytic environment (texel averages) against the
// closed form, 8 bands, in four layouts. Using the texel centre's Y for a texel average of L
// errs by about (h²/12)·l(l+1) of a band's coefficients (h the texel's angular size: the
// covariance of L and Y over a texel, integrated by parts); the bound is that estimate with
// l = 7 and h² the solid-angle-weighted mean of the squared longer side of the map's texels
// (which counts the sphere map's long rim texels; for the cube strip, whose neighbouring image
// texels across a face edge are not neighbours on the sphere, the face centre's 2/n), times 2
// (an estimate, not a bound: the sphere map measures 1.1× it).
TEST(ShProjection, ClosedFormInEveryLayout) {
    AnalyticEnvironment env = AnalyticEnvironment::random(99, 5, 3, 60);
    const ShCoefficients exact = shOfAnalytic(env, kMaxShBands);
    struct Case {
        const char* name;
        Layout layout;
        int w, h;
    };
    const std::vector<Case> cases = {{"latlong 512x256", Layout::LatLong, 512, 256},
                                     {"cube 128", Layout::CubeStrip, 128, 768},
                                     {"sphere 512", Layout::Sphere, 512, 512},
                                     {"angular 512", Layout::Angular, 512, 512}};
    for (const auto& c : cases) {
        const auto p = proj(c.layout, c.w, c.h);
        const Image img = renderAnalytic(env, *p, 2);
        auto sh = projectSH(img, *p, kMaxShBands);
        ASSERT_TRUE(sh.ok()) << sh.message();
        double h2 = 0, omega = 0;
        for (int y = 0; y < c.h; ++y)
            for (int x = 0; x < c.w; ++x) {
                const double o = p->texelSolidAngle(x, y);
                if (!(o > 0)) continue;
                const Vec2 e = texelAngularExtent(*p, x, y, 1);
                const double side = c.layout == Layout::CubeStrip ? 2.0 / c.w : std::max(e.x, e.y);
                h2 += o * side * side;
                omega += o;
            }
        const double err = relativeL2(*sh, exact), bound = 2 * h2 / omega / 12 * 56;
        std::printf("[ sh ] projection, %s, 8 bands: relative L2 error %.2e (bound %.2e)\n", c.name, err, bound);
        EXPECT_LT(err, bound) << c.name;
    }
}

// The check: order 2 (9 coefficients) irradiance of an analytic environment within 1e-4
// relative (L2 over the sphere) of the closed form Â_l·g_l(λ)·Y_lm(p). The discretisation
// estimate above for l ≤ 2 on a 1024×512 latlong is (π/512)²/12·6 = 1.9e-5, and the irradiance
// weights the bands by Â_l, so 1e-4 has a 5× margin. On a 256² cube the same estimate is 1.2e-5.
TEST(ShIrradiance, OrderTwoWithinOneInTenThousandOfClosedForm) {
    AnalyticEnvironment env = AnalyticEnvironment::random(2024, 6, 5, 200);
    const ShCoefficients exact = irradianceSH(shOfAnalytic(env, 3));
    for (const auto& [name, layout, w, h] : std::vector<std::tuple<const char*, Layout, int, int>>{
             {"latlong 1024x512", Layout::LatLong, 1024, 512}, {"cube 256", Layout::CubeStrip, 256, 1536}}) {
        const auto p = proj(layout, w, h);
        const Image img = renderAnalytic(env, *p, 2);
        auto sh = projectSH(img, *p, 3);
        ASSERT_TRUE(sh.ok());
        const ShCoefficients e = irradianceSH(*sh);
        const double err = relativeL2(e, exact);
        std::printf("[ sh ] order-2 irradiance, %s: relative L2 error %.2e against the closed form\n", name, err);
        EXPECT_LT(err, 1e-4) << name;
        // And pointwise: the irradiance at 200 normals, relative to the largest.
        std::mt19937 rng(3);
        double maxE = 0, maxD = 0;
        for (int k = 0; k < 200; ++k) {
            const Vec3 n = randomDir(rng);
            const glm::dvec3 a = e.eval(n), b = exact.eval(n);
            maxE = std::max(maxE, std::max({b.x, b.y, b.z}));
            maxD = std::max(maxD, std::max({std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)}));
        }
        EXPECT_LT(maxD / maxE, 1e-4) << name;
    }
}

// --rotate semantics: what the map shows in d counts at R·d, so projecting with R equals the
// closed form of the environment with every lobe axis turned by R. Same discretisation bound as
// ClosedFormInEveryLayout for 3 bands on a 512×256 latlong: (π/256)²/12·6 = 7.5e-5.
TEST(ShProjection, RotationTurnsTheEnvironment) {
    AnalyticEnvironment env = AnalyticEnvironment::random(5, 4, 3, 40);
    const Mat3 r = rotationFromYawPitchRoll(90, 30, -20);
    AnalyticEnvironment turned = env;
    for (auto& g : turned.lobes) g.axis = r * g.axis;
    const auto p = proj(Layout::LatLong, 512, 256);
    const Image img = renderAnalytic(env, *p, 2);
    auto sh = projectSH(img, *p, 3, r);
    ASSERT_TRUE(sh.ok());
    EXPECT_LT(relativeL2(*sh, shOfAnalytic(turned, 3)), 7.5e-5);
    // Unturned it is the wrong answer by far (the test can fail).
    auto plain = projectSH(img, *p, 3);
    EXPECT_GT(relativeL2(*plain, shOfAnalytic(turned, 3)), 0.05);
}

// docs/engine.md's three.js frame: three.js shows an equirectangular texture at direction d'
// from u = atan2(d'.z, d'.x)/2π + 0.5, v = asin(d'.y)/π + 0.5 (v = 1 the image's top row; its
// shader chunk equirectUv), so `--rotate 90,0,0` gives the coefficients of what three.js shows.
// The reference sums three.js's view of the same latlong over a 512×256 grid of directions with
// exact solid angles (a midpoint rule on a smooth environment: ~1e-5); the projection's own
// discretisation on the 256×128 input is (π/128)²/12·6 = 3e-4; bound 1e-3.
TEST(ShConventions, ThreeJsEquirectangularFrameIsYaw90) {
    AnalyticEnvironment env = AnalyticEnvironment::random(21, 4, 3, 30);
    const auto p = proj(Layout::LatLong, 256, 128);
    const Image img = renderAnalytic(env, *p, 2);
    const auto grid = proj(Layout::LatLong, 512, 256);
    ShCoefficients three;
    three.bands = 3;
    three.c.assign(9, glm::dvec3(0.0));
    double y[64];
    for (int j = 0; j < 256; ++j)
        for (int i = 0; i < 512; ++i) {
            const Vec3 d = *grid->pixelToDir({i + 0.5, j + 0.5});  // a direction in three.js's world
            const double u = std::atan2(d.z, d.x) / (2 * kPi) + 0.5, v = std::asin(d.y) / kPi + 0.5;
            const Vec3 shown = *p->pixelToDir({u * 256, (1 - v) * 128});  // the latlong's texel there
            shBasis(3, d, y);
            for (int k = 0; k < 9; ++k) three.c[k] += env.eval(shown) * (y[k] * grid->texelSolidAngle(i, j));
        }
    auto rotated = projectSH(img, *p, 3, rotationFromYawPitchRoll(90, 0, 0));
    auto plain = projectSH(img, *p, 3);
    ASSERT_TRUE(rotated.ok() && plain.ok());
    const double e = relativeL2(*rotated, three);
    std::printf("[ sh ] --rotate 90,0,0 against three.js's equirectangular view: relative L2 %.2e\n", e);
    EXPECT_LT(e, 1e-3);
    EXPECT_GT(relativeL2(*plain, three), 0.05);
}

// Filament's convention negates odd m (Condon–Shortley) and divides irradiance by π; the
// values must reconstruct E/π with Filament's signed basis. Exact arithmetic: 1e-12.
TEST(ShConventions, FilamentSignsAndScale) {
    AnalyticEnvironment env = AnalyticEnvironment::random(11, 3, 2, 20);
    const ShCoefficients e = irradianceSH(shOfAnalytic(env, 3));
    const ShCoefficients f = toConvention(e, ShConvention::Filament, true);
    const ShCoefficients t = toConvention(e, ShConvention::ThreeJs, true);
    const Vec3 n = glm::normalize(Vec3(0.3, -0.5, 0.8));
    // Filament's basis for l ≤ 2 (cmgen's CubemapSH: the Condon–Shortley phase on odd m).
    const double x = n.x, y = n.y, z = n.z;
    const double fb[9] = {0.5 * std::sqrt(1 / kPi),          -std::sqrt(3 / (4 * kPi)) * y,   std::sqrt(3 / (4 * kPi)) * z,
                          -std::sqrt(3 / (4 * kPi)) * x,     0.5 * std::sqrt(15 / kPi) * x * y, -0.5 * std::sqrt(15 / kPi) * y * z,
                          0.25 * std::sqrt(5 / kPi) * (3 * z * z - 1), -0.5 * std::sqrt(15 / kPi) * x * z,
                          0.25 * std::sqrt(15 / kPi) * (x * x - y * y)};
    glm::dvec3 filamentValue(0.0);
    for (int i = 0; i < 9; ++i) filamentValue += f.c[i] * fb[i];
    const glm::dvec3 expected = e.eval(n) / kPi;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(filamentValue[c], expected[c], 1e-12);
    for (int i = 0; i < 9; ++i) EXPECT_EQ(t.c[i], e.c[i]);
    // cmgen --sh-shader: the bare polynomials reconstruct E/π.
    const ShCoefficients pre = toConvention(e, ShConvention::FilamentShader, true);
    ASSERT_EQ(pre.c.size(), 9u);
    const double poly[9] = {1, y, z, x, x * y, y * z, 3 * z * z - 1, x * z, x * x - y * y};
    glm::dvec3 preValue(0.0);
    for (int i = 0; i < 9; ++i) preValue += pre.c[i] * poly[i];
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(preValue[c], expected[c], 1e-12);
}

// Windows: band 0 is kept (flux), Hanning and Lanczos σ factors as written in sh.h (to rounding,
// 1e-15), and on a sun they raise the reconstruction's most negative value (less ringing).
TEST(ShWindows, WeightsAndRingingOfASun) {
    EXPECT_DOUBLE_EQ(shWindowWeight(ShWindow::Hanning, 0, 3), 1.0);
    EXPECT_NEAR(shWindowWeight(ShWindow::Hanning, 1, 3), 0.75, 1e-15);
    EXPECT_NEAR(shWindowWeight(ShWindow::Lanczos, 1, 3), std::sin(kPi / 3) / (kPi / 3), 1e-15);
    EXPECT_DOUBLE_EQ(shWindowWeight(ShWindow::Lanczos, 3, 3), 0.0);
    AnalyticEnvironment sun;
    sun.constant = glm::dvec3(0.02);
    sun.lobes.push_back({glm::normalize(Vec3(0.2, 0.8, 0.3)), 20000.0, glm::dvec3(1e4)});
    const ShCoefficients r = shOfAnalytic(sun, 6);
    const auto p = proj(Layout::LatLong, 128, 64);
    const auto minimum = [&](const ShCoefficients& s) {
        const Image m = renderSH(s, *p);
        return *std::min_element(m.pixels.begin(), m.pixels.end());
    };
    const float plain = minimum(r), hann = minimum(applyWindow(r, ShWindow::Hanning, 6)),
                lanczos = minimum(applyWindow(r, ShWindow::Lanczos, 6));
    std::printf("[ sh ] 6-band radiance of a sun: minimum %.3g, Hanning %.3g, Lanczos %.3g\n", plain, hann, lanczos);
    EXPECT_LT(plain, 0.0f);
    EXPECT_GT(hann, plain);
    EXPECT_GT(lanczos, plain);
    EXPECT_DOUBLE_EQ(applyWindow(r, ShWindow::Hanning, 6).c[0].x, r.c[0].x);
}

// Texels that are NaN or Inf (an image a library user passes unrepaired) are left out of the
// projection: the coefficients are finite and equal those of the same image with the texels set
// to 0 (the same sums in the same order: exact), and the reconstruction is finite.
TEST(ShProjection, NonFiniteTexelsAreLeftOut) {
    const auto p = proj(Layout::LatLong, 64, 32);
    Image bad(64, 32, 3, 0.5f), zeroed(64, 32, 3, 0.5f);
    for (int y = 4; y < 8; ++y)
        for (int x = 10; x < 20; ++x) {
            bad.at(x, y)[x % 3] = (x % 2) ? std::numeric_limits<float>::quiet_NaN() : -std::numeric_limits<float>::infinity();
            for (int c = 0; c < 3; ++c) zeroed.at(x, y)[c] = 0.0f;
        }
    auto a = projectSH(bad, *p, 4), b = projectSH(zeroed, *p, 4);
    ASSERT_TRUE(a.ok() && b.ok());
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 3; ++c) {
            ASSERT_TRUE(std::isfinite(a->c[i][c])) << i;
            EXPECT_EQ(a->c[i][c], b->c[i][c]) << "coefficient " << i << " channel " << c;
        }
    const Image m = renderSH(*a, *p);
    for (float v : m.pixels) ASSERT_TRUE(std::isfinite(v));
}

// The spellings of the issue through the CLI: coefficients printed as text and JSON, with and
// without --irradiance, equal to the library's (JSON keeps 17 digits: 1e-12 relative); the
// reconstruction written at the size asked, equal to renderSH (float: 1e-6 relative).
TEST(ShCli, SpellingsWorkAsWritten) {
    const std::string dir = test::scratch("sh_cli");
    AnalyticEnvironment env = AnalyticEnvironment::random(8, 4, 3, 50);
    const auto p = proj(Layout::LatLong, 256, 128);
    const Image img = renderAnalytic(env, *p, 2);
    const std::string in = dir + "/env.exr";
    ASSERT_TRUE(writeExr(in, img, Layout::LatLong));
    auto lib = projectSH(img, *p, 3);
    ASSERT_TRUE(lib.ok());

    for (bool irradiance : {false, true}) {
        const auto r = test::sphmap("sh " + in + " --bands 3" + (irradiance ? " --irradiance" : "") + " --json -q");
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const auto j = nlohmann::json::parse(r.output);
        ASSERT_EQ(j["coefficients"].size(), 9u);
        EXPECT_EQ(j["quantity"], irradiance ? "irradiance" : "radiance");
        const ShCoefficients want = irradiance ? irradianceSH(*lib) : *lib;
        for (int i = 0; i < 9; ++i)
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(j["coefficients"][i][c].get<double>(), want.c[i][c], 1e-12 * std::abs(want.c[0][c]));
    }
    const auto t = test::sphmap("sh " + in + " --bands 3 --irradiance -q");
    ASSERT_EQ(t.exitCode, 0) << t.output;
    EXPECT_NE(t.output.find("L00"), std::string::npos);
    EXPECT_NE(t.output.find("L22"), std::string::npos);
    const auto cpp = test::sphmap("sh " + in + " --bands 4 --format cpp -q");
    ASSERT_EQ(cpp.exitCode, 0) << cpp.output;
    EXPECT_NE(cpp.output.find("kSphericalHarmonics[16][3]"), std::string::npos);

    const std::string rec = dir + "/rec.exr";
    const auto w = test::sphmap("sh " + in + " --bands 3 --to latlong --size 256x128 -o " + rec);
    ASSERT_EQ(w.exitCode, 0) << w.output;
    auto back = readImage(rec);
    ASSERT_TRUE(back.ok()) << back.message();
    ASSERT_EQ(back->image.width, 256);
    ASSERT_EQ(back->image.height, 128);
    const Image expected = renderSH(*lib, *p);
    double maxAbs = 0, maxDiff = 0;
    for (size_t i = 0; i < expected.pixels.size(); ++i) {
        maxAbs = std::max(maxAbs, double(std::abs(expected.pixels[i])));
        maxDiff = std::max(maxDiff, double(std::abs(expected.pixels[i] - back->image.pixels[i])));
    }
    EXPECT_LT(maxDiff, 1e-6 * maxAbs);
}

// Bad options are usage errors (exit 2) naming the option; a missing input is exit 1.
TEST(ShCli, BadOptionsAreUsageErrors) {
    const std::string dir = test::scratch("sh_bad");
    const std::string in = dir + "/env.exr";
    ASSERT_TRUE(writeExr(in, Image(64, 32, 3, 1.0f), Layout::LatLong));
    for (const auto& [args, word] : std::vector<std::pair<std::string, std::string>>{
             {"--bands 0", "--bands"},
             {"--bands 9", "--bands"},
             {"--format xml", "--format"},
             {"--json --format cpp", "--json"},
             {"--convention unity", "--convention"},
             {"--convention filament-shader", "--irradiance"},
             {"--convention filament-shader --irradiance --bands 4", "--bands 3"},
             {"--window triangle", "--window"},
             {"--window-width 2", "--window-width"},
             {"--window hanning --window-width -1", "--window-width"},
             {"--window hanning --window-width 0", "--window-width"},
             {"--window lanczos --window-width nan", "--window-width"},
             {"--to latlong", "-o"},
             {"--rotate 1,2", "--rotate"},
             {"-o " + dir + "/r.exr --to hexagon", "--to"},
             {"-o " + dir + "/r.exr --to latlong --size 0", "--size"},
             {"--frobnicate", "frobnicate"}}) {
        const auto r = test::sphmap("sh " + in + " " + args);
        EXPECT_EQ(r.exitCode, 2) << args << ": " << r.output;
        EXPECT_NE(r.output.find(word), std::string::npos) << args << ": " << r.output;
    }
    EXPECT_EQ(test::sphmap("sh " + dir + "/missing.exr").exitCode, 1);
    // -o naming the input: a usage error, the input untouched (its size and time kept).
    const auto size = std::filesystem::file_size(in);
    const auto time = std::filesystem::last_write_time(in);
    for (const std::string& o : {in, dir + "/./env.exr"}) {
        const auto r = test::sphmap("sh " + in + " -q -o " + o);
        EXPECT_EQ(r.exitCode, 2) << o << ": " << r.output;
        EXPECT_NE(r.output.find("overwrite the input"), std::string::npos) << r.output;
    }
    EXPECT_EQ(std::filesystem::file_size(in), size);
    EXPECT_EQ(std::filesystem::last_write_time(in), time);
    const auto help = test::sphmap("sh --help");
    EXPECT_EQ(help.exitCode, 0);
    EXPECT_NE(help.output.find("Examples:"), std::string::npos);
}

namespace {
/// Relative RMSE between `sphmap sh --irradiance` and `sphmap blur --irradiance` of one input,
/// both written as 64×32 latlongs (E/π, the quantity blur writes).
double shAgainstBlur(const std::string& dir, const std::string& in, int bands) {
    const std::string a = dir + "/sh_irr.exr", b = dir + "/blur_irr.exr";
    const auto s = test::sphmap("sh " + in + " --bands " + std::to_string(bands) +
                                " --irradiance --to latlong --size 64x32 -q -o " + a);
    EXPECT_EQ(s.exitCode, 0) << s.output;
    const auto r = test::sphmap("blur " + in + " --irradiance --to latlong --size 64x32 -q -o " + b);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    auto ia = readImage(a), ib = readImage(b);
    EXPECT_TRUE(ia.ok() && ib.ok());
    if (!ia.ok() || !ib.ok()) return 1.0;
    const auto p = makeProjection(Layout::LatLong, 64, 32);
    return compareSameLayout(ia->image, ib->image, **p).all.relRmse;
}
} // namespace

// The comparison with the brute-force irradiance blur. A band-limited environment
// (degree ≤ 2 in the direction, so its irradiance is exactly 9 coefficients): within 1 % (what
// is left is the blur's own error, ≤ 1.3e-3 for its auto tier, docs/blur.md). A sun (σ 0.4°,
// not band-limited): the 9-coefficient irradiance of a point light differs from max(cos, 0) by
// the Legendre tail, whose relative RMS for this sky + sun is computed here in closed form; the
// measured error must be that figure within 15 % (the blur's error and the sun's finite width).
TEST(ShCli, IrradianceAgainstBruteForceBlur) {
    const std::string dir = test::scratch("sh_vs_blur");
    const auto p = proj(Layout::LatLong, 256, 128);
    // Band-limited: L(d) = 1 + 0.6·d·a + 0.5·(d·b)² (positive; degree 2).
    const Vec3 pa = glm::normalize(Vec3(0.3, 0.8, -0.2)), pb = glm::normalize(Vec3(-0.6, 0.1, 0.7));
    Image smooth(256, 128, 3);
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 256; ++x) {
            const Vec3 d = *p->pixelToDir({x + 0.5, y + 0.5});
            const double v = 1 + 0.6 * glm::dot(d, pa) + 0.5 * std::pow(glm::dot(d, pb), 2);
            float* o = smooth.at(x, y);
            o[0] = float(v);
            o[1] = float(0.8 * v);
            o[2] = float(0.5 + 0.3 * v);
        }
    ASSERT_TRUE(writeExr(dir + "/smooth.exr", smooth, Layout::LatLong));
    const double eSmooth = shAgainstBlur(dir, dir + "/smooth.exr", 3);
    std::printf("[ sh ] band-limited environment: sh --irradiance vs blur --irradiance, relative RMSE %.2e\n", eSmooth);
    EXPECT_LT(eSmooth, 0.01);

    // Sky 0.5 + a sun of sharpness 2e4 (σ = 0.4°) carrying flux Φ.
    AnalyticEnvironment sunny;
    sunny.constant = glm::dvec3(0.5);
    const Vec3 s = glm::normalize(Vec3(0.4, 0.7, 0.5));
    sunny.lobes.push_back({s, 20000.0, glm::dvec3(5000.0)});
    const auto big = proj(Layout::LatLong, 512, 256);
    ASSERT_TRUE(writeExr(dir + "/sunny.exr", renderAnalytic(sunny, *big, 2), Layout::LatLong));
    const double eSun = shAgainstBlur(dir, dir + "/sunny.exr", 3);
    // Prediction: E/π = 0.5 + (Φ/π)·max(t, 0) exactly vs 0.5 + (Φ/π)·q(t) from 3 bands,
    // q(t) = Σ_{l≤2} Â_l (2l+1)/4π P_l(t); t = n·s is uniform on [−1, 1] over the sphere.
    const double flux = sunny.flux().x - 4 * kPi * 0.5;
    const auto q = [](double t) {
        double v = 0;
        for (int l = 0; l < 3; ++l) v += clampedCosineBand(l) * (2 * l + 1) / (4 * kPi) * legendre(l, t);
        return v;
    };
    const double k = flux / kPi;
    const double num = 0.5 * simpson([&](double t) { return std::pow(k * (std::max(t, 0.0) - q(t)), 2); }, -1, 1, 20000);
    const double den = 0.5 * simpson([&](double t) { return std::pow(0.5 + k * std::max(t, 0.0), 2); }, -1, 1, 20000);
    const double predicted = std::sqrt(num / den);
    std::printf("[ sh ] sun (sigma 0.4 deg, %.0f %% of the flux): sh --irradiance (3 bands) vs blur --irradiance, "
                "relative RMSE %.3f (predicted truncation error %.3f)\n",
                100 * flux / sunny.flux().x, eSun, predicted);
    EXPECT_NEAR(eSun, predicted, 0.15 * predicted);
}
