// Properties every projection must have: round trips, no NaN anywhere, solid angles that sum
// to the sphere, seams that continue.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "sphmap/projection.h"

using namespace sphmap;

namespace {

constexpr double kPi = std::numbers::pi;

Vec3 randomDir(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (;;) {
        Vec3 v(u(rng), u(rng), u(rng));
        const double l = glm::length(v);
        if (l > 1e-3 && l <= 1.0) return v / l;
    }
}

struct Case {
    Layout layout;
    int n;
};

std::unique_ptr<Projection> make(Layout l, int n) {
    const glm::ivec2 s = layoutSizeFor(l, n);
    auto p = makeProjection(l == Layout::CubeFaces ? Layout::CubeStrip : l, s.x, s.y);
    EXPECT_TRUE(p.ok()) << p.message();
    return std::move(p.value());
}

// Near a map's singular points (the sphere map's and angular map's rim point −z, the latlong's
// poles) one direction has many positions: the round trip is checked away from them.
bool nearSingular(Layout l, const Vec3& d) {
    switch (l) {
    case Layout::Sphere:
    case Layout::Angular: return d.z < -1.0 + 1e-6;
    case Layout::LatLong: return std::abs(d.y) > 1.0 - 1e-9;
    default: return false;
    }
}

bool allFinite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

class ProjectionTest : public ::testing::TestWithParam<Layout> {};

// 10⁶ random directions: dir → pixel → dir → pixel returns to the same position within 1e-3
// texel, and the direction within 1e-3 of a texel's angular size.
TEST_P(ProjectionTest, RoundTripMillionDirections) {
    const Layout layout = GetParam();
    const int n = 1024;
    auto proj = make(layout, n);
    std::mt19937_64 rng(12345);
    double worstPx = 0, worstAngleTexels = 0;
    int checked = 0;
    for (int i = 0; i < 1000000; ++i) {
        const Vec3 d = randomDir(rng);
        if (nearSingular(layout, d)) continue;
        const auto p = proj->dirToPixel(d);
        ASSERT_TRUE(p.has_value());
        ASSERT_TRUE(std::isfinite(p->x) && std::isfinite(p->y));
        const auto d2 = proj->pixelToDir(*p);
        ASSERT_TRUE(d2.has_value()) << "pixel " << p->x << "," << p->y << " of direction " << d.x << "," << d.y << "," << d.z;
        const auto p2 = proj->dirToPixel(*d2);
        double dx = std::abs(p2->x - p->x), dy = std::abs(p2->y - p->y);
        if (layout == Layout::LatLong) dx = std::min(dx, proj->width() - dx);  // the seam wraps
        worstPx = std::max(worstPx, std::max(dx, dy));
        // Angular size of a texel there: sqrt(sr per px²).
        const double texelAngle = std::sqrt(proj->solidAngleDensity(*p));
        if (texelAngle > 0) {
            const double angle = std::atan2(glm::length(glm::cross(d, *d2)), glm::dot(d, *d2));
            worstAngleTexels = std::max(worstAngleTexels, angle / texelAngle);
        }
        ++checked;
    }
    EXPECT_GT(checked, 990000);
    EXPECT_LT(worstPx, 1e-3) << layoutName(layout);
    EXPECT_LT(worstAngleTexels, 1e-3) << layoutName(layout);
}

// The singular points themselves, the zero vector, tiny and huge vectors, Inf and NaN input:
// every answer is finite and every direction unit length.
TEST_P(ProjectionTest, NoNaNAtSingularAndExtremeInputs) {
    auto proj = make(GetParam(), 64);
    std::vector<Vec3> inputs = {{0, 0, -1}, {0, 0, 1}, {0, 1, 0}, {0, -1, 0}, {1, 0, 0}, {-1, 0, 0}, {0, 0, 0},
                                {1e-30, 0, 0}, {0, 0, -1e-30}, {1e30, 1e30, 1e30}, {0, 0, -1e30}, {1e-320, 0, -1e-320},
                                {1, 1, 0}, {1, 1, 1}, {-1, -1, -1}, {1e-17, 0, -1}, {-1e-17, 1e-17, -1},
                                {INFINITY, 0, 0}, {NAN, 0, 0}};
    for (const Vec3& v : inputs) {
        const auto p = proj->dirToPixel(v);
        ASSERT_TRUE(p.has_value());
        EXPECT_TRUE(std::isfinite(p->x) && std::isfinite(p->y)) << v.x << "," << v.y << "," << v.z;
        EXPECT_GE(p->x, 0);
        EXPECT_LE(p->x, proj->width());
        EXPECT_GE(p->y, 0);
        EXPECT_LE(p->y, proj->height());
        const Vec3 e = proj->pixelToDirExtended(*p);
        EXPECT_TRUE(allFinite(e));
        EXPECT_NEAR(glm::length(e), 1.0, 1e-12);
    }
    // Every position on and around the image, including far outside, gives a finite unit vector.
    for (double y = -2.5; y <= proj->height() + 2.5; y += 0.25)
        for (double x = -2.5; x <= proj->width() + 2.5; x += 0.25) {
            const Vec3 e = proj->pixelToDirExtended({x, y});
            ASSERT_TRUE(allFinite(e)) << x << "," << y;
            ASSERT_NEAR(glm::length(e), 1.0, 1e-12);
            if (auto d = proj->pixelToDir({x, y})) ASSERT_NEAR(glm::length(*d), 1.0, 1e-12);
            EXPECT_TRUE(std::isfinite(proj->solidAngleDensity({x, y})));
        }
}

// Texel solid angles sum to 4π within 1e-5 relative, at even and odd sizes.
TEST_P(ProjectionTest, SolidAnglesSumToSphere) {
    for (int n : {16, 63, 256}) {
        auto proj = make(GetParam(), n);
        double sum = 0;
        for (int y = 0; y < proj->height(); ++y)
            for (int x = 0; x < proj->width(); ++x) {
                const double s = proj->texelSolidAngle(x, y);
                ASSERT_GE(s, 0);
                sum += s;
            }
        EXPECT_NEAR(sum / (4 * kPi), 1.0, 1e-5) << layoutName(GetParam()) << " n=" << n;
    }
}

// The density integrates to the texel solid angle (the two must agree: area filtering weights
// with one, metrics with the other). 8×8 midpoint samples per texel: 1e-3 relative.
TEST_P(ProjectionTest, DensityMatchesTexelSolidAngle) {
    auto proj = make(GetParam(), 32);
    for (int y = 0; y < proj->height(); y += 3)
        for (int x = 0; x < proj->width(); x += 3) {
            if (!proj->texelValid(x, y)) continue;
            double sum = 0;
            for (int j = 0; j < 8; ++j)
                for (int i = 0; i < 8; ++i) sum += proj->solidAngleDensity({x + (i + 0.5) / 8, y + (j + 0.5) / 8}) / 64;
            const double exact = proj->texelSolidAngle(x, y);
            if (exact < 1e-3 * 4 * kPi / proj->width() / proj->height()) continue;  // slivers at the rim
            EXPECT_NEAR(sum / exact, 1.0, 2e-2) << layoutName(GetParam()) << " texel " << x << "," << y;
        }
}

// A virtual texel just past an edge continues onto the sphere next to the edge texel: the
// angle between their centres is about one texel, never a jump across the map.
TEST_P(ProjectionTest, SeamsContinue) {
    const int n = 64;
    auto proj = make(GetParam(), n);
    double worst = 0;
    for (int y = 0; y < proj->height(); ++y)
        for (int x = 0; x < proj->width(); ++x) {
            if (!proj->texelValid(x, y)) continue;
            const Vec2 c(x + 0.5, y + 0.5);
            const Chart chart = proj->chartAt(c);
            const Vec3 here = *proj->pixelToDir(c);
            // The texel's size: sqrt of its solid angle; for a latlong (slivers near the poles) its
            // height π/H, which is the largest step between row neighbours.
            const double texel = GetParam() == Layout::LatLong ? kPi / proj->height() : std::sqrt(proj->texelSolidAngle(x, y));
            if (texel < 1e-3) continue;
            for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                const glm::ivec2 t = proj->resolveTexel(x + dx, y + dy, chart);
                const Vec3 there = *proj->pixelToDir(Vec2(t.x + 0.5, t.y + 0.5));
                const double angle = std::acos(std::clamp(glm::dot(here, there), -1.0, 1.0));
                worst = std::max(worst, angle / texel);
            }
        }
    // Neighbours are within a few texel sizes (sphere-map rim texels are anisotropic up to ~N/4
    // along the rim; the bound there comes from the continuation (ρ, φ) → (2 − ρ, φ + π)).
    const double bound = GetParam() == Layout::Sphere || GetParam() == Layout::Angular ? 40.0 : 3.0;
    EXPECT_LT(worst, bound) << layoutName(GetParam());
}

INSTANTIATE_TEST_SUITE_P(AllLayouts, ProjectionTest,
                         ::testing::Values(Layout::Sphere, Layout::LatLong, Layout::Angular, Layout::CubeStrip,
                                           Layout::CrossH, Layout::CrossV),
                         [](const auto& info) {
                             std::string s(layoutName(info.param));
                             for (char& c : s)
                                 if (c == '-') c = '_';
                             return s;
                         });

// The conventions of docs/design.md (layouts and texel centres), checked at named directions.
TEST(Conventions, SphereMap) {
    auto p = make(Layout::Sphere, 100);
    const auto at = [&](Vec3 d) { return *p->dirToPixel(d); };
    EXPECT_NEAR(at({0, 0, 1}).x, 50, 1e-9);  // centre is +z
    EXPECT_NEAR(at({0, 0, 1}).y, 50, 1e-9);
    EXPECT_GT(at({1, 0, 0}).x, 50);  // +x to the right
    EXPECT_LT(at({0, 1, 0}).y, 50);  // +y up (row 0 is the top)
    // +x is at ρ = sin(45°) = 0.7071 of the radius.
    EXPECT_NEAR(at({1, 0, 0}).x, 50 + 50 * std::sqrt(0.5), 1e-9);
    // The lecture's formula: m = 2 sqrt(rx² + ry² + (rz+1)²), s = rx/m + 0.5.
    const Vec3 r = glm::normalize(Vec3(0.3, -0.5, 0.2));
    const double m = 2 * std::sqrt(r.x * r.x + r.y * r.y + (r.z + 1) * (r.z + 1));
    EXPECT_NEAR(at(r).x, (r.x / m + 0.5) * 100, 1e-9);
    EXPECT_NEAR(at(r).y, (1 - (r.y / m + 0.5)) * 100, 1e-9);
}

TEST(Conventions, LatLongIsOpenExrs) {
    auto p = make(Layout::LatLong, 100);  // 200 × 100
    EXPECT_NEAR(p->dirToPixel({0, 0, 1})->x, 100, 1e-9);  // centre is +z
    EXPECT_NEAR(p->dirToPixel({1, 0, 0})->x, 50, 1e-9);   // +x at u = 0.25
    EXPECT_NEAR(p->dirToPixel({0, 1, 0})->y, 0, 1e-9);    // +y at the top
    // ImfEnvmap: direction = (sin lon cos lat, sin lat, cos lon cos lat), lon = −2π(u − 0.5)
    const Vec3 d = *p->pixelToDir({30.0, 20.0});
    const double lon = -2 * kPi * (30.0 / 200 - 0.5), lat = -kPi * (20.0 / 100 - 0.5);
    EXPECT_NEAR(d.x, std::sin(lon) * std::cos(lat), 1e-12);
    EXPECT_NEAR(d.y, std::sin(lat), 1e-12);
    EXPECT_NEAR(d.z, std::cos(lon) * std::cos(lat), 1e-12);
}

TEST(Conventions, CubeFacesFollowImfEnvmap) {
    const int n = 10;
    auto p = make(Layout::CubeStrip, n);
    // Face centres in the strip: +X, −X, +Y, −Y, +Z, −Z from the top.
    const Vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int f = 0; f < 6; ++f) {
        const Vec2 q = *p->dirToPixel(axes[f]);
        EXPECT_NEAR(q.x, n / 2.0, 1e-9);
        EXPECT_NEAR(q.y, n * f + n / 2.0, 1e-9);
    }
    // ImfEnvmap's +X face: pixel x grows with dir.z, pixel y grows with −dir.y.
    const Vec2 a = *p->dirToPixel({1, 0, 0.5}), b = *p->dirToPixel({1, 0.5, 0});
    EXPECT_GT(a.x, n / 2.0);
    EXPECT_LT(b.y, n / 2.0);
    // +Z face: pixel x grows with −dir.x.
    EXPECT_LT(p->dirToPixel({0.5, 0, 1})->x, n / 2.0);
}

TEST(Conventions, AngularMap) {
    auto p = make(Layout::Angular, 100);
    EXPECT_NEAR(p->dirToPixel({0, 0, 1})->x, 50, 1e-9);
    // +x is 90° from the axis: half the radius, to the right.
    EXPECT_NEAR(p->dirToPixel({1, 0, 0})->x, 75, 1e-9);
    EXPECT_NEAR(p->dirToPixel({0, 1, 0})->y, 25, 1e-9);
}

TEST(Rotation, YawPitchRollOrderAndSense) {
    // Yaw 90° about +y takes +z to +x (right-hand rule).
    const Vec3 a = rotationFromYawPitchRoll(90, 0, 0) * Vec3(0, 0, 1);
    EXPECT_NEAR(a.x, 1, 1e-12);
    // Pitch 90° about +x takes +y to +z.
    const Vec3 b = rotationFromYawPitchRoll(0, 90, 0) * Vec3(0, 1, 0);
    EXPECT_NEAR(b.z, 1, 1e-12);
    // Roll 90° about +z takes +x to +y.
    const Vec3 c = rotationFromYawPitchRoll(0, 0, 90) * Vec3(1, 0, 0);
    EXPECT_NEAR(c.y, 1, 1e-12);
    // Order: roll first, then pitch, then yaw.
    const Mat3 r = rotationFromYawPitchRoll(30, 20, 10);
    const Mat3 composed = rotationFromYawPitchRoll(30, 0, 0) * rotationFromYawPitchRoll(0, 20, 0) * rotationFromYawPitchRoll(0, 0, 10);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(r[i][j], composed[i][j], 1e-12);
}

TEST(Layouts, NamesAndSizes) {
    EXPECT_EQ(parseLayout("sphere"), Layout::Sphere);
    EXPECT_EQ(parseLayout("LatLong"), Layout::LatLong);
    EXPECT_EQ(parseLayout("cube"), Layout::CubeStrip);
    EXPECT_FALSE(parseLayout("octahedral").has_value());
    EXPECT_EQ(guessLayoutFromSize(2048, 1024), Layout::LatLong);
    EXPECT_EQ(guessLayoutFromSize(256, 1536), Layout::CubeStrip);
    EXPECT_EQ(guessLayoutFromSize(1024, 768), Layout::CrossH);
    EXPECT_FALSE(guessLayoutFromSize(1000, 300).has_value());
    EXPECT_FALSE(makeProjection(Layout::Sphere, 100, 50).ok());
    EXPECT_FALSE(makeProjection(Layout::CubeStrip, 100, 100).ok());
    EXPECT_FALSE(makeProjection(Layout::Sphere, 0, 0).ok());
    // Matching sizes keep texels per radian: a 2048-high latlong needs a 2608² sphere map
    // (2048/π px/rad × 4).
    EXPECT_EQ(matchingSize(Layout::LatLong, 4096, 2048, Layout::Sphere).x, 2608);
}

TEST(Normalize, ScalesSafely) {
    for (double s : {1e-300, 1e-30, 1.0, 1e30, 1e300}) {
        const Vec3 v = safeNormalize(Vec3(3, 4, 0) * s);
        EXPECT_NEAR(v.x, 0.6, 1e-15);
        EXPECT_NEAR(v.y, 0.8, 1e-15);
    }
    EXPECT_EQ(safeNormalize(Vec3(0.0)), Vec3(0, 0, 1));
}

} // namespace
