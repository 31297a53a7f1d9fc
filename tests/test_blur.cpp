// blur against closed forms: vMF-blurred spherical Gaussians, flux, the white furnace, the
// shape of a blurred single texel across seams, masks, chains, and the sphmap blur command.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/wait.h>

#include "sphmap/analytic.h"
#include "sphmap/blur.h"
#include "sphmap/io.h"
#include "sphmap/metrics.h"

using namespace sphmap;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::unique_ptr<Projection> proj(Layout layout, int w, int h) {
    auto p = makeProjection(layout, w, h);
    EXPECT_TRUE(p.ok()) << p.message();
    return std::move(*p);
}

/// ∫ L dω per channel, with the projection's texel solid angles.
glm::dvec3 flux(const Image& img, const Projection& p) {
    glm::dvec3 f(0.0);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const double w = p.texelSolidAngle(x, y);
            for (int c = 0; c < 3; ++c) f[c] += w * img.at(x, y)[c];
        }
    return f;
}

bool longTests() {
    const char* v = std::getenv("SPHMAP_LONG_TESTS");
    return v && std::string(v) == "1";
}

struct MapCase {
    const char* name;
    Layout layout;
    int width, height;
};

/// Error of one method on one map at one σ, against the texel-averaged closed form.
double closedFormError(const Image& reference, const Projection& p, const Image& input, double sigmaDeg, BlurMethod method) {
    BlurOptions o;
    o.method = method;
    auto out = blur(input, p, *makeGaussianKernel(kappaFromSigmaDeg(sigmaDeg)), p, o);
    EXPECT_TRUE(out.ok()) << out.message();
    if (!out.ok()) return 1.0;
    return compareSameLayout(*out, reference, p).all.relRmse;
}

} // namespace

// The closed-form test: environments of spherical Gaussians and a constant, blurred
// with a vMF, against the exact convolution averaged over each texel. A different seed from the
// benchmark that filled the tier table, so the table is not tested on its own data.
TEST(BlurClosedForm, AutoAndExactOnSphereMapAndLatLong) {
    const std::vector<MapCase> maps = {{"sphere 1024²", Layout::Sphere, 1024, 1024}, {"latlong 2048×1024", Layout::LatLong, 2048, 1024}};
    const std::vector<double> sigmas = longTests() ? std::vector<double>{2, 4, 8, 16, 32, 60} : std::vector<double>{2, 8, 60};
    const AnalyticEnvironment env = AnalyticEnvironment::random(1234);
    for (const auto& m : maps) {
        const auto p = proj(m.layout, m.width, m.height);
        const Image input = renderAnalytic(env, *p, 3);
        for (double s : sigmas) {
            SCOPED_TRACE(std::string(m.name) + " sigma " + std::to_string(s));
            const Image reference = renderAnalytic(env, *p, 3, kappaFromSigmaDeg(s));
            const double eAuto = closedFormError(reference, *p, input, s, BlurMethod::Auto);
            // exact at σ = 2° on these sizes takes seconds (a 1080×540 working map): long runs
            // only. The lecture's blur (cv::GaussianBlur) costs seconds at σ = 60° (±4σ taps).
            const bool runExact = s > 2 || longTests();
            const double eExact = runExact ? closedFormError(reference, *p, input, s, BlurMethod::Exact) : 0.0;
            const double eImage = s <= 16 || longTests() ? closedFormError(reference, *p, input, s, BlurMethod::Image) : 1.0;
            std::printf("[ closed form ] %-18s σ=%4.0f°  auto %.3e  exact %s  image (lecture) %s\n", m.name, s, eAuto,
                        runExact ? std::to_string(eExact).c_str() : "(long runs)",
                        eImage < 1.0 ? std::to_string(eImage).c_str() : "(long runs)");
            std::fflush(stdout);
            EXPECT_LT(eAuto, 0.005);   // the target for auto: 0.5 %
            EXPECT_LT(eExact, 0.002);  // and for exact: 0.2 %
            EXPECT_LT(eAuto, eImage);  // the default beats the lecture's blur
        }
    }
}

TEST(BlurEnergy, FluxIsPreservedByEveryMethod) {
    // Flux of the output against flux of the input, 1e-4 (the bound). The image method
    // is the lecture's approximation and is not energy-conserving (its error is printed).
    const AnalyticEnvironment env = AnalyticEnvironment::random(99);
    const std::vector<MapCase> maps = {{"sphere", Layout::Sphere, 384, 384}, {"latlong", Layout::LatLong, 512, 256},
                                       {"cube", Layout::CubeStrip, 96, 576}};
    for (const auto& m : maps) {
        const auto p = proj(m.layout, m.width, m.height);
        const Image input = renderAnalytic(env, *p, 2);
        const glm::dvec3 f0 = flux(input, *p);
        for (double s : {2.0, 8.0, 32.0, 60.0}) {
            for (BlurMethod method : {BlurMethod::Auto, BlurMethod::Fast, BlurMethod::Exact, BlurMethod::Image}) {
                SCOPED_TRACE(std::string(m.name) + " sigma " + std::to_string(s) + " " + std::string(blurMethodName(method)));
                BlurOptions o;
                o.method = method;
                auto out = blur(input, *p, *makeGaussianKernel(kappaFromSigmaDeg(s)), *p, o);
                ASSERT_TRUE(out.ok()) << out.message();
                const glm::dvec3 f1 = flux(*out, *p);
                const double err = std::abs(f1.x - f0.x) / f0.x;
                if (method == BlurMethod::Image) {
                    std::printf("[ flux ] %-8s σ=%4.0f° image (lecture) flux error %.2e\n", m.name, s, err);
                    continue;
                }
                EXPECT_LT(err, 1e-4);
            }
        }
    }
}

TEST(BlurEnergy, WhiteFurnaceEveryLayoutEveryKernel) {
    // A constant map stays constant: the weights are normalised per output texel, so only
    // float rounding (1e-6) and the final bicubic (which reproduces constants) remain.
    std::vector<std::unique_ptr<Kernel>> kernels;
    kernels.push_back(makeGaussianKernel(kappaFromSigmaDeg(5)));
    kernels.push_back(makePhongKernel(30));
    kernels.push_back(makeBlinnKernel(200));
    kernels.push_back(makeGgxKernel(0.4));
    kernels.push_back(makeCosineKernel());
    const std::vector<MapCase> maps = {{"sphere", Layout::Sphere, 128, 128}, {"latlong", Layout::LatLong, 256, 128},
                                       {"cube", Layout::CubeStrip, 48, 288}, {"angular", Layout::Angular, 128, 128},
                                       {"cross-h", Layout::CrossH, 192, 144}};
    for (const auto& m : maps) {
        const auto p = proj(m.layout, m.width, m.height);
        Image input(m.width, m.height, 3, 0.0f);
        for (int y = 0; y < m.height; ++y)
            for (int x = 0; x < m.width; ++x)
                if (p->texelSolidAngle(x, y) > 0)
                    for (int c = 0; c < 3; ++c) input.at(x, y)[c] = 0.75f;
        for (const auto& k : kernels) {
            SCOPED_TRACE(std::string(m.name) + " " + k->name());
            auto out = blur(input, *p, *k, *p);
            ASSERT_TRUE(out.ok()) << out.message();
            double worst = 0;
            for (int y = 0; y < m.height; ++y)
                for (int x = 0; x < m.width; ++x)
                    if (p->texelSolidAngle(x, y) > 0)
                        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(out->at(x, y)[c] - 0.75));
            EXPECT_LT(worst, 0.75 * 1e-5);
        }
    }
}

TEST(BlurShape, SingleBrightTexelSpreadsIntoTheKernel) {
    // One bright texel (flux 1) at a hard place of each layout: across the latlong seam and next
    // to its pole, on a cube edge and corner, at the sphere map's rim. The blurred map must be
    // the normalised kernel k(d·p)/E around the texel's direction p, within the tolerance below.
    struct Spot {
        const char* name;
        Layout layout;
        int w, h;
        Vec3 dir;
    };
    const Vec3 seam = safeNormalize(Vec3(-0.01, 0.3, -1.0));  // u ≈ 0 / 1: the latlong seam
    const Vec3 nearPole = safeNormalize(Vec3(0.2, 1.0, 0.1));
    const Vec3 cubeEdge = safeNormalize(Vec3(1.0, 0.02, 1.0));
    const Vec3 cubeCorner = safeNormalize(Vec3(1.0, 1.0, -1.0));
    const Vec3 rim = safeNormalize(Vec3(0.3, 0.1, -1.0));  // 162° from +z
    const std::vector<Spot> allSpots = {{"latlong seam", Layout::LatLong, 512, 256, seam},
                                     {"latlong pole", Layout::LatLong, 512, 256, nearPole},
                                     {"cube edge", Layout::CubeStrip, 96, 576, cubeEdge},
                                     {"cube corner", Layout::CubeStrip, 96, 576, cubeCorner},
                                     {"sphere centre", Layout::Sphere, 512, 512, Vec3(0.1, -0.2, 1.0)}};
    std::vector<Spot> spots = allSpots;
    spots.push_back({"sphere rim", Layout::Sphere, 512, 512, rim});
    for (const auto& s : spots) {
        const auto p = proj(s.layout, s.w, s.h);
        const auto px = p->dirToPixel(s.dir);
        ASSERT_TRUE(px.has_value());
        const int tx = std::clamp(int(px->x), 0, s.w - 1), ty = std::clamp(int(px->y), 0, s.h - 1);
        const double omega = p->texelSolidAngle(tx, ty);
        ASSERT_GT(omega, 0);
        Image input(s.w, s.h, 3, 0.0f);
        for (int c = 0; c < 3; ++c) input.at(tx, ty)[c] = float(1.0 / omega);
        // The texel's footprint (8×8 sub-sample directions): at the sphere map's rim one texel
        // is a streak several degrees long, and the blurred spot is the kernel over that streak.
        std::vector<Vec3> footprint;
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i)
                if (auto q = p->pixelToDir(Vec2(tx + (i + 0.5) / 8, ty + (j + 0.5) / 8))) footprint.push_back(*q);
        ASSERT_FALSE(footprint.empty());
        for (double sigmaDeg : {6.0, 15.0}) {
            SCOPED_TRACE(std::string(s.name) + " sigma " + std::to_string(sigmaDeg));
            const auto k = makeGaussianKernel(kappaFromSigmaDeg(sigmaDeg));
            BlurOptions o;
            o.method = BlurMethod::Exact;
            BlurStats st;
            auto out = blur(input, *p, *k, *p, o, &st);
            ASSERT_TRUE(out.ok()) << out.message();
            const double peak = 1.0 / k->energy();
            // The splat reduction keeps the spot's centroid, so no half-texel shift remains;
            // what does is the tent's and the bicubic's shape (≤ 0.7 % of the peak measured
            // away from the rim) and, at the sphere map's rim, streak texels 4.5° long whose
            // mean the 8×8 footprint below only approximates (3.2 % measured). Bound: 5 %.
            const double tolerance = 0.05 * peak;
            double worst = 0, total = 0;
            for (int y = 0; y < s.h; ++y)
                for (int x = 0; x < s.w; ++x) {
                    const double w = p->texelSolidAngle(x, y);
                    if (w <= 0) continue;
                    total += w * out->at(x, y)[0];
                    // Slivers of the sphere map's rim (under half a texel on the disc) hold the
                    // mean over a few directions spread across tens of degrees (dθ/dρ → ∞ at
                    // the rim): their mean is not well defined by 8×8 sub-samples; skipped.
                    if (s.layout == Layout::Sphere && w < 0.5 * 16.0 / (double(s.w) * s.w)) continue;
                    // The output texel holds the mean over its own footprint too: where it is
                    // longer than σ/4 (the sphere map's rim: 10° streaks at 175°), average the
                    // expected profile over 8×8 sub-samples of it.
                    const Vec3 c00 = p->pixelToDirExtended(Vec2(x, y)), c11 = p->pixelToDirExtended(Vec2(x + 1, y + 1));
                    const Vec3 c10 = p->pixelToDirExtended(Vec2(x + 1, y)), c01 = p->pixelToDirExtended(Vec2(x, y + 1));
                    const double extent = std::max(glm::length(c11 - c00), glm::length(c10 - c01));
                    const int n = extent > 0.25 * k->coreSigma() ? 8 : 1;
                    double expected = 0, wSum = 0;
                    for (int j = 0; j < n; ++j)
                        for (int i = 0; i < n; ++i) {
                            const auto d = n == 1 ? std::optional<Vec3>(p->pixelToDirExtended(Vec2(x + 0.5, y + 0.5)))
                                                  : p->pixelToDir(Vec2(x + (i + 0.5) / n, y + (j + 0.5) / n));
                            if (!d) continue;
                            for (const Vec3& q : footprint) expected += k->value(glm::dot(*d, q));
                            wSum += double(footprint.size());
                        }
                    expected /= wSum * k->energy();
                    worst = std::max(worst, std::abs(out->at(x, y)[0] - expected));
                }
            std::printf("[ spot ] %-13s σ=%4.1f°: worst %.4f of the peak (tolerance %.4f)\n", s.name, sigmaDeg, worst / peak,
                        tolerance / peak);
            EXPECT_LT(worst, tolerance);
            EXPECT_NEAR(total, 1.0, 1e-4);  // flux of the spot
        }
    }
}

TEST(BlurEnergy, SunStaysPositiveFiniteAndConserved) {
    // An HDR sun of 1e5 on a background of 1: no negative values, no NaN/Inf, flux 1e-4.
    const auto p = proj(Layout::LatLong, 512, 256);
    AnalyticEnvironment env;
    env.constant = glm::dvec3(1.0);
    env.lobes.push_back({safeNormalize(Vec3(0.3, 0.6, 0.5)), 20000.0, glm::dvec3(1e5)});
    const Image input = renderAnalytic(env, *p, 4);
    const glm::dvec3 f0 = flux(input, *p);
    for (double s : {1.0, 3.0, 10.0}) {
        SCOPED_TRACE("sigma " + std::to_string(s));
        auto out = blur(input, *p, *makeGaussianKernel(kappaFromSigmaDeg(s)), *p);
        ASSERT_TRUE(out.ok());
        float lo = 1e30f, hi = 0;
        for (float v : out->pixels) {
            ASSERT_TRUE(std::isfinite(v));
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        std::printf("[ sun ] sigma %4.1f°: min %.6f max %.1f\n", s, lo, hi);
        // No ringing below the background: the blur of a non-negative map is ≥ its minimum
        // (1) up to the Catmull–Rom undershoot of the working map (≈ 1e-4 of the peak at
        // 2 texels per σ).
        EXPECT_GE(lo, 0.0f);
        EXPECT_GT(lo, 1.0f - 2e-4f * hi);
        EXPECT_NEAR(flux(*out, *p).x / f0.x, 1.0, 1e-4);
    }
}

TEST(Blur, NarrowerThanATexelIsACopy) {
    const auto p = proj(Layout::Sphere, 128, 128);
    const Image input = renderAnalytic(AnalyticEnvironment::random(3), *p, 2);
    BlurStats st;
    auto out = blur(input, *p, *makeGaussianKernel(kappaFromSigmaDeg(0.05)), *p, {}, &st);
    ASSERT_TRUE(out.ok());
    EXPECT_EQ(st.tier, "copy");
    EXPECT_EQ(out->pixels, input.pixels);
}

TEST(Blur, WorkingResolutionFollowsTheKernelNotTheInput) {
    // A wide lobe is computed on the same small working map whatever the input size.
    BlurStats small, large;
    const auto k = makeGaussianKernel(kappaFromSigmaDeg(20));
    const auto p1 = proj(Layout::Sphere, 256, 256), p2 = proj(Layout::Sphere, 1024, 1024);
    ASSERT_TRUE(blur(Image(256, 256, 3, 1.0f), *p1, *k, *p1, {}, &small).ok());
    ASSERT_TRUE(blur(Image(1024, 1024, 3, 1.0f), *p2, *k, *p2, {}, &large).ok());
    EXPECT_EQ(small.workHeight, large.workHeight);
    EXPECT_LE(small.workHeight, 64);  // 3 texels per σ = 20°: ceil(3·180/20) = 27, at least 32
}

TEST(Blur, MaskedTexelsDoNotCount) {
    // Alpha 0 on one hemisphere (a blind region) with garbage colour there: the colour of the
    // other half stays its constant, alpha falls off across the boundary, and fully masked
    // texels far from the boundary get alpha 0.
    const auto p = proj(Layout::LatLong, 256, 128);
    Image input(256, 128, 4, 0.0f);
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 256; ++x) {
            const Vec3 d = p->pixelToDirExtended(Vec2(x + 0.5, y + 0.5));
            float* v = input.at(x, y);
            const bool covered = d.z > 0;
            for (int c = 0; c < 3; ++c) v[c] = covered ? 2.0f : 1000.0f;
            v[3] = covered ? 1.0f : 0.0f;
        }
    auto out = blur(input, *p, *makeGaussianKernel(kappaFromSigmaDeg(5)), *p);
    ASSERT_TRUE(out.ok());
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 256; ++x) {
            const Vec3 d = p->pixelToDirExtended(Vec2(x + 0.5, y + 0.5));
            const float* v = out->at(x, y);
            if (v[3] > 0.01f) EXPECT_NEAR(v[0], 2.0f, 2e-3f) << x << "," << y;  // bicubic of a step in alpha
            if (d.z > 0.5) EXPECT_NEAR(v[3], 1.0f, 1e-4f);
            if (d.z < -0.5) EXPECT_NEAR(v[3], 0.0f, 1e-4f);
        }
}

TEST(Blur, ChainIsAsGoodAsSingleLevelsAndGetsSmoother) {
    // The chain reduces coarse levels from finer reduced maps instead of the input; the extra
    // prefilter is taken off the kernel, so each level stays as close to the closed form as a
    // single blur (within 1.5× its error, plus 2e-4 for the second tent's non-Gaussian shape).
    const auto p = proj(Layout::Sphere, 256, 256);
    const AnalyticEnvironment env = AnalyticEnvironment::random(5);
    const Image input = renderAnalytic(env, *p, 2);
    std::vector<std::unique_ptr<Kernel>> kernels;
    const std::vector<double> sigmas = {2.0, 4.0, 8.0, 16.0};
    for (double s : sigmas) kernels.push_back(makeGaussianKernel(kappaFromSigmaDeg(s)));
    std::vector<BlurStats> stats;
    auto chain = blurChain(input, *p, kernels, *p, {}, &stats);
    ASSERT_TRUE(chain.ok());
    ASSERT_EQ(chain->size(), 4u);
    double lastMax = 1e30;
    for (size_t l = 0; l < kernels.size(); ++l) {
        const Image reference = renderAnalytic(env, *p, 3, kappaFromSigmaDeg(sigmas[l]));
        auto single = blur(input, *p, *kernels[l], *p);
        ASSERT_TRUE(single.ok());
        const double eChain = compareSameLayout((*chain)[l], reference, *p).all.relRmse;
        const double eSingle = compareSameLayout(*single, reference, *p).all.relRmse;
        std::printf("[ chain ] σ=%4.0f° working %d rows: chain %.3e  single %.3e\n", sigmas[l], stats[l].workHeight, eChain,
                    eSingle);
        EXPECT_LT(eChain, 1.5 * eSingle + 2e-4) << l;
        double mx = 0;
        for (float v : (*chain)[l].pixels) mx = std::max(mx, double(v));
        EXPECT_LT(mx, lastMax);
        lastMax = mx;
    }
}

TEST(Blur, RoughnessScheduleIsCmgens) {
    const auto ks = roughnessSchedule(5);
    ASSERT_EQ(ks.size(), 5u);
    EXPECT_EQ(ks[2]->name(), "ggx(alpha=0.25)");  // (2/4)²
    EXPECT_EQ(ks[4]->name(), "ggx(alpha=1)");
    EXPECT_LT(ks[0]->coreSigma(), 1e-3);  // level 0: a mirror
}

TEST(Blur, LevelPathPatterns) {
    EXPECT_EQ(levelPath("glossy_%d.exr", 3).value(), "glossy_3.exr");
    EXPECT_EQ(levelPath("g_%02d.exr", 3).value(), "g_03.exr");
    EXPECT_EQ(levelPath("100%%_%d.exr", 1).value(), "100%_1.exr");
    EXPECT_FALSE(levelPath("glossy.exr", 1).has_value());
    EXPECT_FALSE(levelPath("a_%d_%d.exr", 1).has_value());
    EXPECT_FALSE(levelPath("a_%s.exr", 1).has_value());
}

TEST(Blur, RejectsNaNAndMismatchedSizes) {
    const auto p = proj(Layout::LatLong, 64, 32);
    Image img(64, 32, 3, 1.0f);
    img.at(3, 4)[1] = std::nanf("");
    auto r = blur(img, *p, *makeGaussianKernel(10), *p);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.message().find("NaN"), std::string::npos);
    auto r2 = blur(Image(32, 32, 3, 1.0f), *p, *makeGaussianKernel(10), *p);
    EXPECT_FALSE(r2.ok());
}

// ---- the command

namespace {
int run(const std::string& args, std::string* output = nullptr) {
    const std::string log = std::string(SPHMAP_TEST_TMP) + "/blur_cli.log";
    const int rc = std::system((std::string(SPHMAP_BIN) + " " + args + " > " + log + " 2>&1").c_str());
    if (output) {
        output->clear();
        if (FILE* f = std::fopen(log.c_str(), "r")) {
            char buf[4096];
            size_t n;
            while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) output->append(buf, n);
            std::fclose(f);
        }
    }
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
} // namespace

TEST(BlurCli, BlursAChainAndRejectsBadOptions) {
    const std::string dir = std::string(SPHMAP_TEST_TMP) + "/blur_cli";
    std::filesystem::create_directories(dir);
    const auto p = proj(Layout::Sphere, 128, 128);
    const Image input = renderAnalytic(AnalyticEnvironment::random(11), *p, 2);
    WriteOptions wo;
    wo.layout = Layout::Sphere;
    ASSERT_TRUE(writeImage(dir + "/in.exr", input, wo).ok());

    std::string out;
    ASSERT_EQ(run("blur " + dir + "/in.exr -o " + dir + "/g.exr --sigma 8deg", &out), 0) << out;
    auto g = readImage(dir + "/g.exr");
    ASSERT_TRUE(g.ok()) << g.message();
    EXPECT_EQ(g->image.width, 128);
    // The file holds what the library computes.
    auto lib = blur(input, *p, *makeGaussianKernel(kappaFromSigmaDeg(8)), *p);
    ASSERT_TRUE(lib.ok());
    EXPECT_LT(compareSameLayout(g->image, *lib, *p).all.relRmse, 1e-6);

    ASSERT_EQ(run("blur " + dir + "/in.exr -o " + dir + "/c_%d.exr --levels 3 --to latlong --size 256x128 --quiet", &out), 0) << out;
    for (int l = 0; l < 3; ++l) {
        auto c = readImage(dir + "/c_" + std::to_string(l) + ".exr");
        ASSERT_TRUE(c.ok()) << c.message();
        EXPECT_EQ(c->image.width, 256);
        EXPECT_EQ(c->image.height, 128);
    }
    ASSERT_EQ(run("blur " + dir + "/in.exr -o " + dir + "/i.exr --irradiance --quiet", &out), 0) << out;

    EXPECT_EQ(run("blur " + dir + "/in.exr -o " + dir + "/x.exr", &out), 2);  // no kernel
    EXPECT_NE(out.find("give one kernel"), std::string::npos) << out;
    EXPECT_EQ(run("blur " + dir + "/in.exr -o " + dir + "/x.exr --sigma 8 --ggx 0.2", &out), 2);
    EXPECT_NE(out.find("--sigma, --ggx"), std::string::npos) << out;
    EXPECT_EQ(run("blur " + dir + "/in.exr -o " + dir + "/x.exr --sigma -3", &out), 2);
    EXPECT_NE(out.find("--sigma"), std::string::npos) << out;
    EXPECT_EQ(run("blur " + dir + "/in.exr -o " + dir + "/x.exr --ggx 2", &out), 2);
    EXPECT_EQ(run("blur " + dir + "/in.exr -o " + dir + "/x.exr --sigma 8 --method magic", &out), 2);
    EXPECT_NE(out.find("auto, exact, fast, image"), std::string::npos) << out;
    EXPECT_EQ(run("blur " + dir + "/in.exr -o " + dir + "/x.exr --levels 4", &out), 2);  // no %d
    EXPECT_NE(out.find("%d"), std::string::npos) << out;
    EXPECT_EQ(run("blur " + dir + "/missing.exr -o " + dir + "/x.exr --sigma 8", &out), 1);
    EXPECT_NE(out.find("missing.exr"), std::string::npos) << out;
}
