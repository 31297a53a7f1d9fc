// sphmap crop: a photo of a mirror ball (or its brackets) → an environment map in any layout.
// Find the ball (or take --circle / --ellipse), model the camera (exact perspective when the
// focal length is known, orthographic otherwise), and resample through MirrorBallPhoto.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <sstream>

#include "command.h"
#include "sphmap/detect.h"
#include "sphmap/merge.h"
#include "sphmap/mirror_ball.h"
#include "sphmap/resample.h"
#include "sphmap/view_align.h"

namespace sphmap::cli {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
// The diagonal of a 36 × 24 mm frame: "35 mm equivalent" focal lengths are defined on it.
constexpr double kFullFrameDiagonalMm = 43.2666;

struct CropArgs {
    std::vector<std::string> inputs;
    std::string output, to = "latlong", size, filter = "bilinear", rotate, circle, ellipse, fit = "auto";
    std::string debugOverlay, principalPoint, times, rotate2;
    double hfovDeg = 0, focalPx = 0, focalMm = 0, sensorMm = 0, distance = 0, ballDiameter = 0;
    double minConfidence = 0.5;
    int candidate = 0;
    bool orthographic = false, json = false, align = false;
    InputOptions in;
    OutputOptions out;
};

/// A number for the notes on stderr, `prec` decimals ("null" when not finite).
std::string num(double v, int prec = 4) {
    if (!std::isfinite(v)) return "null";
    char b[64];
    std::snprintf(b, sizeof b, "%.*f", prec, v);
    return b;
}

/// The detector's candidates, best first, for --json.
Json candidatesJson(const BallDetection& det) {
    Json list = Json::array();
    for (const auto& [outline, score] : det.candidates)
        list.push_back(Json{{"center", {rounded(outline.center.x, 4), rounded(outline.center.y, 4)}},
                            {"radius", rounded(outline.meanRadius(), 4)},
                            {"semi_axes", {rounded(outline.semiMajor, 4), rounded(outline.semiMinor, 4)}},
                            {"angle_deg", rounded(outline.angleRad / kDeg, 3)},
                            {"score", rounded(score, 4)}});
    return list;
}

/// --fit: true for an ellipse.
enum class FitKind { Auto, Cone, Circle, Ellipse };
FitKind fitOption(const std::string& fit) {
    return choiceOption<FitKind>(fit, "--fit", "fit",
                                 {{"auto", FitKind::Auto}, {"cone", FitKind::Cone}, {"circle", FitKind::Circle}, {"ellipse", FitKind::Ellipse}});
}

/// --times for n brackets.
std::vector<double> timesOption(const std::string& text, size_t n) {
    return listOption(text, "--times",
                      {.allowed = "t1,t2,... exposure times in seconds, one per bracket (" + std::to_string(n) + ")",
                       .minCount = n,
                       .maxCount = n,
                       .item = positiveItem,
                       .itemWhat = "a positive number of seconds"});
}

/// --circle, --ellipse, --principal-point: `count` numbers.
std::vector<double> numbersOption(const std::string& text, const std::string& option, size_t count, const std::string& allowed) {
    return listOption(text, option, {.allowed = allowed, .minCount = count, .maxCount = count});
}

// Loads the photo, or merges the brackets into one.
LoadedImage loadPhotos(const CropArgs& a, const std::string& cmd) {
    if (a.inputs.size() == 1) return loadInput(a.inputs[0], a.in, cmd);
    std::vector<Image> brackets;
    std::vector<double> times;
    LoadedImage first;
    const std::vector<double> given = a.times.empty() ? std::vector<double>{} : timesOption(a.times, a.inputs.size());
    for (size_t i = 0; i < a.inputs.size(); ++i) {
        ReadOptions ro{.colorSpace = "linear", .maxPixels = a.in.maxPixels};
        auto r = readImage(a.inputs[i], ro);
        if (!r) throw RuntimeError(r.message());
        if (r->info.bitsPerSample != 8)
            throw UsageError("several inputs are merged as 8-bit brackets, but " + a.inputs[i] + " has " +
                             std::to_string(r->info.bitsPerSample) + "-bit samples (merge HDRs yourself, or crop one)");
        if (!given.empty()) times.push_back(given[i]);
        else if (r->info.exposureTime) times.push_back(*r->info.exposureTime);
        else throw UsageError("no exposure time in " + a.inputs[i] + " (EXIF ExposureTime): give --times t1,t2,...");
        if (i == 0) first = *r;
        brackets.push_back(std::move(r->image));
    }
    MergeOptions mo;
    mo.align = a.align;
    mo.reporter = makeReporter(cmd);
    auto merged = mergeBrackets(brackets, times, mo);
    if (!merged) throw RuntimeError(merged.message());
    if (merged->misaligned && !a.align)
        throw RuntimeError(std::to_string(merged->misaligned) +
                           " bracket(s) are shifted against the middle exposure by more than 1 px; add --align");
    note(cmd, "merged " + std::to_string(a.inputs.size()) + " brackets (sRGB response)");
    first.image = std::move(merged->hdr);
    first.info.colorSpaceApplied = "linear";
    return first;
}

// Two photos of one ball, the second camera turned by --rotate-2 against the first (or by the
// rotation alignViews finds): each view found and modelled on its own, then fused (fuseViews)
// into the first camera's frame.

// Two inputs without --rotate-2 are brackets when they say so (--times, --align, or EXIF exposure
// times that differ); otherwise they are two views of one ball.
bool twoViewsOfOneBall(const CropArgs& a) {
    if (a.inputs.size() != 2 || !a.rotate2.empty() || !a.times.empty() || a.align) return false;
    const auto i1 = readImageInfo(a.inputs[0]), i2 = readImageInfo(a.inputs[1]);
    if (!i1 || !i2) return false;  // loading reports the problem
    const auto t1 = i1->exposureTime, t2 = i2->exposureTime;
    if (!t1 || !t2 || !(*t1 > 0) || !(*t2 > 0)) return true;
    return std::abs(*t1 - *t2) <= 0.01 * std::max(*t1, *t2);  // one exposure: not a bracket
}

// The output size a ball of pixel radius R supports (a sphere map of 2R, in the layout `to`),
// unless --size gave one.
glm::ivec2 outputSize(double R, const std::optional<glm::ivec2>& size, Layout to) {
    const int n = std::max(8, int(std::lround(2 * R)));
    return size ? *size : matchingSize(Layout::Sphere, n, n, to);
}

ResampleOptions resampleOptions(Filter filter, const Mat3& rotation, const std::string& cmd) {
    ResampleOptions ro;
    ro.filter = filter;
    ro.sourceFromDest = glm::transpose(rotation);  // --rotate turns the environment, as in convert
    ro.threads = globals().threads;
    ro.reporter = makeReporter(cmd);
    return ro;
}

int runFusion(const CropArgs& a, Layout to, Filter filter, const Mat3& rotation, const std::optional<glm::ivec2>& size) {
    const std::string cmd = "crop";
    if (a.inputs.size() != 2) throw UsageError("--rotate-2 fuses exactly two photos, got " + std::to_string(a.inputs.size()));
    // Two photos taken as views without being asked: say so, and how to merge them instead.
    const std::string asViews = a.rotate2.empty() ? " (two photos without an exposure bracket are two views of one ball; "
                                                    "for brackets give --times)" : "";
    if (!a.circle.empty() || !a.ellipse.empty())
        throw UsageError("--circle/--ellipse apply to one photo; fusion detects each ball" + asViews);
    if (a.orthographic || a.distance > 0)
        throw UsageError("fusion needs the focal length: --hfov, --focal-px or --focal-mm/--sensor-mm" + asViews);
    const bool findRotation = a.rotate2.empty() || a.rotate2 == "auto";
    if (a.rotate2.empty())
        note(cmd, "two photos, not an exposure bracket (no --times, EXIF exposure times missing or equal): fusing them as two "
                  "views of one ball");
    const std::vector<double> r2v =
        findRotation ? std::vector<double>{0, 0, 0}
                     : listOption(a.rotate2, "--rotate-2", {.allowed = "yaw,pitch,roll in degrees, or auto", .minCount = 3, .maxCount = 3});
    const std::optional<Vec3> r2 = Vec3(r2v[0], r2v[1], r2v[2]);
    std::vector<LoadedImage> photos;
    std::vector<MirrorBallPhoto> balls;
    Json json{{"views", Json::array()}};
    for (size_t i = 0; i < 2; ++i) {
        photos.push_back(loadInput(a.inputs[i], a.in, cmd));
        const Image& img = photos.back().image;
        PinholeCamera cam{0, Vec2(0.5 * img.width, 0.5 * img.height)};
        if (a.hfovDeg > 0) cam.focalPx = 0.5 * img.width / std::tan(0.5 * a.hfovDeg * kDeg);
        else if (a.focalPx > 0) cam.focalPx = a.focalPx;
        else if (a.focalMm > 0) cam.focalPx = a.focalMm / a.sensorMm * img.width;
        else if (photos.back().info.focalLength35mm && *photos.back().info.focalLength35mm > 0)
            cam.focalPx = *photos.back().info.focalLength35mm / kFullFrameDiagonalMm * std::hypot(double(img.width), double(img.height));
        else throw UsageError("fusion needs the focal length (--hfov, --focal-px, --focal-mm/--sensor-mm or EXIF) (" + a.inputs[i] + ")" + asViews);
        DetectOptions dopt;
        const FitKind fit = fitOption(a.fit);
        dopt.ellipse = fit == FitKind::Ellipse;
        if (fit == FitKind::Auto || fit == FitKind::Cone) dopt.camera = cam;
        dopt.reporter = makeReporter(cmd);
        auto det = detectBall(img, dopt);
        if (!det) throw RuntimeError(det.message() + " (" + a.inputs[i] + ")");
        if (det->confidence < a.minConfidence)
            throw RuntimeError("not sure where the ball is (confidence " + num(det->confidence, 2) + ") (" + a.inputs[i] +
                               "); crop the photos one by one with --circle and --debug-overlay");
        auto cone = coneFromOutline(det->outline, cam);
        if (!cone) throw RuntimeError("the outline and focal length give no cone (" + a.inputs[i] + ")");
        balls.push_back(MirrorBallPhoto::perspective(img.width, img.height, cam, *cone));
        json["views"].push_back(Json{{"input", a.inputs[i]},
                                     {"center", {rounded(det->outline.center.x, 4), rounded(det->outline.center.y, 4)}},
                                     {"radius", rounded(det->outline.meanRadius(), 4)},
                                     {"confidence", rounded(det->confidence, 3)},
                                     {"candidates", candidatesJson(*det)}});
    }
    const double R = std::max(balls[0].outline().meanRadius(), balls[1].outline().meanRadius());
    const glm::ivec2 outSize = outputSize(R, size, to);
    auto dstProj = makeProjection(to, outSize.x, outSize.y);
    if (!dstProj) throw UsageError("--size: " + dstProj.message());
    const ResampleOptions ro = resampleOptions(filter, rotation, cmd);
    FuseStats fs;
    Mat3 worldFromSecond = rotationFromYawPitchRoll(r2->x, r2->y, r2->z);
    Json rotation2 = Json::object();
    if (findRotation) {
        const auto t0 = std::chrono::steady_clock::now();
        AlignOptions ao;
        ao.threads = globals().threads;
        ao.reporter = makeReporter(cmd);
        auto al = alignViews(AlignView{&photos[0].image, &balls[0]}, AlignView{&photos[1].image, &balls[1]}, ao);
        if (!al)
            throw RuntimeError(al.message() + " (" + a.inputs[0] + ", " + a.inputs[1] +
                               "); give the second camera's rotation with --rotate-2 yaw,pitch,roll");
        const double alignS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        worldFromSecond = al->firstFromSecond;
        const Vec3 ypr = yawPitchRollFromRotation(worldFromSecond);
        const RotationFit& f = al->fit;
        note(cmd, "found the second camera's rotation: --rotate-2 " + num(ypr.x, 2) + "," + num(ypr.y, 2) + "," + num(ypr.z, 2) + " (" +
                      std::to_string(f.inliers) + " of " + std::to_string(al->matches) + " feature matches agree, RMS residual " +
                      num(f.rmsDeg, 3) + "°, confidence " + num(f.confidence, 2) + ", " + num(alignS, 2) + " s)");
        // The matches also refine both outlines: fuse with those.
        std::string moved;
        Json movedJson = Json::array();
        if (al->outlinesRefined) {
            const BallOutline* refined[2] = {&al->outline1, &al->outline2};
            for (size_t i = 0; i < 2; ++i) {
                const BallOutline& o = balls[i].outline();
                const Vec3 shift(refined[i]->center.x - o.center.x, refined[i]->center.y - o.center.y,
                                 refined[i]->meanRadius() - o.meanRadius());
                moved += (i ? ", " : "") + std::string("[") + num(shift.x, 3) + ", " + num(shift.y, 3) + ", " + num(shift.z, 3) + "]";
                movedJson.push_back(Json::array({rounded(shift.x, 3), rounded(shift.y, 3), rounded(shift.z, 3)}));
                auto cone = coneFromOutline(*refined[i], balls[i].camera());
                if (!cone) throw RuntimeError("the refined outline gives no cone (" + a.inputs[i] + ")");
                balls[i] = MirrorBallPhoto::perspective(balls[i].width(), balls[i].height(), balls[i].camera(), *cone);
            }
            note(cmd, "outlines refined by the matches: centre and radius moved by " + moved + " px");
        }
        if (f.confidence < 0.5)
            warn(cmd, "the found rotation rests on few or clustered matches (confidence " + num(f.confidence, 2) +
                          "): check the fused map, or give --rotate-2 yaw,pitch,roll");
        rotation2 = Json{{"source", "found"},
                         {"yaw_pitch_roll_deg", {rounded(ypr.x, 4), rounded(ypr.y, 4), rounded(ypr.z, 4)}},
                         {"angle_deg", rounded(rotationAngleDeg(worldFromSecond), 4)},
                         {"features", {al->features1, al->features2}},
                         {"matches", al->matches},
                         {"inliers", f.inliers},
                         {"rms_deg", rounded(f.rmsDeg, 4)},
                         {"spread_deg", rounded(f.spreadDeg, 2)},
                         {"confidence", rounded(f.confidence, 3)},
                         {"rigid_rms_deg", rounded(al->rigidRmsDeg, 4)},
                         {"outlines_refined", al->outlinesRefined}};
        if (al->outlinesRefined) rotation2["outline_shift_px"] = movedJson;
        rotation2["time_s"] = rounded(alignS, 3);
    } else {
        rotation2 = Json{{"source", "--rotate-2"}, {"yaw_pitch_roll_deg", {rounded(r2->x, 4), rounded(r2->y, 4), rounded(r2->z, 4)}}};
    }
    json["rotation_2"] = std::move(rotation2);
    auto fused = fuseViews({BallView{&photos[0].image, &balls[0], Mat3(1.0)}, BallView{&photos[1].image, &balls[1], worldFromSecond}},
                           **dstProj, ro, &fs);
    if (!fused) throw RuntimeError(fused.message());
    writeOutput(a.output, *fused, to, a.out, a.inputs, cmd);
    note(cmd, "fused 2 views → " + std::string(layoutName(to)) + " " + std::to_string(outSize.x) + "×" + std::to_string(outSize.y) +
                  ", " + std::to_string(fs.uncovered) + " texels seen by neither → " + a.output);
    json["uncovered_texels"] = fs.uncovered;
    json["output"] = Json{{"path", a.output}, {"width", outSize.x}, {"height", outSize.y}};
    if (a.json) printJson(json);
    return kExitOk;
}

int runCrop(const CropArgs& a) {
    const std::string cmd = "crop";
    const Layout to = layoutOption(a.to, "--to");
    const Filter filter = filterOption(a.filter, "--filter");
    const Mat3 rotation = rotationOption(a.rotate, "--rotate");
    const std::optional<glm::ivec2> size = sizeOption(a.size, to, "--size");
    // Camera options: at most one way to give the focal length.
    const int focalWays = (a.hfovDeg > 0) + (a.focalPx > 0) + (a.focalMm > 0) + (a.distance > 0);
    if (focalWays > 1)
        throw UsageError("give the camera one way only: --hfov, --focal-px, --focal-mm with --sensor-mm, or --distance with --ball-diameter");
    if ((a.focalMm > 0) != (a.sensorMm > 0)) throw UsageError("--focal-mm and --sensor-mm go together (sensor width in mm)");
    if ((a.distance > 0) != (a.ballDiameter > 0)) throw UsageError("--distance and --ball-diameter go together (same unit)");
    if (a.distance > 0 && a.ballDiameter >= 2 * a.distance)
        throw UsageError("--ball-diameter must be less than twice --distance (the distance is to the ball's centre)");
    if (a.orthographic && focalWays) throw UsageError("--orthographic ignores the camera: drop --hfov/--focal-*/--distance");
    if (!a.circle.empty() && !a.ellipse.empty()) throw UsageError("give --circle or --ellipse, not both");
    const FitKind fit = fitOption(a.fit);
    if (a.candidate > 0 && (!a.circle.empty() || !a.ellipse.empty())) throw UsageError("--candidate picks a detected outline: drop --circle/--ellipse");
    checkInputOptions(a.in);  // before the bracket path, which reads the files itself
    if (a.inputs.size() > 1 && !a.times.empty()) timesOption(a.times, a.inputs.size());

    if (!a.rotate2.empty() || twoViewsOfOneBall(a)) return runFusion(a, to, filter, rotation, size);
    const auto t0 = std::chrono::steady_clock::now();
    LoadedImage loaded = loadPhotos(a, cmd);
    const Image& photo = loaded.image;
    const int W = photo.width, H = photo.height;

    // ---- the camera, where the focal length is known without the ball (--distance needs its radius)
    PinholeCamera cam;
    cam.principalPoint = Vec2(0.5 * W, 0.5 * H);
    if (!a.principalPoint.empty()) {
        const auto v = numbersOption(a.principalPoint, "--principal-point", 2, "x,y in pixels");
        cam.principalPoint = Vec2(v[0], v[1]);
    }
    std::string focalSource;
    if (a.hfovDeg > 0) {
        if (a.hfovDeg >= 179) throw UsageError("--hfov must be below 179 degrees");
        cam.focalPx = 0.5 * W / std::tan(0.5 * a.hfovDeg * kDeg);
        focalSource = "--hfov";
    } else if (a.focalPx > 0) {
        cam.focalPx = a.focalPx;
        focalSource = "--focal-px";
    } else if (a.focalMm > 0) {
        cam.focalPx = a.focalMm / a.sensorMm * W;
        focalSource = "--focal-mm/--sensor-mm";
    } else if (!a.orthographic && a.distance <= 0 && loaded.info.focalLength35mm && *loaded.info.focalLength35mm > 0) {
        cam.focalPx = *loaded.info.focalLength35mm / kFullFrameDiagonalMm * std::hypot(double(W), double(H));
        focalSource = "EXIF FocalLengthIn35mmFilm";
    }
    if (fit == FitKind::Cone && !(cam.focalPx > 0))
        throw UsageError("--fit cone needs the focal length (--hfov, --focal-px, --focal-mm with --sensor-mm, or EXIF)");
    // The cone (the exact silhouette) wherever the focal length is known, unless asked otherwise.
    const bool fitCone = cam.focalPx > 0 && !a.orthographic && (fit == FitKind::Auto || fit == FitKind::Cone);

    // ---- the ball's outline
    BallDetection det;
    // A given outline must meet the photo (its bounding box overlaps the image).
    const auto checkInFrame = [&](const char* option, Vec2 c, double r) {
        if (c.x + r <= 0 || c.y + r <= 0 || c.x - r >= W || c.y - r >= H)
            throw UsageError(std::string(option) + ": the outline lies wholly outside the " + std::to_string(W) + "×" +
                             std::to_string(H) + " photo (" + a.inputs[0] + ")");
    };
    bool detected = false;
    if (!a.circle.empty()) {
        const auto v = numbersOption(a.circle, "--circle", 3, "cx,cy,r in pixels");
        if (!(v[2] > 0)) throw UsageError("--circle: the radius must be positive");
        checkInFrame("--circle", Vec2(v[0], v[1]), v[2]);
        det.outline = BallOutline::circle(Vec2(v[0], v[1]), v[2]);
        det.confidence = 1;
    } else if (!a.ellipse.empty()) {
        const auto v = numbersOption(a.ellipse, "--ellipse", 5, "cx,cy,a,b,angle (pixels, degrees)");
        if (!(v[2] > 0) || !(v[3] > 0)) throw UsageError("--ellipse cx,cy,a,b,angle: the semi-axes must be positive");
        checkInFrame("--ellipse", Vec2(v[0], v[1]), std::max(v[2], v[3]));
        det.outline = BallOutline{Vec2(v[0], v[1]), std::max(v[2], v[3]), std::min(v[2], v[3]),
                                  (v[2] >= v[3] ? v[4] : v[4] + 90) * kDeg};
        det.confidence = 1;
    } else {
        DetectOptions dopt;
        dopt.ellipse = fit == FitKind::Ellipse;
        if (fitCone) dopt.camera = cam;
        dopt.reporter = makeReporter(cmd);
        auto r = detectBall(photo, dopt);
        if (!r) throw RuntimeError(r.message() + " (" + a.inputs[0] + ")");
        det = std::move(*r);
        detected = true;
        if (a.candidate > 0) {
            // The user's pick among the candidates: refined from it, and taken whatever its confidence.
            if (size_t(a.candidate) > det.candidates.size())
                throw UsageError("--candidate " + std::to_string(a.candidate) + ": the detection named " +
                                 std::to_string(det.candidates.size()) + " candidate(s) (" + a.inputs[0] + ")");
            dopt.initial = det.candidates[size_t(a.candidate - 1)].first;
            auto picked = detectBall(photo, dopt);
            if (!picked) throw RuntimeError(picked.message() + " (" + a.inputs[0] + ", --candidate " + std::to_string(a.candidate) + ")");
            auto named = det.candidates;
            det = std::move(*picked);
            det.candidates = std::move(named);
            note(cmd, "took candidate " + std::to_string(a.candidate) + " (confidence " + num(det.confidence, 2) + ")");
        }
    }
    const auto tDetect = std::chrono::steady_clock::now();
    if (!a.debugOverlay.empty()) {
        for (const auto& in : a.inputs)
            if (sameFile(in, a.debugOverlay)) throw UsageError("--debug-overlay would overwrite the input " + in);
        if (Status s = writeImage(a.debugOverlay, detectionOverlay(photo, det)); !s) throw RuntimeError(s.message());
        note(cmd, "debug overlay → " + a.debugOverlay);
    }
    const BallOutline& o = det.outline;
    if (detected && a.candidate == 0 && det.confidence < a.minConfidence) {
        std::string why;
        for (const auto& d : det.doubts) why += (why.empty() ? "" : "; ") + d;
        char buf[256];
        std::snprintf(buf, sizeof buf, "not sure where the ball is (confidence %.2f < %.2f)", det.confidence, a.minConfidence);
        std::string named;
        for (size_t k = 0; k < det.candidates.size() && k < 3; ++k) {
            const BallOutline& c = det.candidates[k].first;
            char line[160];
            std::snprintf(line, sizeof line, "%s%zu: centre %.1f,%.1f radius %.1f (score %.2f)", k ? "; " : "", k + 1, c.center.x, c.center.y,
                          c.meanRadius(), det.candidates[k].second);
            named += line;
        }
        throw RuntimeError(std::string(buf) + (why.empty() ? "" : ": " + why) + " (" + a.inputs[0] + "). Candidates: " + named +
                           ". Take one with --candidate N (--debug-overlay draws them numbered), or give --circle cx,cy,r");
    }

    // ---- the camera from the ball's size
    if (a.distance > 0) {
        // sin β = (B/2)/D, and on the axis tan β = R/f.
        const double beta = std::asin(0.5 * a.ballDiameter / a.distance);
        cam.focalPx = o.meanRadius() / std::tan(beta);
        focalSource = "--distance/--ball-diameter";
    }
    std::optional<MirrorBallPhoto> ball;
    if (cam.focalPx > 0 && !a.orthographic) {
        auto cone = coneFromOutline(o, cam);
        if (!cone) throw UsageError("the outline and focal length give no cone (" + focalSource + ")");
        ball = MirrorBallPhoto::perspective(W, H, cam, *cone);
    } else {
        if (!a.orthographic)
            warn(cmd, "no focal length (--hfov, --focal-px, --focal-mm with --sensor-mm, --distance with --ball-diameter, or "
                      "EXIF): using the orthographic model, whose directions are off by about ρ·β (β the ball's angular "
                      "radius from the camera, ρ the normalised image radius): β at the rim, e.g. 2.9° for a 100 mm ball at "
                      "1 m, 11.5° at 5 radii");
        if (!o.isCircle()) warn(cmd, "an ellipse without a focal length: using its mean radius as a circle");
        ball = MirrorBallPhoto::orthographic(W, H, o.center, o.meanRadius());
    }

    // ---- resample
    const double R = o.meanRadius();
    const glm::ivec2 outSize = outputSize(R, size, to);
    auto dstProj = makeProjection(to, outSize.x, outSize.y);
    if (!dstProj) throw UsageError("--size: " + dstProj.message());
    ResampleOptions ro = resampleOptions(filter, rotation, cmd);
    ro.addAlpha = true;
    ResampleStats stats;
    auto result = resample(photo, *ball, **dstProj, ro, &stats);
    if (!result) throw RuntimeError(result.message());
    const auto tResample = std::chrono::steady_clock::now();
    writeOutput(a.output, *result, to, a.out, a.inputs, cmd);

    const double beta = ball->blindConeHalfAngle();
    const double detectS = std::chrono::duration<double>(tDetect - t0).count();
    const double unwarpS = std::chrono::duration<double>(tResample - tDetect).count();
    char line[512];
    std::snprintf(line, sizeof line, "ball at (%.2f, %.2f) r %.2f px, confidence %.2f; %s; blind cone %.2f° (%zu texels) → %s %d×%d, %.2f s",
                  o.center.x, o.center.y, R, det.confidence, ball->describe().c_str(), beta / kDeg, stats.emptyTexels,
                  std::string(layoutName(to)).c_str(), outSize.x, outSize.y, detectS + unwarpS);
    note(cmd, std::string(line) + " → " + a.output);

    if (a.json) {
        Json j{{"input", a.inputs[0]}};
        if (a.inputs.size() > 1) j["brackets"] = a.inputs.size();
        j["width"] = W;
        j["height"] = H;
        j["center"] = {rounded(o.center.x, 4), rounded(o.center.y, 4)};
        j["radius"] = rounded(R, 4);
        j["semi_axes"] = {rounded(o.semiMajor, 4), rounded(o.semiMinor, 4)};
        j["axis_angle_deg"] = rounded(o.angleRad / kDeg, 3);
        j["confidence"] = rounded(det.confidence, 3);
        j["outline_source"] = detected ? (fitCone ? "detected cone" : fit == FitKind::Ellipse ? "detected ellipse" : "detected circle")
                                       : (a.circle.empty() ? "--ellipse" : "--circle");
        if (detected)
            j["detection"] = Json{{"inlier_fraction", rounded(det.inlierFraction, 3)},
                                  {"frame_coverage", rounded(det.frameCoverage, 3)},
                                  {"largest_gap_deg", rounded(det.largestGapDeg, 1)},
                                  {"residual_rms_px", rounded(det.residualRmsPx, 3)},
                                  {"edge_points", det.edges.size()},
                                  {"doubts", det.doubts}};
        // The detector's candidates, best first (empty for a given --circle / --ellipse).
        j["candidates"] = candidatesJson(det);
        Json camera{{"model", ball->model() == BallModel::Perspective ? "perspective" : "orthographic"}};
        if (ball->model() == BallModel::Perspective) {
            const Vec3 ax = ball->cone().axis;
            camera["focal_px"] = rounded(cam.focalPx, 3);
            camera["focal_source"] = focalSource;
            camera["principal_point"] = {rounded(cam.principalPoint.x, 2), rounded(cam.principalPoint.y, 2)};
            camera["hfov_deg"] = rounded(2 * std::atan(0.5 * W / cam.focalPx) / kDeg, 3);
            camera["ball_axis"] = {rounded(ax.x, 6), rounded(ax.y, 6), rounded(ax.z, 6)};
            camera["off_axis_deg"] = rounded(std::acos(std::clamp(-ax.z, -1.0, 1.0)) / kDeg, 3);
            camera["ball_distance_radii"] = rounded(ball->cone().distance(), 4);
        }
        j["camera"] = std::move(camera);
        j["blind_cone"] = Json{{"half_angle_deg", rounded(beta / kDeg, 4)},
                               {"solid_angle_sr", rounded(2 * kPi * (1 - std::cos(beta)), 5)},
                               {"texels", stats.emptyTexels}};
        // Sampling: a ball of R px carries about R·π/360 photo pixels per degree at its centre
        // (dθ = 2 dρ/R there); a latlong wider than π·R only interpolates.
        const double texelsPerDeg = layoutResolution(to, outSize.x, outSize.y) /
                                    (to == Layout::LatLong ? 180.0 : to == Layout::Sphere ? 720.0 / kPi : to == Layout::Angular ? 360.0 : 90.0);
        j["sampling"] = Json{{"photo_px_per_deg_center", rounded(R * kPi / 360, 3)},
                             {"useful_latlong_width", int(std::lround(kPi * R))},
                             {"output_texels_per_deg", rounded(texelsPerDeg, 3)}};
        j["output"] = Json{{"path", a.output},
                           {"layout", std::string(layoutName(to))},
                           {"width", outSize.x},
                           {"height", outSize.y},
                           {"filter", std::string(filterName(filter))}};
        j["timing_s"] = Json{{"load_detect", rounded(detectS, 3)}, {"unwarp", rounded(unwarpS, 3)}};
        printJson(j);
    }
    return kExitOk;
}

std::function<int()> setupCrop(CLI::App& app) {
    auto a = std::make_shared<CropArgs>();
    app.add_option("photos", a->inputs, "Photo of the mirror ball (JPEG/PNG/TIFF/EXR/HDR), its 8-bit brackets (merged first), or two views of it (fused)")
        ->required();
    app.add_option("-o,--output", a->output, "Output map (the format follows the extension)")->required();
    app.add_option("--to", a->to, "Output layout: " + layoutNameList())->capture_default_str();
    app.add_option("--size", a->size, "Output size: N or WxH (default: what the ball's pixel radius R supports, ≈ π·R wide for latlong)");
    app.add_option("--filter", a->filter,
                   "Filter: " + filterNameList() + " (area integrates each output texel's footprint: better when the output is "
                   "much coarser than the ball, and slower)")
        ->capture_default_str();
    app.add_option("--rotate", a->rotate, "Rotate the environment by yaw,pitch,roll degrees (to level it)");
    app.add_option("--circle", a->circle, "The ball's outline cx,cy,r in pixels (origin top-left, pixel centres at +0.5): no detection");
    app.add_option("--ellipse", a->ellipse, "The ball's outline cx,cy,a,b,angle (semi-axes px, major-axis angle in degrees, clockwise from +x)");
    app.add_option("--fit", a->fit,
                   "Detected outline: auto (cone where the focal length is known, else circle), cone (the exact perspective "
                   "silhouette of the ball: its direction and angular radius), circle, or ellipse (free)")
        ->capture_default_str();
    app.add_option("--candidate", a->candidate,
                   "Take candidate N of the detection (1 = its choice; a refusal names the best 3, --debug-overlay draws them)")
        ->check(CLI::PositiveNumber);
    app.add_option("--min-confidence", a->minConfidence, "Refuse a detected ball below this confidence (0-1)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    app.add_option("--debug-overlay", a->debugOverlay, "Write the photo with the fitted outline (green) and edge points (yellow inliers, red outliers)");
    app.add_option("--hfov", a->hfovDeg, "Horizontal field of view of the photo, degrees")->check(CLI::PositiveNumber);
    app.add_option("--focal-px", a->focalPx, "Focal length in pixels")->check(CLI::PositiveNumber);
    app.add_option("--focal-mm", a->focalMm, "Focal length in mm (with --sensor-mm)")->check(CLI::PositiveNumber);
    app.add_option("--sensor-mm", a->sensorMm, "Sensor width in mm (with --focal-mm)")->check(CLI::PositiveNumber);
    app.add_option("--distance", a->distance, "Distance from the lens to the ball's centre (with --ball-diameter, same unit)")->check(CLI::PositiveNumber);
    app.add_option("--ball-diameter", a->ballDiameter, "The ball's diameter (with --distance)")->check(CLI::PositiveNumber);
    app.add_option("--principal-point", a->principalPoint, "Principal point x,y in pixels (default: the image centre)");
    app.add_flag("--orthographic", a->orthographic, "Use the orthographic (sphere-map) model even when the focal length is known");
    app.add_flag("--json", a->json, "Print the fitted ball, camera, blind cone and sampling figures as one JSON object on stdout");
    app.add_option("--rotate-2", a->rotate2,
                   "Fuse two photos of one ball: the second camera's rotation yaw,pitch,roll (degrees) against the first, or auto "
                   "(found by matching features; the default for two photos that are not brackets)");
    app.add_option("--times", a->times, "Exposure times t1,t2,... in seconds for brackets (default: EXIF)");
    app.add_flag("--align", a->align, "Align shifted brackets (OpenCV median-threshold bitmaps) before merging");
    addInputOptions(app, a->in);
    addOutputOptions(app, a->out);
    app.footer(R"(The output is in the camera's frame: +x its right, +y its up, +z out of the lens (an on-axis ball's centre
reflects +z). Alpha is 0 where the ball did not see (the blind cone behind it).
Examples:
  sphmap crop ball.jpg -o probe.exr --hfov 40                     (latlong, size from the ball's radius)
  sphmap crop ball.jpg -o probe.exr --to cube --focal-mm 50 --sensor-mm 36 --json
  sphmap crop ball.jpg -o probe.exr --circle 1210,980,620 --debug-overlay check.png
  sphmap crop b1.jpg b2.jpg b3.jpg -o probe.exr --times 0.01,0.04,0.16 --hfov 30   (brackets: merge, then crop)
  sphmap crop front.jpg side.jpg -o probe.exr --hfov 30 --rotate-2 90,0,0     (two views 90° apart: no blind cone)
  sphmap crop front.jpg side.jpg -o probe.exr --hfov 30 --json     (the rotation found by matching features, and printed)
Two photos are brackets (merged) when --times, --align or their EXIF exposure times (differing) say so; otherwise they
are two views of one ball.)");
    return [a] { return runCrop(*a); };
}

const bool registered = registerCommand({"crop", "Mirror-ball photo → environment map (finds the ball, exact camera model)", 10, setupCrop});

} // namespace
} // namespace sphmap::cli
