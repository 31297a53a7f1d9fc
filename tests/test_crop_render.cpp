// crop against POV-Ray renders with a known answer: a perfect mirror sphere of radius 1 at
// distance 5 from a pinhole camera with a 30° horizontal field of view, 512² pixels, so
// f = 955.4 px, β = 11.537°, silhouette radius 195.0 px at (256, 256).
//  - data/renders/{venice,kerner}_persp_povray.exr: real environments; the expected
//    latlong is the source rolled a quarter turn (see data/renders/README.md). The sources are
//    the reduced copies of tests/data (Venice half size, Kerner a quarter), the full-size ones
//    when SPHMAP_EXTRA_DATA names them.
//  - data/renders/direction_k5_fov30.exr (made with data/renders/direction_ball.pov, same
//    camera): each pixel holds the direction its ray ends in, so errors come out in degrees.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "sphmap/detect.h"
#include "sphmap/io.h"
#include "sphmap/metrics.h"
#include "sphmap/mirror_ball.h"
#include "sphmap/resample.h"
#include "test_support.h"

using namespace sphmap;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
const std::string kOwn = std::string(SPHMAP_SOURCE_DIR) + "/data/renders/";

PinholeCamera trueCamera() { return PinholeCamera{256.0 / std::tan(15 * kDeg), Vec2(256, 256)}; }
BallCone trueCone() { return BallCone{Vec3(0, 0, -1), std::asin(0.2)}; }

double angleBetween(const Vec3& a, const Vec3& b) { return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)); }

// The direction a pixel of the direction-encoding render holds, in the project's frame
// (POV-Ray is left-handed with z away from the camera: flip z).
Vec3 decode(const float* v) {
    return safeNormalize(Vec3((v[0] - 0.5) / 0.45, (v[1] - 0.5) / 0.45, -(v[2] - 0.5) / 0.45));
}

// POV-Ray's camera basis for `look_at` (right = sky × direction, up = direction × right), and a
// world direction (POV coordinates) in the project's camera frame: (d·right, d·up, −d·direction).
struct PovCamera {
    Vec3 right, up, dir;
    explicit PovCamera(const Vec3& lookDir) {
        dir = glm::normalize(lookDir);
        right = glm::normalize(glm::cross(Vec3(0, 1, 0), dir));
        up = glm::cross(dir, right);
    }
    Vec3 toCamera(const Vec3& w) const { return Vec3(glm::dot(w, right), glm::dot(w, up), -glm::dot(w, dir)); }
    Vec3 decode(const float* v) const {
        return safeNormalize(toCamera(Vec3((v[0] - 0.5) / 0.45, (v[1] - 0.5) / 0.45, (v[2] - 0.5) / 0.45)));
    }
};

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    const size_t i = std::min(v.size() - 1, size_t(q * double(v.size())));
    std::nth_element(v.begin(), v.begin() + long(i), v.end());
    return v[i];
}

struct DirErrors {
    double medianDeg = 0, p95Deg = 0, predictedMedianDeg = 0;
    size_t count = 0;
};

// Crops the direction render with `ball` to a latlong and compares each texel's value with the
// texel's own direction, over directions within 150° of +z.
DirErrors latlongDirectionErrors(const Image& render, const MirrorBallPhoto& ball, Filter filter, int height,
                                 const PovCamera& pov = PovCamera(Vec3(0, 0, 1))) {
    auto ll = makeProjection(Layout::LatLong, 2 * height, height);
    ResampleOptions ro;
    ro.filter = filter;
    ro.addAlpha = true;
    auto out = resample(render, ball, **ll, ro);
    EXPECT_TRUE(out.ok()) << out.message();
    std::vector<double> err, predicted;
    const double beta = std::asin(0.2);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < 2 * height; ++x) {
            const Vec3 d = *(*ll)->pixelToDir(Vec2(x + 0.5, y + 0.5));
            // θ from the direction the ball's centre reflects (+z on the axis).
            const double theta = angleBetween(d, ball.towardCamera());
            if (theta > 150 * kDeg) continue;
            const float* v = out->at(x, y);
            if (out->channels == 4 && v[3] < 1.0f) continue;
            err.push_back(angleBetween(pov.decode(v), d) / kDeg);
            // docs/design.md, mirror-ball geometry: the orthographic model is off by about
            // ρ·β, ρ = sin(θ/2) the normalised image radius where direction θ appears.
            predicted.push_back(std::sin(0.5 * theta) * beta / kDeg);
        }
    DirErrors e;
    e.count = err.size();
    e.medianDeg = percentile(err, 0.5);
    e.p95Deg = percentile(err, 0.95);
    e.predictedMedianDeg = percentile(predicted, 0.5);
    return e;
}

TEST(CropRender, DetectsTheSilhouette) {
    const double R = 256.0 * std::tan(std::asin(0.2)) / std::tan(15 * kDeg);  // 195.02 px
    // The target is 0.1 px. With the rim model's circle through the 0.6-quantile of its
    // edge points (docs/crop.md) measured on the EXR renders 0.064 and 0.088 px on the centre,
    // 0.071 and 0.100 px short on the radius (the median-like fit before: 0.14 / 0.085 px, 0.31 /
    // 0.21 px short); on the sRGB JPEG views of Venice (data/renders, the same camera and ball,
    // seen from the front and from 90° round) 0.10 and 0.22 px, 0.02 and 0.11 px short. The
    // quantile was chosen on the two EXR renders and the centre moves by ±0.05 px with it: the
    // bounds are the measured figures plus ~50 %, not the target.
    struct Case {
        std::string path;
        double maxCentre, maxRadius;
    };
    for (const Case& c : {Case{kOwn + "venice_persp_povray.exr", 0.15, 0.15}, Case{kOwn + "kerner_persp_povray.exr", 0.15, 0.15},
                          Case{kOwn + "venice_view0_fov30.jpg", 0.15, 0.1}, Case{kOwn + "venice_view90_fov30.jpg", 0.33, 0.17}}) {
        auto in = readImage(c.path);
        ASSERT_TRUE(in.ok()) << in.message();
        auto det = detectBall(in->image);
        ASSERT_TRUE(det.ok()) << det.message();
        const double dc = glm::length(det->outline.center - Vec2(256, 256));
        const double dr = det->outline.meanRadius() - R;
        std::printf("%s: centre (%.3f, %.3f) off by %.3f px, radius %.3f (%+.3f px), confidence %.2f\n",
                    c.path.substr(c.path.rfind('/') + 1).c_str(), det->outline.center.x, det->outline.center.y, dc,
                    det->outline.meanRadius(), dr, det->confidence);
        EXPECT_GT(det->confidence, 0.8);
        EXPECT_LT(dc, c.maxCentre);
        EXPECT_LT(std::abs(dr), c.maxRadius);
    }
}

TEST(CropRender, DetectsTheSilhouetteOfASmoothEnvironmentToATenthOfAPixel) {
    // The direction-encoding render: the same camera and ball, but an environment whose value
    // changes smoothly with direction, so the reflection just inside the rim follows the
    // square-root law of the rim model exactly (docs/crop.md). Here the 0.1 px is met.
    auto in = readImage(kOwn + "direction_k5_fov30.exr");
    ASSERT_TRUE(in.ok()) << in.message();
    auto det = detectBall(in->image);
    ASSERT_TRUE(det.ok()) << det.message();
    const double R = 256.0 * std::tan(std::asin(0.2)) / std::tan(15 * kDeg);  // 195.02 px
    const double dc = glm::length(det->outline.center - Vec2(256, 256)), dr = det->outline.meanRadius() - R;
    std::printf("direction render: centre off %.3f px, radius %+.3f px, rim blur %.2f px, confidence %.2f\n", dc, dr,
                det->rimBlurPx, det->confidence);
    EXPECT_GT(det->confidence, 0.8);
    // Measured 0.007 px and +0.033 px (+0.021 px before the quantile fit); the bound is the
    // issue's target.
    EXPECT_LT(dc, 0.1);
    EXPECT_LT(std::abs(dr), 0.1);
}

TEST(CropRender, RimModelOnSyntheticEdges) {
    // Discs at a fractional centre, each pixel the average of 16×16 sub-samples (a box, as a
    // sensor or POV-Ray's antialiasing integrates): a plain step, and a mirror-like rim that is
    // continuous with the background and rises as √depth inside (the rim model's own shape).
    const Vec2 c(256.3, 255.8);
    const double R = 180.0;
    for (int kind = 0; kind < 2; ++kind) {
        Image img(512, 512, 3, 0.0f);
        for (int y = 0; y < 512; ++y)
            for (int x = 0; x < 512; ++x) {
                double acc = 0;
                for (int j = 0; j < 16; ++j)
                    for (int i = 0; i < 16; ++i) {
                        const Vec2 q(x + (i + 0.5) / 16, y + (j + 0.5) / 16);
                        const double r = glm::length(q - c), phi = std::atan2(q.y - c.y, q.x - c.x);
                        const double bg = 0.3 + 0.1 * std::sin(3 * phi);
                        acc += r >= R ? bg : kind == 0 ? 0.7 : bg + 0.3 * std::sqrt((R - r) / 10) * (1 + 0.5 * std::sin(5 * phi));
                    }
                for (int ch = 0; ch < 3; ++ch) img.at(x, y)[ch] = float(acc / 256);
            }
        auto det = detectBall(img);
        ASSERT_TRUE(det.ok()) << det.message();
        const double dc = glm::length(det->outline.center - c), dr = det->outline.meanRadius() - R;
        std::printf("synthetic %s: centre off %.3f px, radius %+.3f px\n", kind == 0 ? "step" : "√ rim", dc, dr);
        // Measured: step 0.005 px / +0.091 px (the model blurs with a Gaussian, the pixel is a
        // box; +0.084 px before the quantile fit), √ rim 0.005 px / +0.017 px (+0.011). Bounds: the 0.1 px on the centre, and on the
        // radius 0.12 px for the step (measured + 50 %), 0.05 px for the rim.
        EXPECT_LT(dc, 0.1);
        EXPECT_LT(std::abs(dr), kind == 0 ? 0.12 : 0.05);
    }
}

TEST(CropRender, CameraModelPixelErrors) {
    // The model alone, no resampling: every render pixel within 150° of +z against the
    // model's direction averaged over the pixel (the render is antialiased: 8×8 sub-samples).
    auto in = readImage(kOwn + "direction_k5_fov30.exr");
    ASSERT_TRUE(in.ok()) << in.message();
    const auto ball = MirrorBallPhoto::perspective(512, 512, trueCamera(), trueCone());
    std::vector<double> err;
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 512; ++x) {
            Vec3 sum(0.0);
            int n = 0;
            for (int j = 0; j < 8; ++j)
                for (int i = 0; i < 8; ++i)
                    if (auto d = ball.pixelToDir(Vec2(x + (i + 0.5) / 8, y + (j + 0.5) / 8))) {
                        sum += *d;
                        ++n;
                    }
            if (n < 64) continue;  // pixels on the silhouette mix ball and background
            const Vec3 model = safeNormalize(sum);
            if (angleBetween(model, Vec3(0, 0, 1)) > 150 * kDeg) continue;
            err.push_back(angleBetween(decode(in->image.at(x, y)), model) / kDeg);
        }
    const double med = percentile(err, 0.5), p95 = percentile(err, 0.95);
    std::printf("model vs render, %zu pixels within 150° of +z: median %.4f°, p95 %.4f°\n", err.size(), med, p95);
    // The render stores half floats: 0.5 + 0.45·d quantised to 2^-11 → up to 0.06° per pixel.
    // The model is exact, so only that quantisation and POV-Ray's adaptive antialiasing remain:
    // well inside the 0.1° / 0.3°.
    EXPECT_LT(med, 0.1);
    EXPECT_LT(p95, 0.3);
    EXPECT_GT(err.size(), 80000u);
}

TEST(CropRender, LatlongDirectionErrorsPerspectiveVsOrthographic) {
    auto in = readImage(kOwn + "direction_k5_fov30.exr");
    ASSERT_TRUE(in.ok()) << in.message();
    const auto exact = MirrorBallPhoto::perspective(512, 512, trueCamera(), trueCone());
    const auto ortho = MirrorBallPhoto::orthographic(512, 512, Vec2(256, 256), 195.0);
    // Height π·R/2 ≈ 306: the size crop picks for this ball.
    const DirErrors e = latlongDirectionErrors(in->image, exact, Filter::Area, 306);
    const DirErrors eb = latlongDirectionErrors(in->image, exact, Filter::Bicubic, 306);
    const DirErrors eo = latlongDirectionErrors(in->image, ortho, Filter::Area, 306);
    std::printf("latlong 612×306, true circle, within 150° of +z:\n");
    std::printf("  perspective, area:    median %.4f°  p95 %.4f°  (%zu texels)\n", e.medianDeg, e.p95Deg, e.count);
    std::printf("  perspective, bicubic: median %.4f°  p95 %.4f°\n", eb.medianDeg, eb.p95Deg);
    std::printf("  orthographic, area:   median %.4f°  p95 %.4f°  (predicted median ρ·β = %.4f°)\n", eo.medianDeg,
                eo.p95Deg, eo.predictedMedianDeg);
    // Targets of the issue.
    EXPECT_LT(e.medianDeg, 0.1);
    EXPECT_LT(e.p95Deg, 0.3);
    // The orthographic model is worse by about what docs/design.md (mirror-ball geometry)
    // predicts (ρ·β; the ratio measured in test_mirror_ball is 0.8–0.97 at k = 5).
    EXPECT_GT(eo.medianDeg, 10 * e.medianDeg);
    EXPECT_GT(eo.medianDeg / eo.predictedMedianDeg, 0.6);
    EXPECT_LT(eo.medianDeg / eo.predictedMedianDeg, 1.2);
}

TEST(CropRender, LatlongDirectionErrorsWithTheDetectedCircle) {
    // The circle found on the Venice render (same camera and ball) applied to the direction render.
    auto venice = readImage(kOwn + "venice_persp_povray.exr");
    auto in = readImage(kOwn + "direction_k5_fov30.exr");
    ASSERT_TRUE(venice.ok() && in.ok());
    auto det = detectBall(venice->image);
    ASSERT_TRUE(det.ok());
    const auto cone = coneFromOutline(det->outline, trueCamera());
    ASSERT_TRUE(cone.has_value());
    const auto ball = MirrorBallPhoto::perspective(512, 512, trueCamera(), *cone);
    const DirErrors e = latlongDirectionErrors(in->image, ball, Filter::Area, 306);
    std::printf("latlong, detected circle (r %.3f): median %.4f°  p95 %.4f°\n", det->outline.meanRadius(), e.medianDeg,
                e.p95Deg);
    // The targets are 0.1° median and 0.3° p95. Measured 0.051° / 0.170° (radius 0.07 px
    // short; before the quantile fit 0.20° / 0.62° with the radius 0.31 px short): a radius δρ
    // short moves θ by 2ρ/sqrt(1−ρ²)·δρ, 0.3° at ρ = 0.9 for 0.3 px. The bounds are the targets
    // (measured + 60–75 %).
    EXPECT_LT(e.medianDeg, 0.1);
    EXPECT_LT(e.p95Deg, 0.3);
}

TEST(CropRender, OffAxisBallThroughTheEllipse) {
    // data/renders/direction_offaxis_fov50.exr and venice_offaxis_fov50.jpg (the Venice
    // environment, sRGB JPEG q92): direction_ball.pov / mirror_ball.pov with FOV=50 DIST=6
    // LX=1.0 LY=-0.6: the camera looks 11.0° beside the ball (β = 9.59°, f = 549.0 px).
    auto photo = readImage(kOwn + "venice_offaxis_fov50.jpg");
    auto dirs = readImage(kOwn + "direction_offaxis_fov50.exr");
    ASSERT_TRUE(photo.ok() && dirs.ok());
    const PovCamera pov(Vec3(1.0, -0.6, 6.0));
    const PinholeCamera cam{256.0 / std::tan(25 * kDeg), Vec2(256, 256)};
    const BallCone truth{safeNormalize(pov.toCamera(Vec3(0, 0, 6))), std::asin(1.0 / 6)};
    const BallOutline trueOutline = outlineFromCone(truth, cam);
    DetectOptions eo;
    eo.ellipse = true;
    auto ell = detectBall(photo->image, eo);
    auto circ = detectBall(photo->image);
    ASSERT_TRUE(ell.ok() && circ.ok());
    std::printf("off-axis silhouette: true centre (%.2f, %.2f) axes %.2f/%.2f; ellipse (%.2f, %.2f) %.2f/%.2f conf %.2f; circle r %.2f\n",
                trueOutline.center.x, trueOutline.center.y, trueOutline.semiMajor, trueOutline.semiMinor,
                ell->outline.center.x, ell->outline.center.y, ell->outline.semiMajor, ell->outline.semiMinor, ell->confidence,
                circ->outline.meanRadius());
    EXPECT_GT(ell->confidence, 0.8);
    // Measured 0.05 px on the centre, 0.01 / 0.05 px short on the axes (0.045 px, 0.07 / 0.13 px
    // before the axes were grown by the rim points' 0.6-quantile). Bounds: the 0.1 px.
    EXPECT_LT(glm::length(ell->outline.center - trueOutline.center), 0.1);
    EXPECT_NEAR(ell->outline.semiMajor, trueOutline.semiMajor, 0.1);
    EXPECT_NEAR(ell->outline.semiMinor, trueOutline.semiMinor, 0.1);
    const auto coneE = coneFromOutline(ell->outline, cam), coneC = coneFromOutline(circ->outline, cam);
    ASSERT_TRUE(coneE && coneC);
    std::printf("  cone: true axis off %.3f°, k %.4f; from ellipse off %.3f° k %.4f; from circle off %.3f° k %.4f\n",
                angleBetween(truth.axis, Vec3(0, 0, -1)) / kDeg, truth.distance(), angleBetween(coneE->axis, truth.axis) / kDeg,
                coneE->distance(), angleBetween(coneC->axis, truth.axis) / kDeg, coneC->distance());
    const auto exact = MirrorBallPhoto::perspective(512, 512, cam, truth);
    const DirErrors et = latlongDirectionErrors(dirs->image, exact, Filter::Area, 150, pov);
    const DirErrors ee = latlongDirectionErrors(dirs->image, MirrorBallPhoto::perspective(512, 512, cam, *coneE), Filter::Area, 150, pov);
    const DirErrors ec = latlongDirectionErrors(dirs->image, MirrorBallPhoto::perspective(512, 512, cam, *coneC), Filter::Area, 150, pov);
    const DirErrors eo2 = latlongDirectionErrors(dirs->image, MirrorBallPhoto::orthographic(512, 512, circ->outline.center, circ->outline.meanRadius()),
                                                 Filter::Area, 150, pov);
    std::printf("  latlong 300×150 within 150°: true cone median %.4f° p95 %.4f°; ellipse %.4f°/%.4f°; circle %.4f°/%.4f°; "
                "orthographic %.3f°/%.3f°\n",
                et.medianDeg, et.p95Deg, ee.medianDeg, ee.p95Deg, ec.medianDeg, ec.p95Deg, eo2.medianDeg, eo2.p95Deg);
    // The exact model with the true cone meets the targets off the axis too.
    EXPECT_LT(et.medianDeg, 0.1);
    EXPECT_LT(et.p95Deg, 0.3);
    // The detected ellipse meets the targets here: measured 0.067° median, 0.151° p95
    // (0.084°, 0.266° before the quantile).
    EXPECT_LT(ee.medianDeg, 0.1);
    EXPECT_LT(ee.p95Deg, 0.3);
    // The cone from the ellipse beats the cone from a circle (measured 0.067° vs 1.17° median).
    EXPECT_LT(ee.medianDeg, ec.medianDeg);
    EXPECT_LT(eo2.medianDeg, 20.0);
    EXPECT_GT(eo2.medianDeg, 5 * ee.medianDeg);

    // With the true field of view the detector fits the cone itself (what `crop --hfov 50`
    // does): three parameters instead of the free ellipse's five. The targets: 0.1 px on
    // the outline, 0.1° median and 0.3° p95 of direction error within 150°.
    DetectOptions co;
    co.camera = cam;
    auto cone = detectBall(photo->image, co);
    ASSERT_TRUE(cone.ok()) << cone.message();
    const auto coneK = coneFromOutline(cone->outline, cam);
    ASSERT_TRUE(coneK);
    const DirErrors ek = latlongDirectionErrors(dirs->image, MirrorBallPhoto::perspective(512, 512, cam, *coneK), Filter::Area, 150, pov);
    std::printf("  cone fit: centre off %.3f px, axes %+.3f / %+.3f px, confidence %.2f; latlong median %.4f° p95 %.4f°\n",
                glm::length(cone->outline.center - trueOutline.center), cone->outline.semiMajor - trueOutline.semiMajor,
                cone->outline.semiMinor - trueOutline.semiMinor, cone->confidence, ek.medianDeg, ek.p95Deg);
    EXPECT_GT(cone->confidence, 0.8);
    EXPECT_LT(glm::length(cone->outline.center - trueOutline.center), 0.1);
    EXPECT_NEAR(cone->outline.meanRadius(), trueOutline.meanRadius(), 0.1);
    EXPECT_LT(ek.medianDeg, 0.1);
    EXPECT_LT(ek.p95Deg, 0.3);
}

// The source latlong rolled so that it is what the on-axis camera's ball shows (README rule).
Image rolledSource(const std::string& source) {
    auto src = readImage(source);
    EXPECT_TRUE(src.ok()) << src.message();
    if (!src.ok()) return Image();
    const Image& s = src->image;
    Image expected(s.width, s.height, 3);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x)
            for (int c = 0; c < 3; ++c) expected.at(x, y)[c] = s.at((x + s.width / 4) % s.width, y)[c];
    return expected;
}

Image rgbOnly(const Image& in) {
    Image out(in.width, in.height, 3);
    for (size_t p = 0; p < in.pixelCount(); ++p)
        for (int c = 0; c < 3; ++c) out.pixels[p * 3 + size_t(c)] = in.pixels[p * size_t(in.channels) + size_t(c)];
    return out;
}

// data/renders/venice_view{0,90}_fov30.jpg: the Venice ball seen from the standard camera and
// from one turned 90° about the ball (+y); sRGB JPEGs of the POV-Ray renders. `venice` is the
// source environment they are compared with.
void twoViewsFuse(const std::string& venice) {
    auto a = readImage(kOwn + "venice_view0_fov30.jpg");
    auto b = readImage(kOwn + "venice_view90_fov30.jpg");
    ASSERT_TRUE(a.ok() && b.ok());
    auto da = detectBall(a->image), db = detectBall(b->image);
    ASSERT_TRUE(da.ok() && db.ok());
    const auto ballA = MirrorBallPhoto::perspective(512, 512, trueCamera(), *coneFromOutline(da->outline, trueCamera()));
    const auto ballB = MirrorBallPhoto::perspective(512, 512, trueCamera(), *coneFromOutline(db->outline, trueCamera()));
    // Camera 2 sits at +x of the ball looking toward −x: its frame is the first one turned +90° about +y.
    const Mat3 worldFromB = rotationFromYawPitchRoll(90, 0, 0);
    auto ll = makeProjection(Layout::LatLong, 612, 306);
    ResampleOptions ro;
    FuseStats fs;
    auto fused = fuseViews({BallView{&a->image, &ballA, Mat3(1.0)}, BallView{&b->image, &ballB, worldFromB}}, **ll, ro, &fs);
    auto onlyA = fuseViews({BallView{&a->image, &ballA, Mat3(1.0)}}, **ll, ro);
    auto onlyB = fuseViews({BallView{&b->image, &ballB, worldFromB}}, **ll, ro);
    ASSERT_TRUE(fused.ok() && onlyA.ok() && onlyB.ok()) << fused.message();
    Image expected = rolledSource(venice);
    ASSERT_FALSE(expected.pixels.empty()) << venice;
    // The views are 8-bit: compare with the source clipped as the JPEGs clip it.
    for (auto& v : expected.pixels) v = std::min(v, 1.0f);
    auto expProj = makeProjection(Layout::LatLong, expected.width, expected.height);
    CompareOptions co;
    co.useAlpha = false;  // the whole sphere: what a view did not see counts as black
    const auto ef = compareMaps(rgbOnly(*fused), **ll, expected, **expProj, co);
    const auto ea = compareMaps(rgbOnly(*onlyA), **ll, expected, **expProj, co);
    const auto eb = compareMaps(rgbOnly(*onlyB), **ll, expected, **expProj, co);
    std::printf("two views: whole-sphere relative RMSE fused %.4f, view 0 alone %.4f, view 90 alone %.4f; rim band %.4f / %.4f / "
                "%.4f; uncovered texels %zu\n",
                ef.all.relRmse, ea.all.relRmse, eb.all.relRmse, ef.rim.relRmse, ea.rim.relRmse, eb.rim.relRmse, fs.uncovered);
    EXPECT_EQ(fs.uncovered, 0u);  // no blind cone left
    EXPECT_LT(ef.all.relRmse, ea.all.relRmse);
    EXPECT_LT(ef.all.relRmse, eb.all.relRmse);
}

TEST(CropRender, TwoViewsNinetyDegreesApartFuse) { twoViewsFuse(test::testData("hdri/polyhaven_venice.hdr")); }

TEST(CropRenderFullSize, TwoViewsNinetyDegreesApartFuse) {
    SPHMAP_NEEDS_EXTRA_DATA();
    twoViewsFuse(test::extraData("hdri/polyhaven_venice.hdr"));
}

// The renders unwrapped with the detected circle, perspective and orthographic, against their
// sources (`dataDir`/hdri/polyhaven_venice.hdr and openexr/KernerEnvLatLong.exr).
void realEnvironmentsBetterThanOrthographic(const std::string& dataDir) {
    for (const auto& [render, source] : {std::pair<std::string, std::string>{"venice_persp_povray.exr", "hdri/polyhaven_venice.hdr"},
                                         {"kerner_persp_povray.exr", "openexr/KernerEnvLatLong.exr"}}) {
        auto in = readImage(kOwn + render);
        auto src = readImage(dataDir + source);
        ASSERT_TRUE(in.ok() && src.ok()) << in.message() << src.message();
        // expected(u, v) = source((u + 0.25) mod 1, v): roll the source left by a quarter.
        const Image& s = src->image;
        Image expected(s.width, s.height, 3);
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x)
                for (int c = 0; c < 3; ++c) expected.at(x, y)[c] = s.at((x + s.width / 4) % s.width, y)[c];
        auto expProj = makeProjection(Layout::LatLong, s.width, s.height);
        auto det = detectBall(in->image);
        ASSERT_TRUE(det.ok());
        const auto exact = MirrorBallPhoto::perspective(512, 512, trueCamera(), *coneFromOutline(det->outline, trueCamera()));
        const auto ortho = MirrorBallPhoto::orthographic(512, 512, det->outline.center, det->outline.meanRadius());
        auto ll = makeProjection(Layout::LatLong, 612, 306);
        ResampleOptions ro;
        ro.filter = Filter::Area;
        ro.addAlpha = true;
        auto a = resample(in->image, exact, **ll, ro);
        auto b = resample(in->image, ortho, **ll, ro);
        ASSERT_TRUE(a.ok() && b.ok());
        const CompareResult ea = compareMaps(*a, **ll, expected, **expProj);
        const CompareResult eb = compareMaps(*b, **ll, expected, **expProj);
        std::printf("%s: relative RMSE front %.4f all %.4f (perspective) vs front %.4f all %.4f (orthographic)\n",
                    render.c_str(), ea.front.relRmse, ea.all.relRmse, eb.front.relRmse, eb.all.relRmse);
        EXPECT_LT(ea.front.relRmse, eb.front.relRmse);
        EXPECT_LT(ea.all.relRmse, eb.all.relRmse);
    }
}

TEST(CropRender, RealEnvironmentsMatchTheSourceBetterThanOrthographic) {
    realEnvironmentsBetterThanOrthographic(test::testData(""));
}

TEST(CropRenderFullSize, RealEnvironmentsMatchTheSourceBetterThanOrthographic) {
    SPHMAP_NEEDS_EXTRA_DATA();
    realEnvironmentsBetterThanOrthographic(test::extraDataDir() + "/");
}

} // namespace
