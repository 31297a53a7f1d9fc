#pragma once
// A generated validation corpus for ball detection: photos of a mirror ball with a known ball
// and camera, made by an exact ray tracer of its own (ray–sphere intersection and reflection,
// no code shared with MirrorBallPhoto), with random parameters from a fixed seed.
//
// Each case: a pinhole camera (horizontal field of view 8–90°), a unit mirror ball 1.3–40 radii
// away anywhere in the frame (partly cut off by the edge at times), an environment (a latlong:
// the built-in studio / sky / gradient ones, data/courtyard.exr, or any HDRIs the caller adds),
// the background either the environment itself (it continues the reflection at the rim, as it
// does for a real distant scene), a defocused copy of it, or a plain backdrop; a stand behind
// the ball, a hand in front of it, lens blur, vignetting, sensor noise, and 8-bit sRGB JPEG
// (quality 70–95) or float EXR. Each pixel is the box average of 3×3 rays, 8×8 on the rim.
#include <cstdint>
#include <string>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/mirror_ball.h"

namespace sphmap::corpus {

/// An environment as a linear RGB latlong (the library's latlong convention is not needed: the
/// generator looks it up with its own formula, and its orientation is random anyway).
struct Environment {
    std::string name;
    Image latlong;
};

/// The built-in environments: "studio" (softboxes in a dark room), "sky" (sky and sun above a
/// plain ground), "gradient" (a smooth colour gradient, no texture), and "courtyard"
/// (data/courtyard.exr) when `sourceDir` holds it. Fails loudly (throws) on a missing file.
std::vector<Environment> builtinEnvironments(const std::string& sourceDir);
/// Every .exr/.hdr in a folder, reduced to 1024×512. Throws on an unreadable file.
std::vector<Environment> folderEnvironments(const std::string& dir);

struct CorpusOptions {
    uint64_t seed = 1;
    /// The longest side of a case's photo is drawn from [minSide, maxSide].
    int minSide = 640, maxSide = 1280;
    /// Where the case's photo file is written (read back through readImage as a user's is).
    std::string scratchDir = ".";
    bool keepFiles = false;
};

/// One generated photo and its truth.
struct Case {
    int index = 0;
    std::string environment;
    std::string background;   ///< "scene", "defocus" or "backdrop"
    bool stand = false, hand = false, hdr = false, vignetting = false;
    int jpegQuality = 0;      ///< 0 for EXR
    double hfovDeg = 0;
    double distanceRadii = 0; ///< pinhole to the ball's centre, in ball radii
    double offAxisDeg = 0;
    PinholeCamera camera;
    BallCone cone;
    BallOutline truth;        ///< the exact silhouette (an ellipse) from the cone, by its conic
    double rimContrast = 0;   ///< share of the outline (in the frame, not hidden) with contrast across it
    double inFrame = 0;       ///< share of the outline inside the frame
    std::string path;         ///< the file written
    Image photo;              ///< as readImage returns it
    std::string describe() const;
};

/// Makes case `index` of the corpus (deterministic in options.seed and index).
Case makeCase(const std::vector<Environment>& envs, const CorpusOptions& options, int index);

/// The exact silhouette of the ball seen through the camera, from the cone's conic.
BallOutline silhouette(const PinholeCamera& camera, const Vec3& axis, double betaRad);

/// Centre and mean-radius error of a found outline against the truth (pixels).
struct OutlineError {
    double centre = 0, radius = 0;
    double worst() const { return centre > radius ? centre : radius; }
};
OutlineError outlineError(const BallOutline& found, const BallOutline& truth);

} // namespace sphmap::corpus
