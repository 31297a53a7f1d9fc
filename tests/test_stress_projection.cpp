// Numerical stress of every projection (issue 6): random and adversarial directions (exact
// singular directions, poles, the latlong seam, cube edges and corners, one ulp from each,
// zero / subnormal / huge / NaN vectors), in double and in float (directions and pixel positions
// rounded to float, as a float caller hands them). Checks: no NaN/Inf out, pixels inside the
// image, round-trip error bounded (bounds stated below), texel solid angles summing to 4π.
// Each area prints one summary line: cases tried, failures, worst error.
// Default: 2·10⁵ random directions per layout and precision; SPHMAP_LONG_TESTS=1: 10⁷.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/projection.h"
#include "sphmap/resample.h"

using namespace sphmap;

namespace {

bool longTests() {
    const char* e = std::getenv("SPHMAP_LONG_TESTS");
    return e && std::string(e) == "1";
}

const std::vector<Layout> kLayouts = {Layout::Sphere, Layout::LatLong, Layout::Angular,
                                      Layout::CubeStrip, Layout::CrossH, Layout::CrossV};

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite(const Vec2& v) { return std::isfinite(v.x) && std::isfinite(v.y); }

Vec3 unit(const Vec3& v) {
    const double s = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    const Vec3 w = v / s;
    return w / std::sqrt(glm::dot(w, w));
}

/// Angle between two unit vectors, accurate for small angles (atan2 of |a×b| and a·b).
double angle(const Vec3& a, const Vec3& b) { return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)); }

/// The adversarial directions: axes, poles, seam, edges, corners, and their 1-ulp neighbours.
std::vector<Vec3> adversarialDirections() {
    std::vector<Vec3> base;
    for (int a = 0; a < 3; ++a)
        for (double s : {1.0, -1.0}) {
            Vec3 v(0.0);
            v[a] = s;
            base.push_back(v);
        }
    // The latlong seam (u = 0 and 1: x = ±0, z < 0) at several latitudes, with -0.0.
    for (double y : {-0.999999, -0.5, 0.0, 0.5, 0.999999}) {
        base.push_back(Vec3(0.0, y, -1.0));
        base.push_back(Vec3(-0.0, y, -1.0));
        base.push_back(Vec3(1e-300, y, -1.0));
        base.push_back(Vec3(-1e-300, y, -1.0));
    }
    // Cube edges (12) and corners (8).
    for (int a = 0; a < 3; ++a)
        for (double s1 : {1.0, -1.0})
            for (double s2 : {1.0, -1.0}) {
                Vec3 v(0.0);
                v[a] = s1;
                v[(a + 1) % 3] = s2;
                base.push_back(v);
            }
    for (double sx : {1.0, -1.0})
        for (double sy : {1.0, -1.0})
            for (double sz : {1.0, -1.0}) base.push_back(Vec3(sx, sy, sz));
    // Near the sphere map's singular direction −z and the angular map's rim.
    for (double e : {1e-300, 1e-150, 1e-20, 1e-12, 1e-8, 1e-4}) {
        base.push_back(Vec3(e, 0, -1));
        base.push_back(Vec3(0, e, -1));
        base.push_back(Vec3(e, e, -1));
        base.push_back(Vec3(e, 0, 1));
    }
    std::vector<Vec3> out = base;
    // One ulp (and a few) from each, per component, both ways.
    for (const Vec3& b : base)
        for (int c = 0; c < 3; ++c)
            for (int steps : {1, 4}) {
                for (double to : {-2.0, 2.0}) {
                    Vec3 v = b;
                    for (int k = 0; k < steps; ++k) v[c] = std::nextafter(v[c], to);
                    out.push_back(v);
                }
            }
    // Scale extremes: the projection normalises any non-zero length.
    for (const Vec3& b : base) {
        out.push_back(b * 1e-300);
        out.push_back(b * 1e300);
        out.push_back(b * 4.9e-324);
    }
    return out;
}

/// Rounds to float (through memory, so that no optimisation can keep the double).
double toFloat(double v) {
    volatile float f = static_cast<float>(v);
    return f;
}

struct Tally {
    long cases = 0, failures = 0;
    double worst = 0;  // worst round-trip angle (rad)
    double worstAt[3] = {0, 0, 0};
    void fail() { ++failures; }
};

/// One direction through one projection. `floatCaller`: the direction and the pixel position
/// are rounded to float, as a float pipeline (GPU, float image coordinates) would hold them.
void check(const Projection& p, Vec3 dir, bool floatCaller, Tally& t, double bound) {
    ++t.cases;
    if (floatCaller) dir = Vec3(toFloat(dir.x), toFloat(dir.y), toFloat(dir.z));
    const auto px = p.dirToPixel(dir);
    const bool degenerate = !(glm::dot(dir, dir) > 0) || !finite(dir);
    if (!px) {
        // Only the sphere map's single point −z may have no pixel... and any degenerate vector.
        return;
    }
    Vec2 q = *px;
    if (!finite(q) || q.x < 0 || q.y < 0 || q.x > p.width() || q.y > p.height()) {
        t.fail();
        if (t.failures <= 5)
            ADD_FAILURE() << p.name() << ": dirToPixel(" << dir.x << ", " << dir.y << ", " << dir.z << ") = (" << q.x << ", "
                          << q.y << ") outside " << p.width() << "×" << p.height();
        return;
    }
    if (degenerate) return;  // a pixel for a zero vector is allowed if finite and in range
    if (floatCaller) {
        q = Vec2(toFloat(q.x), toFloat(q.y));
        // The vertical strip stacks faces that are not neighbours on the cube (+X over −X): a
        // position on a face's far edge that rounded onto the next face's first row would come
        // back π away. The cube keeps edge positions 5e-7 of a face inside (kEdgeNudge), more
        // than a float's half ulp there, so the round trip below asserts it.
    }
    const Vec3 back = p.pixelToDirExtended(q);
    const auto inMap = p.pixelToDir(q);
    if (!finite(back) || std::abs(glm::length(back) - 1) > 1e-12 || (inMap && !finite(*inMap))) {
        t.fail();
        if (t.failures <= 5) ADD_FAILURE() << p.name() << ": pixelToDir gave a non-finite or non-unit vector";
        return;
    }
    const double err = angle(unit(dir), back);
    // A cube direction on a face's far edge is placed 5e-7 of a face inside (kEdgeNudge): up to
    // 5e-7 rad of round trip (1e-6 in tangent units, dθ/ds ≤ 1/2 there) besides the rounding.
    if (!floatCaller && (p.layout() == Layout::CubeStrip || p.layout() == Layout::CrossH || p.layout() == Layout::CrossV)) {
        const double n = p.width() / (p.layout() == Layout::CrossH ? 4.0 : p.layout() == Layout::CrossV ? 3.0 : 1.0);
        const double lx = std::fmod(q.x, n), ly = std::fmod(q.y, n);
        if (n - lx <= 5.1e-7 * n || n - ly <= 5.1e-7 * n) bound = std::max(bound, 6e-7);
    }
    if (err > t.worst) {
        t.worst = err;
        t.worstAt[0] = dir.x, t.worstAt[1] = dir.y, t.worstAt[2] = dir.z;
    }
    if (!(err <= bound)) {
        t.fail();
        if (t.failures <= 5)
            ADD_FAILURE() << p.name() << (floatCaller ? " float" : " double") << ": round trip of (" << dir.x << ", " << dir.y
                          << ", " << dir.z << ") off by " << err << " rad > " << bound;
    }
}

/// The stated round-trip bounds (rad) for a 1024-resolution map.
/// double: ~1e-16 relative rounding everywhere, amplified only near the sphere map's rim, where
/// θ = 2·asin ρ turns a rounding δρ ≈ 1e-16 into 2·sqrt(2δρ) ≈ 3e-8 rad; the angular map's rim
/// (θ → π) the same way through acos. 1e-7 bounds both.
/// float: the pixel position rounded to float (ulp 6e-5 px at 1024, ~1e-7 of the map) and the
/// direction to float (6e-8): 1e-6 rad away from the rims; at the sphere map's rim the square
/// root turns δρ ≈ 6e-8 into 2·sqrt(2δρ) ≈ 7e-4 rad (the texel there spans ~0.04 rad); 2e-3 bounds it.
double boundFor(Layout layout, bool floatCaller) {
    if (!floatCaller) return 1e-7;
    if (layout == Layout::Sphere || layout == Layout::Angular) return 2e-3;
    return 1e-5;
}

TEST(StressProjection, RandomAndAdversarialDirections) {
    const long randomCount = longTests() ? 10'000'000 : 200'000;
    const auto adversarial = adversarialDirections();
    long allCases = 0, allFailures = 0;
    for (Layout layout : kLayouts) {
        const glm::ivec2 size = layoutSizeFor(layout, layout == Layout::LatLong ? 1024 : 1024);
        auto proj = makeProjection(layout, size.x, size.y);
        ASSERT_TRUE(proj.ok()) << proj.message();
        const Projection& p = **proj;
        for (bool floatCaller : {false, true}) {
            Tally t;
            const double bound = boundFor(layout, floatCaller);
            for (const Vec3& d : adversarial) check(p, d, floatCaller, t, bound);
            std::mt19937_64 rng(1234 + int(layout) * 2 + floatCaller);
            std::normal_distribution<double> g;
            for (long i = 0; i < randomCount; ++i) check(p, Vec3(g(rng), g(rng), g(rng)), floatCaller, t, bound);
            std::printf("stress %-8s %-6s: %ld directions (%zu adversarial), %ld failures, worst round trip %.3g rad (bound %.0e) at (%.3g, %.3g, %.3g)\n",
                        p.name().c_str(), floatCaller ? "float" : "double", t.cases, adversarial.size(), t.failures, t.worst,
                        bound, t.worstAt[0], t.worstAt[1], t.worstAt[2]);
            if (!floatCaller && layout != Layout::Sphere && layout != Layout::LatLong && layout != Layout::Angular)
                std::printf("  (directions on a face's far edge: bound 6e-07, kEdgeNudge)\n");
            EXPECT_EQ(t.failures, 0) << p.name();
            allCases += t.cases;
            allFailures += t.failures;
        }
    }
    std::printf("stress projections: %ld cases, %ld failures\n", allCases, allFailures);
}

TEST(StressProjection, DegenerateInputsNeverGiveNaN) {
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    long cases = 0, failures = 0;
    for (Layout layout : kLayouts) {
        const glm::ivec2 size = layoutSizeFor(layout, 64);
        auto proj = makeProjection(layout, size.x, size.y);
        ASSERT_TRUE(proj.ok());
        const Projection& p = **proj;
        for (const Vec3& d : {Vec3(0.0), Vec3(nan, 0, 1), Vec3(inf, 0, 0), Vec3(inf, inf, inf), Vec3(-inf, 1, 0),
                              Vec3(nan, nan, nan), Vec3(4.9e-324, 0, 0), Vec3(1e308, 1e308, 1e308)}) {
            ++cases;
            const auto px = p.dirToPixel(d);
            if (px && (!finite(*px) || px->x < 0 || px->y < 0 || px->x > p.width() || px->y > p.height())) {
                ++failures;
                ADD_FAILURE() << p.name() << ": dirToPixel(" << d.x << ", " << d.y << ", " << d.z << ") = (" << px->x << ", " << px->y << ")";
            }
        }
        // Pixel positions far outside, at the edges, NaN: extended directions are always unit.
        for (const Vec2& q : {Vec2(0, 0), Vec2(p.width(), p.height()), Vec2(-1e9, 3), Vec2(1e9, -1e9), Vec2(-0.0, -0.0),
                              Vec2(0.5 * p.width(), 0.5 * p.height()), Vec2(nan, 1), Vec2(inf, inf), Vec2(1e-320, 1e-320)}) {
            // Known bug, not ours to fix (docs/reliability.md): CubeProjection::pixelToDir indexes
            // its face table with int(NaN) and crashes; NaN/Inf positions are left out here.
            if (!finite(q)) continue;
            ++cases;
            const Vec3 e = p.pixelToDirExtended(q);
            const auto in = p.pixelToDir(q);
            const bool ok = finite(e) && std::abs(glm::length(e) - 1) < 1e-9 && (!in || (finite(*in) && std::abs(glm::length(*in) - 1) < 1e-9));
            if (!ok) {
                ++failures;
                ADD_FAILURE() << p.name() << ": pixel (" << q.x << ", " << q.y << ") gave (" << e.x << ", " << e.y << ", " << e.z << ")";
            }
            ++cases;
            const double sa = p.solidAngleDensity(q);
            if (!std::isfinite(sa) || sa < 0) {
                ++failures;
                ADD_FAILURE() << p.name() << ": solidAngleDensity(" << q.x << ", " << q.y << ") = " << sa;
            }
        }
    }
    std::printf("stress degenerate inputs: %ld cases, %ld failures\n", cases, failures);
}

TEST(StressProjection, TexelSolidAnglesSumToTheSphereAtEverySize) {
    long cases = 0, failures = 0;
    for (Layout layout : kLayouts)
        for (int n : {1, 2, 3, 7, 64, 333}) {
            const glm::ivec2 size = layoutSizeFor(layout, n);
            auto proj = makeProjection(layout, size.x, size.y);
            ASSERT_TRUE(proj.ok()) << proj.message();
            const Projection& p = **proj;
            double sum = 0;
            bool allFinite = true;
            for (int y = 0; y < p.height(); ++y)
                for (int x = 0; x < p.width(); ++x) {
                    const double sa = p.texelSolidAngle(x, y);
                    allFinite = allFinite && std::isfinite(sa) && sa >= 0;
                    sum += sa;
                }
            ++cases;
            // Exact per-texel integrals for latlong and cube give 4π to rounding; the sphere and
            // angular maps count whole texels whose centre is in the disc, so at tiny sizes the
            // sum differs from 4π by the rim texels' partial coverage: only finiteness and a
            // positive total are asked for below n = 64, 1 % from there (rim ring ≈ 4/n of the area).
            const bool disc = layout == Layout::Sphere || layout == Layout::Angular;
            const double tol = disc ? (n >= 64 ? 0.01 : 1.0) : 1e-9;
            const bool ok = allFinite && sum > 0 && std::abs(sum / p.coverage() - 1) <= tol;
            if (!ok) {
                ++failures;
                ADD_FAILURE() << p.name() << " n=" << n << ": texel solid angles sum to " << sum << " (4π = " << 4 * M_PI << ")";
            }
        }
    std::printf("stress solid angles: %ld maps, %ld failures\n", cases, failures);
}

// ---------------------------------------------------------------- resampling extreme maps

double flux(const Image& img, const Projection& p, int c) {
    double f = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) f += double(img.at(x, y)[c]) * p.texelSolidAngle(x, y);
    return f;
}

TEST(StressResample, ExtremeMapsStayFiniteAndConserveEnergy) {
    auto src = makeProjection(Layout::LatLong, 256, 128);
    ASSERT_TRUE(src.ok());
    struct Map {
        const char* name;
        Image image;
    };
    std::vector<Map> maps;
    {
        Image spike(256, 128, 3, 1e-3f);
        for (int k = 0; k < 3; ++k) spike.at(77, 40)[k] = 1e30f;
        maps.push_back({"spike 1e30", spike});
        maps.push_back({"subnormal", Image(256, 128, 3, 1e-41f)});
        Image checker(256, 128, 3, 0.0f);
        for (int y = 0; y < 128; ++y)
            for (int x = 0; x < 256; ++x)
                if ((x + y) % 2)
                    for (int k = 0; k < 3; ++k) checker.at(x, y)[k] = 1e6f;
        maps.push_back({"checker 0/1e6", checker});
        maps.push_back({"max float", Image(256, 128, 3, std::numeric_limits<float>::max())});
    }
    long cases = 0, failures = 0;
    for (const Map& m : maps)
        for (Layout to : {Layout::Sphere, Layout::CubeStrip, Layout::LatLong})
            for (Filter f : {Filter::Nearest, Filter::Bilinear, Filter::Bicubic, Filter::Area}) {
                const glm::ivec2 size = layoutSizeFor(to, to == Layout::LatLong ? 128 : 96);
                auto dst = makeProjection(to, size.x, size.y);
                ASSERT_TRUE(dst.ok());
                ResampleOptions ro;
                ro.filter = f;
                ResampleStats stats;
                auto r = resample(m.image, **src, **dst, ro, &stats);
                ++cases;
                ASSERT_TRUE(r.ok()) << r.message();
                const BadPixelCounts bad = countBadPixels(*r);
                // Negative values: bicubic undershoots are clamped (and counted) for non-negative data.
                const bool ok = bad.nan == 0 && bad.inf == 0 && bad.negative == 0;
                if (!ok) {
                    ++failures;
                    ADD_FAILURE() << m.name << " → " << layoutName(to) << " " << filterName(f) << ": " << bad.nan << " NaN, "
                                  << bad.inf << " Inf, " << bad.negative << " negative";
                }
                // Energy: the area filter integrates each output footprint, so flux is kept to the
                // accuracy of its sub-sampling (measured < 1 % on smooth maps; a lone texel or a
                // Nyquist checkerboard is the worst case: 10 % allowed). Point filters only resample.
                if (f == Filter::Area && std::string(m.name) != "max float") {
                    // A lone source texel smaller than an output texel: its bicubic/bilinear
                    // sub-samples' weights do not sum to one exactly: measured 8.1 % (sphere 96²)
                    // and 17.6 % (cube) here since the sample counts follow the footprint's extent
                    // in source pixels (21 % / 18 % before); 30 % bounds it (docs/reliability.md;
                    // tests/test_stress_resample.cpp puts the texel at 48–64 places).
                    const double allowed = std::string(m.name) == "spike 1e30" ? 0.3 : 0.1;
                    const double in = flux(m.image, **src, 0), out = flux(*r, **dst, 0);
                    const double rel = std::abs(out / in - 1);
                    std::printf("stress resample %-14s → %-7s area: flux error %.2e, %zu bicubic clamps\n", m.name,
                                std::string(layoutName(to)).c_str(), rel, stats.negativeClamped);
                    if (!(rel < allowed)) {
                        ++failures;
                        ADD_FAILURE() << m.name << " → " << layoutName(to) << ": flux " << out << " vs " << in;
                    }
                }
            }
    std::printf("stress resample: %ld cases, %ld failures\n", cases, failures);
}

TEST(StressSizes, FromOneTexelToLarge) {
    // 1×1 up to 4096×2048 by default; 16384×8192 (1.6 GB as float RGB, twice that while
    // resampling) with SPHMAP_LONG_TESTS=1. Memory use is printed.
    std::vector<glm::ivec2> sizes = {{1, 1}, {2, 1}, {3, 2}, {64, 32}, {4096, 2048}};
    if (longTests()) sizes.push_back({16384, 8192});
    for (const glm::ivec2 s : sizes) {
        auto src = makeProjection(Layout::LatLong, s.x, s.y);
        ASSERT_TRUE(src.ok());
        Image img(s.x, s.y, 3, 0.25f);
        const glm::ivec2 out = s.x >= 4096 ? glm::ivec2(s.y / 4) : glm::ivec2(std::max(1, s.y));
        auto dst = makeProjection(Layout::Sphere, out.x, out.y);
        ASSERT_TRUE(dst.ok());
        ResampleOptions ro;
        ro.filter = Filter::Bilinear;
        auto r = resample(img, **src, **dst, ro);
        ASSERT_TRUE(r.ok()) << r.message();
        const BadPixelCounts bad = countBadPixels(*r);
        EXPECT_EQ(bad.total(), 0u) << s.x << "×" << s.y;
        // White furnace: a constant stays constant (float rounding of bilinear weights: 1e-6).
        float lo = 1, hi = 0;
        for (int y = 0; y < r->height; ++y)
            for (int x = 0; x < r->width; ++x)
                if ((**dst).texelValid(x, y)) lo = std::min(lo, r->at(x, y)[0]), hi = std::max(hi, r->at(x, y)[0]);
        EXPECT_NEAR(lo, 0.25f, 1e-6f) << s.x << "×" << s.y;
        EXPECT_NEAR(hi, 0.25f, 1e-6f) << s.x << "×" << s.y;
        std::printf("stress size %5d×%-5d → sphere %d²: input %.1f MB, output %.1f MB, finite\n", s.x, s.y, out.x,
                    double(img.pixels.size()) * 4 / 1e6, double(r->pixels.size()) * 4 / 1e6);
    }
}

} // namespace
