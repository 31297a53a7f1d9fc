#pragma once
// The rotation between two photos of one ball, found by matching features between the views
// unwrapped to the sphere. How it works and its figures: docs/crop.md, "Two photos of one ball".
//
// Each view is unwrapped (in its own camera frame) to the six faces of a cube, each face widened
// by a margin so that features near a face's edge are whole; only directions the view samples
// well are kept (within maxThetaDeg of its front, with photo data: no rim, no blind cone). SIFT
// features on the faces become unit directions; matches (Lowe's ratio test, both ways, mutual)
// feed RANSAC over 2-match minimal sets (the TRIAD rotation), refined on the inliers by the
// least-squares rotation (Wahba's problem, solved by SVD as Kabsch does).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/mirror_ball.h"
#include "sphmap/projection.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphmap {

/// One matched pair of directions: `first` in view 1's camera frame, `second` in view 2's.
struct DirectionPair {
    Vec3 first{0, 0, 1};
    Vec3 second{0, 0, 1};
};

/// How the rotation is fitted to matched directions.
struct RotationFitOptions {
    double inlierThresholdDeg = 1.5;  ///< a pair agrees with a rotation when its residual is below this
    int iterations = 2000;            ///< RANSAC hypotheses (2-pair minimal sets)
    size_t minInliers = 12;           ///< fewer agreeing pairs than this is a failure
    double minPairSeparationDeg = 5;  ///< a minimal set's two directions at least this far apart
    std::uint64_t seed = 1;           ///< the sampling's seed (results do not depend on threads)
};

/// A rotation fitted to matched directions.
struct RotationFit {
    Mat3 firstFromSecond = Mat3(1.0);  ///< proper rotation (det +1): first = R · second
    size_t pairs = 0;                  ///< pairs offered
    size_t inliers = 0;                ///< pairs within the threshold of the final rotation
    double rmsDeg = 0;                 ///< RMS angular residual over the inliers
    double spreadDeg = 0;              ///< angular spread of the inliers (RMS angle from their mean direction)
    /// 0–1: grows with the inlier count and their spread over the sphere (a small patch of
    /// inliers leaves the rotation about its centre weakly fixed); a heuristic, not a probability.
    double confidence = 0;
    std::vector<size_t> inlierIndices;  ///< indices into the pairs, in increasing order
};

/// RANSAC over 2-pair minimal sets, then least-squares refinement on the inliers (repeated
/// until the inlier set stops changing). Fails with a message when fewer than minInliers pairs
/// agree (the message says how many did).
Result<RotationFit> fitRotation(const std::vector<DirectionPair>& pairs, const RotationFitOptions& options = {});

/// The least-squares rotation R minimising Σ wᵢ·|firstᵢ − R·secondᵢ|² (Wahba's problem; SVD of
/// Σ wᵢ·firstᵢ·secondᵢᵀ with the sign fix that keeps det R = +1). Identity for fewer than 2
/// pairs or a degenerate set. `weights` empty means all 1.
Mat3 wahbaRotation(const std::vector<DirectionPair>& pairs, const std::vector<double>& weights = {});

/// Yaw, pitch, roll in degrees (the convention of rotationFromYawPitchRoll: R = Ry·Rx·Rz) of a
/// rotation; at pitch ±90° the roll is 0 and the yaw carries the rest.
Vec3 yawPitchRollFromRotation(const Mat3& rotation);

/// The angle of a rotation (degrees): how far R turns, about its axis.
double rotationAngleDeg(const Mat3& rotation);

/// One photo of the ball for alignment.
struct AlignView {
    const Image* photo = nullptr;          ///< RGB or grey, linear
    const MirrorBallPhoto* ball = nullptr;
};

struct AlignOptions {
    /// Unwrapped-face resolution against the photo's best (texels per radian = scale · R/2,
    /// R the ball's pixel radius: the ball's centre carries R/2 photo pixels per radian).
    double scale = 1.5;
    /// Largest face side (texels): a big ball is matched on a photo reduced by an integer
    /// factor (area average) so that faces stay at most this size (SIFT doubles them again).
    /// On the 90° pair scaled to 2048² (R = 780 px): 640 about 0.2° off in 9 s, 1024 in 23 s.
    int maxFaceSize = 640;
    double maxThetaDeg = 125;     ///< keep directions within this angle of each view's front (anisotropy ≤ 1/cos²(θ/2) ≈ 5.7)
    double faceMarginDeg = 12;    ///< each cube face widened by this on every side
    double ratio = 0.8;           ///< Lowe's ratio test
    int maxFeaturesPerFace = 1500;
    RotationFitOptions fit;
    /// Then refine the rotation and both balls' outlines (centre and radius) together on the
    /// inliers: the matched features pin down errors of the detected outlines (a radius error dR
    /// turns a direction θ from the front by about 2·tan(θ/2)·dR/R: 0.18° at θ = 75° for 0.4 px
    /// at R = 195 px), which the rotation alone would absorb as a compromise. Least squares with the outlines held near the detected ones.
    bool refineOutlines = true;
    /// Prior on each outline parameter's error (detection is off by 0.2–0.4 px on the renders;
    /// 0.3 gave smaller rotation errors there than 0.5 on the three bundled pairs).
    double outlineSigmaPx = 0.3;
    double featureSigmaDeg = 0.2;   ///< a matched direction's error (measured RMS with true outlines: 0.15–0.3°)
    int threads = 0;  ///< for unwrapping the views; 0 = library default (the result does not depend on it)
    Reporter reporter;
};

/// What alignment found, with the fit.
struct ViewAlignment {
    RotationFit fit;
    /// view 1's camera frame ← view 2's: the `worldFromCamera` of view 2 when view 1 is the world
    /// (what `--rotate-2` gives).
    Mat3 firstFromSecond = Mat3(1.0);
    size_t features1 = 0, features2 = 0;  ///< features kept in each view
    size_t matches = 0;                   ///< mutual ratio-test matches (the pairs the fit saw)
    std::vector<DirectionPair> pairs;     ///< the matched directions (fit.inlierIndices index them)
    /// The balls' outlines after refinement (the given ones when refineOutlines is off or did
    /// not lower the residual): rebuild the views' MirrorBallPhoto from these before fusing.
    BallOutline outline1, outline2;
    bool outlinesRefined = false;
    double rigidRmsDeg = 0;  ///< the inliers' RMS residual before refinement (fit.rmsDeg is after)
};

/// Finds the rotation of view 2's camera frame against view 1's by matching features between the
/// unwrapped views. Fails with a clear message when the views share too few features (no
/// overlap, or no texture), never with a made-up rotation.
Result<ViewAlignment> alignViews(const AlignView& first, const AlignView& second, const AlignOptions& options = {});

} // namespace sphmap
