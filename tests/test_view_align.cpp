// The rotation between two photos of one ball (view_align.h): the fit alone on synthetic
// directions (exact up to noise, robust to outliers, fails on nonsense), the yaw/pitch/roll
// convention, and feature matching on POV-Ray renders whose rotation is known:
//  - data/renders/venice_view{0,90}_fov30.jpg: the second camera turned +90° about the ball (+y);
//  - data/renders/venice_view150_fov30.jpg: turned +150° about +y;
//  - data/renders/venice_yaw60_elev30_fov30.jpg: a camera 60° round and 30° up, looking at the
//    ball (mirror_ball_lookat.pov, see data/renders/README.md).
// All: ball of radius 1 at distance 5, 30° horizontal field of view, 512² pixels. The fused maps
// are compared with the Venice source at half its size (tests/data/hdri), and at full size when
// SPHMAP_EXTRA_DATA names it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sphmap/detect.h"
#include "sphmap/io.h"
#include "sphmap/metrics.h"
#include "sphmap/mirror_ball.h"
#include "sphmap/view_align.h"
#include "test_support.h"

#include <opencv2/imgproc.hpp>

using namespace sphmap;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
const std::string kOwn = std::string(SPHMAP_SOURCE_DIR) + "/data/renders/";

Vec3 randomDir(std::mt19937_64& rng) {
    std::normal_distribution<double> n(0, 1);
    return safeNormalize(Vec3(n(rng), n(rng), n(rng)));
}

// A direction turned by a random small angle of RMS size sigma (radians) about a random axis
// orthogonal to it.
Vec3 jitter(const Vec3& d, double sigma, std::mt19937_64& rng) {
    std::normal_distribution<double> n(0, sigma / std::sqrt(2.0));
    const Vec3 a = safeNormalize(glm::cross(d, std::abs(d.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
    const Vec3 b = glm::cross(d, a);
    return safeNormalize(d + n(rng) * a + n(rng) * b);
}

// The angle of the rotation that takes `found` to `truth`.
double errorDeg(const Mat3& found, const Mat3& truth) { return rotationAngleDeg(glm::transpose(truth) * found); }

TEST(ViewAlign, YawPitchRollRoundTrip) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> yaw(-179, 179), pitch(-89, 89), roll(-179, 179);
    for (int i = 0; i < 500; ++i) {
        const Vec3 ypr(yaw(rng), pitch(rng), roll(rng));
        const Mat3 r = rotationFromYawPitchRoll(ypr.x, ypr.y, ypr.z);
        const Vec3 back = yawPitchRollFromRotation(r);
        // Double-precision trigonometry: 1e-9° is far above its rounding and far below anything that matters.
        EXPECT_NEAR(back.x, ypr.x, 1e-9);
        EXPECT_NEAR(back.y, ypr.y, 1e-9);
        EXPECT_NEAR(back.z, ypr.z, 1e-9);
        EXPECT_NEAR(rotationAngleDeg(r * glm::transpose(rotationFromYawPitchRoll(back.x, back.y, back.z))), 0.0, 1e-9);
    }
    // Gimbal lock: pitch ±90° — the angles differ, the rotation must not.
    for (double p : {90.0, -90.0}) {
        const Mat3 r = rotationFromYawPitchRoll(30, p, 20);
        const Vec3 b = yawPitchRollFromRotation(r);
        EXPECT_NEAR(b.y, p, 1e-6);
        EXPECT_NEAR(errorDeg(rotationFromYawPitchRoll(b.x, b.y, b.z), r), 0.0, 1e-6);
    }
    EXPECT_NEAR(rotationAngleDeg(rotationFromYawPitchRoll(90, 0, 0)), 90.0, 1e-12);
    EXPECT_NEAR(rotationAngleDeg(rotationFromYawPitchRoll(0, 0, 179.5)), 179.5, 1e-9);
}

TEST(ViewAlign, WahbaIsAProperRotationAndExact) {
    std::mt19937_64 rng(11);
    const Mat3 truth = rotationFromYawPitchRoll(37, -21, 164);
    std::vector<DirectionPair> pairs;
    for (int i = 0; i < 20; ++i) {
        const Vec3 b = randomDir(rng);
        pairs.push_back({truth * b, b});
    }
    const Mat3 r = wahbaRotation(pairs);
    EXPECT_NEAR(glm::determinant(r), 1.0, 1e-12);
    EXPECT_LT(errorDeg(r, truth), 1e-9);
    // Mirrored data: the best proper rotation, never a reflection.
    for (auto& p : pairs) p.second.x = -p.second.x;
    const Mat3 m = wahbaRotation(pairs);
    EXPECT_NEAR(glm::determinant(m), 1.0, 1e-12);
    // Nothing to fit, or garbage: identity, no NaN.
    EXPECT_EQ(wahbaRotation({}), Mat3(1.0));
    EXPECT_EQ(wahbaRotation({{Vec3(NAN, 0, 1), Vec3(0, 0, 1)}}), Mat3(1.0));
}

TEST(ViewAlign, FitRecoversARotationFromNoisyDirectionsWithOutliers) {
    std::mt19937_64 rng(3);
    const Mat3 truth = rotationFromYawPitchRoll(90, 12, -7);
    const double sigmaDeg = 0.3;  // about what matched features carry (see the render tests)
    std::vector<DirectionPair> pairs;
    std::vector<bool> good;
    for (int i = 0; i < 300; ++i) {
        const Vec3 b = randomDir(rng);
        if (i % 10 < 4) {  // 40 % outliers: unrelated directions
            pairs.push_back({randomDir(rng), b});
            good.push_back(false);
        } else {
            pairs.push_back({jitter(truth * b, sigmaDeg * kDeg, rng), jitter(b, 0.0, rng)});
            good.push_back(true);
        }
    }
    auto fit = fitRotation(pairs);
    ASSERT_TRUE(fit.ok()) << fit.message();
    const double err = errorDeg(fit->firstFromSecond, truth);
    size_t trueInliers = 0, falseInliers = 0;
    for (size_t i : fit->inlierIndices) (good[i] ? trueInliers : falseInliers)++;
    std::printf("synthetic: error %.4f°, inliers %zu (%zu outliers among them), rms %.3f°, spread %.1f°, confidence %.2f\n", err,
                fit->inliers, falseInliers, fit->rmsDeg, fit->spreadDeg, fit->confidence);
    // 180 good pairs with 0.3° of noise spread over the whole sphere: the least-squares rotation is
    // good to about 0.3°/√180 ≈ 0.02° per axis; 0.1° leaves a 5× margin.
    EXPECT_LT(err, 0.1);
    EXPECT_NEAR(glm::determinant(fit->firstFromSecond), 1.0, 1e-12);
    // The 1.5° threshold is 5σ: every good pair stays in; an unrelated direction lands within 1.5°
    // of its prediction with probability (1 − cos 1.5°)/2 = 1.7e-4, so of 120 at most 1 does.
    EXPECT_EQ(trueInliers, 180u);
    EXPECT_LE(falseInliers, 1u);
    EXPECT_NEAR(fit->rmsDeg, sigmaDeg, 0.1);  // the RMS of the noise (0.3°) within its sampling spread
    EXPECT_GT(fit->confidence, 0.9);

    // Without noise and outliers: exact.
    std::vector<DirectionPair> clean;
    for (size_t i = 0; i < pairs.size(); ++i)
        if (good[i]) clean.push_back({truth * pairs[i].second, pairs[i].second});
    auto exact = fitRotation(clean);
    ASSERT_TRUE(exact.ok());
    EXPECT_LT(errorDeg(exact->firstFromSecond, truth), 1e-9);
    EXPECT_LT(exact->rmsDeg, 1e-9);
}

TEST(ViewAlign, FitFailsClearlyWithoutAgreement) {
    std::mt19937_64 rng(5);
    std::vector<DirectionPair> pairs;
    for (int i = 0; i < 200; ++i) pairs.push_back({randomDir(rng), randomDir(rng)});
    auto fit = fitRotation(pairs);
    ASSERT_FALSE(fit.ok());
    EXPECT_NE(fit.message().find("agree on one rotation"), std::string::npos) << fit.message();
    EXPECT_NE(fit.message().find("of 200"), std::string::npos) << fit.message();
    // Too few pairs, and non-finite ones: a clear failure too.
    auto none = fitRotation({});
    ASSERT_FALSE(none.ok());
    EXPECT_NE(none.message().find("only 0 matched directions"), std::string::npos) << none.message();
    EXPECT_FALSE(fitRotation(std::vector<DirectionPair>(50, DirectionPair{Vec3(NAN), Vec3(0, 0, 1)})).ok());
}

// ---- the renders

PinholeCamera renderCamera() { return PinholeCamera{256.0 / std::tan(15 * kDeg), Vec2(256, 256)}; }

// POV-Ray's look_at camera at `location` looking at the origin (right = sky × dir, up = dir × right,
// in POV's coordinates), as the rotation view 1's frame ← this camera's frame. View 1 is the
// camera at <0, 0, −5>; the project frame is POV's with z flipped (+z toward the camera).
Mat3 povCameraRotation(const Vec3& location) {
    const Vec3 dir = glm::normalize(-location);
    const Vec3 right = glm::normalize(glm::cross(Vec3(0, 1, 0), dir));
    const Vec3 up = glm::cross(dir, right);
    const auto flip = [](const Vec3& v) { return Vec3(v.x, v.y, -v.z); };
    // Camera axes: +x right, +y up, +z out of the lens (−dir).
    return Mat3(flip(right), flip(up), flip(-dir));
}

Mat3 yawElevRotation(double yawDeg, double elevDeg) {
    const double y = yawDeg * kDeg, e = elevDeg * kDeg;
    return povCameraRotation(5.0 * Vec3(std::cos(e) * std::sin(y), std::sin(e), -std::cos(e) * std::cos(y)));
}

struct LoadedView {
    Image image;
    MirrorBallPhoto ball = MirrorBallPhoto::orthographic(1, 1, Vec2(0), 1);
};

// The view with its ball detected, or with the true cone (on axis, β = asin(1/5)).
LoadedView loadView(const std::string& file, bool trueCone = false) {
    auto img = readImage(kOwn + file);
    EXPECT_TRUE(img.ok()) << img.message();
    LoadedView v;
    if (!img.ok()) return v;
    v.image = img->image;
    if (trueCone) {
        v.ball = MirrorBallPhoto::perspective(512, 512, renderCamera(), BallCone{Vec3(0, 0, -1), std::asin(0.2)});
        return v;
    }
    auto det = detectBall(v.image);
    EXPECT_TRUE(det.ok()) << det.message();
    if (det.ok()) v.ball = MirrorBallPhoto::perspective(512, 512, renderCamera(), *coneFromOutline(det->outline, renderCamera()));
    return v;
}

Image rgbOnly(const Image& in) {
    Image out(in.width, in.height, 3);
    for (size_t p = 0; p < in.pixelCount(); ++p)
        for (int c = 0; c < 3; ++c) out.pixels[p * 3 + size_t(c)] = in.pixels[p * size_t(in.channels) + size_t(c)];
    return out;
}

// Whole-sphere relative RMSE of the views fused with view 2 at `secondToFirst` against the
// Venice source `venice` (rolled a quarter turn into the first camera's frame, clipped as the
// JPEGs clip).
double fusedError(const std::vector<const LoadedView*>& views, const std::vector<Mat3>& rotations, const std::string& venice) {
    auto src = readImage(venice);
    EXPECT_TRUE(src.ok()) << src.message();
    if (!src.ok()) return NAN;
    const Image& s = src->image;
    Image expected(s.width, s.height, 3);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
            for (int c = 0; c < 3; ++c) expected.at(x, y)[c] = std::min(1.0f, s.at((x + s.width / 4) % s.width, y)[c]);
    auto expProj = makeProjection(Layout::LatLong, s.width, s.height);
    auto ll = makeProjection(Layout::LatLong, 612, 306);
    std::vector<BallView> bv;
    for (size_t i = 0; i < views.size(); ++i) bv.push_back(BallView{&views[i]->image, &views[i]->ball, rotations[i]});
    auto fused = fuseViews(bv, **ll, ResampleOptions{});
    EXPECT_TRUE(fused.ok()) << fused.message();
    CompareOptions co;
    co.useAlpha = false;  // the whole sphere: what no view saw counts as black
    return compareMaps(rgbOnly(*fused), **ll, expected, **expProj, co).all.relRmse;
}

struct PairCase {
    const char* second;
    Mat3 truth;
    bool trueCone = false;  // use the second view's true cone instead of detecting its ball
};

// `maxRatio` bounds the fused map's error with the found rotation against that with the true one;
// `venice` is the source the fused maps are compared with.
void checkPair(const PairCase& pc, double maxErrorDeg, double maxRatio,
               const std::string& venice = test::testData("hdri/polyhaven_venice.hdr")) {
    const LoadedView a = loadView("venice_view0_fov30.jpg");
    const LoadedView b = loadView(pc.second, pc.trueCone);
    auto al = alignViews(AlignView{&a.image, &a.ball}, AlignView{&b.image, &b.ball});
    ASSERT_TRUE(al.ok()) << al.message();
    const Mat3& r = al->firstFromSecond;
    const double err = errorDeg(r, pc.truth);
    const Vec3 ypr = yawPitchRollFromRotation(r), tr = yawPitchRollFromRotation(pc.truth);
    // The views with the outlines the alignment refined.
    LoadedView a2 = a, b2 = b;
    a2.ball = MirrorBallPhoto::perspective(512, 512, renderCamera(), *coneFromOutline(al->outline1, renderCamera()));
    b2.ball = MirrorBallPhoto::perspective(512, 512, renderCamera(), *coneFromOutline(al->outline2, renderCamera()));
    const double eFound = fusedError({&a2, &b2}, {Mat3(1.0), r}, venice);
    const double eTrue = fusedError({&a, &b}, {Mat3(1.0), pc.truth}, venice);
    const double eA = fusedError({&a}, {Mat3(1.0)}, venice);
    const double eB = fusedError({&b}, {pc.truth}, venice);
    std::printf("%s: found %.3f,%.3f,%.3f (truth %.3f,%.3f,%.3f), error %.3f°; features %zu/%zu, matches %zu, inliers %zu, "
                "rms %.3f°, spread %.1f°, confidence %.2f\n",
                pc.second, ypr.x, ypr.y, ypr.z, tr.x, tr.y, tr.z, err, al->features1, al->features2, al->matches, al->fit.inliers,
                al->fit.rmsDeg, al->fit.spreadDeg, al->fit.confidence);
    const auto shift = [](const BallOutline& from, const BallOutline& to) {
        char b[96];
        std::snprintf(b, sizeof b, "centre %+.2f,%+.2f r %+.2f px", to.center.x - from.center.x, to.center.y - from.center.y,
                      to.meanRadius() - from.meanRadius());
        return std::string(b);
    };
    std::printf("  outlines %s: view 1 %s, view 2 %s (rigid rms %.3f°)\n", al->outlinesRefined ? "refined" : "kept",
                shift(a.ball.outline(), al->outline1).c_str(), shift(b.ball.outline(), al->outline2).c_str(), al->rigidRmsDeg);
    std::printf("  whole-sphere relative RMSE: fused with the found rotation %.4f, with the true one %.4f; view 0 alone %.4f, "
                "second alone %.4f\n",
                eFound, eTrue, eA, eB);
    // The rotation alone (no outline refinement), for comparison.
    AlignOptions rigidOnly;
    rigidOnly.refineOutlines = false;
    auto rigid = alignViews(AlignView{&a.image, &a.ball}, AlignView{&b.image, &b.ball}, rigidOnly);
    ASSERT_TRUE(rigid.ok()) << rigid.message();
    std::printf("  rotation alone: error %.3f°, fused %.4f\n", errorDeg(rigid->firstFromSecond, pc.truth),
                fusedError({&a, &b}, {Mat3(1.0), rigid->firstFromSecond}, venice));
    // Refinement brings detected outlines nearer the truth (circle of 195.0 px at 256, 256): RMS
    // over centre x, y and radius of both views.
    const auto outlineRms = [](const BallOutline& o1, const BallOutline& o2) {
        double s = 0;
        for (const BallOutline* o : {&o1, &o2})
            s += std::pow(o->center.x - 256, 2) + std::pow(o->center.y - 256, 2) + std::pow(o->meanRadius() - 195, 2);
        return std::sqrt(s / 6);
    };
    const double before = outlineRms(a.ball.outline(), b.ball.outline()), after = outlineRms(al->outline1, al->outline2);
    std::printf("  outline error (RMS of centre and radius, both views): detected %.3f px, refined %.3f px\n", before, after);
    // Measured 0.238 → 0.094 px (90° pair), 0.271 → 0.077 px (150° pair); 0.02 px of margin
    // for pairs where it gains little (0.329 → 0.321 px on a 120° pair with σ = 0.5 px).
    if (!pc.trueCone) EXPECT_LT(after, before + 0.02);
    EXPECT_NEAR(glm::determinant(r), 1.0, 1e-12);
    EXPECT_LT(err, maxErrorDeg);
    // Measured 94, 61 and 90 inliers (of 97, 66 and 94 matches); 40 still fixes a rotation well.
    EXPECT_GE(al->fit.inliers, 40u);
    // "As good as the true rotation (with the detected outlines)": the rotations differ by
    // 0.1–0.2°, a third of a texel (0.59°) of the 612-wide latlong. Against the full-size source
    // measured 0.99× (90° pair), 1.04× (60/30 pair) and 0.92× (150° pair) of its error, 5 %
    // allowed. Against the half-size one (the default) 0.98×, 1.13×, 0.81×: the full-size
    // source's detail, which the 612-wide map cannot hold, is an error common to both that hides
    // part of the difference (a rotation 0.4° off costs the 60/30 pair +26 % here, +8 % there).
    // 5 % allowed there too, 20 % on the 60/30 pair, whose second view's true cone gives way to a
    // refined outline 0.15 px off.
    EXPECT_LT(eFound, maxRatio * eTrue);
    EXPECT_LT(eFound, eA);
    EXPECT_LT(eFound, eB);
}

// Measured rotation errors with outline refinement: 0.09° (90° pair), 0.16° (60/30 pair), 0.20°
// (150° pair); without it 0.32°, 0.22°, 0.70° (the detected circles are off by up to 0.4 px).
// 0.6° is 3× the largest.
TEST(ViewAlign, RendersNinetyDegreesApart) { checkPair({"venice_view90_fov30.jpg", rotationFromYawPitchRoll(90, 0, 0)}, 0.6, 1.05); }

TEST(ViewAlign, RendersSixtyRoundThirtyUp) {
    // detectBall is not sure of this ball (confidence 0.17: the reflected pavement meets the
    // pavement behind the ball along most of the rim), so this case takes its true cone.
    checkPair({"venice_yaw60_elev30_fov30.jpg", yawElevRotation(60, 30), true}, 0.6, 1.2);
}

TEST(ViewAlign, RendersHundredFiftyDegreesApart) {
    // The views overlap only 75°–125° from each front, where the sphere map is 2–6× anisotropic.
    checkPair({"venice_view150_fov30.jpg", rotationFromYawPitchRoll(150, 0, 0)}, 0.6, 1.05);
}

TEST(ViewAlignFullSize, RendersAgainstTheFullSizeSource) {
    SPHMAP_NEEDS_EXTRA_DATA();
    const std::string venice = test::extraData("hdri/polyhaven_venice.hdr");
    checkPair({"venice_view90_fov30.jpg", rotationFromYawPitchRoll(90, 0, 0)}, 0.6, 1.05, venice);
    checkPair({"venice_yaw60_elev30_fov30.jpg", yawElevRotation(60, 30), true}, 0.6, 1.05, venice);
    checkPair({"venice_view150_fov30.jpg", rotationFromYawPitchRoll(150, 0, 0)}, 0.6, 1.05, venice);
}

TEST(ViewAlign, BigBallsAreMatchedOnAReducedPhoto) {
    // The 90° pair scaled 2× (R = 390 px) with faces capped at 250 texels: the photo is reduced 2×
    // before unwrapping (the path a 12 MP photo takes with the default cap).
    const auto scaled = [](const std::string& file) {
        auto img = readImage(kOwn + file);
        EXPECT_TRUE(img.ok());
        const Image& s = img->image;
        cv::Mat src(s.height, s.width, CV_32FC3, const_cast<float*>(s.pixels.data())), dst;
        cv::resize(src, dst, cv::Size(2 * s.width, 2 * s.height), 0, 0, cv::INTER_LINEAR);
        Image out(dst.cols, dst.rows, 3);
        std::copy(dst.ptr<float>(), dst.ptr<float>() + out.pixels.size(), out.pixels.begin());
        return out;
    };
    const Image a = scaled("venice_view0_fov30.jpg"), b = scaled("venice_view90_fov30.jpg");
    const PinholeCamera cam{512.0 / std::tan(15 * kDeg), Vec2(512, 512)};
    auto da = detectBall(a), db = detectBall(b);
    ASSERT_TRUE(da.ok() && db.ok());
    const auto ballA = MirrorBallPhoto::perspective(1024, 1024, cam, *coneFromOutline(da->outline, cam));
    const auto ballB = MirrorBallPhoto::perspective(1024, 1024, cam, *coneFromOutline(db->outline, cam));
    AlignOptions o;
    o.maxFaceSize = 250;  // 81 texels per radian against the ball centre's 195 photo pixels: reduced 2×
    auto al = alignViews(AlignView{&a, &ballA}, AlignView{&b, &ballB}, o);
    ASSERT_TRUE(al.ok()) << al.message();
    const double err = errorDeg(al->firstFromSecond, rotationFromYawPitchRoll(90, 0, 0));
    std::printf("2× scaled, faces of 250: error %.3f°, %zu inliers of %zu matches\n", err, al->fit.inliers, al->matches);
    EXPECT_LT(err, 0.6);  // measured 0.25° (a face texel is 0.7° here, 0.39° at the pair's own size): the pairs' bound
    EXPECT_GE(al->fit.inliers, 40u);
}

TEST(ViewAlign, TruthOfTheLookAtCameraMatchesTheYawConvention) {
    // The POV-Ray camera turned 90° about the ball is rotationFromYawPitchRoll(90, 0, 0) (the
    // existing fusion tests use that); the elevated camera looks down: pitch −30° after yaw 60°.
    EXPECT_LT(errorDeg(yawElevRotation(90, 0), rotationFromYawPitchRoll(90, 0, 0)), 1e-9);
    EXPECT_LT(errorDeg(yawElevRotation(60, 30), rotationFromYawPitchRoll(60, -30, 0)), 1e-9);
}

TEST(ViewAlign, UnrelatedImagesFailClearly) {
    // The Venice render against a real photo of a ball in another place (data/gene_miller.jpg,
    // its field of view guessed): both have features, but no rotation they agree on.
    const LoadedView a = loadView("venice_view0_fov30.jpg");
    auto other = readImage(std::string(SPHMAP_SOURCE_DIR) + "/data/gene_miller.jpg");
    ASSERT_TRUE(other.ok());
    auto det = detectBall(other->image);
    ASSERT_TRUE(det.ok()) << det.message();
    const PinholeCamera cam{1536.0 / 2 / std::tan(25 * kDeg), Vec2(768, 512)};
    const auto cone = coneFromOutline(det->outline, cam);
    ASSERT_TRUE(cone.has_value());
    const auto ball = MirrorBallPhoto::perspective(other->image.width, other->image.height, cam, *cone);
    auto al = alignViews(AlignView{&a.image, &a.ball}, AlignView{&other->image, &ball});
    ASSERT_FALSE(al.ok());
    std::printf("unrelated: %s\n", al.message().c_str());
    EXPECT_NE(al.message().find("the views may not overlap"), std::string::npos) << al.message();
    // An empty view: a message, not a crash.
    auto empty = alignViews(AlignView{&a.image, &a.ball}, AlignView{});
    ASSERT_FALSE(empty.ok());
    EXPECT_NE(empty.message().find("empty"), std::string::npos);
}

} // namespace
