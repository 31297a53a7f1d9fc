#pragma once
// Finding the mirror ball in a photo: a coarse search (OpenCV's Hough circles plus a few
// frame-centred guesses, scored by the contrast across each outline), then sub-pixel edge
// points along rays from the centre and a robust fit of the ball's perspective silhouette (the
// cone, where the camera is known), a circle or a free ellipse, with a confidence that says
// when not to trust it and the other candidates to choose from.
#include <optional>
#include <string>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/mirror_ball.h"
#include "sphmap/report.h"
#include "sphmap/status.h"

namespace sphmap {

struct DetectOptions {
    /// Longest side of the reduced image the coarse search runs on (the photo is reduced by the
    /// integer factor that comes nearest).
    int coarseSize = 512;
    /// Rays from the centre on which edge points are looked for.
    int rays = 720;
    /// Fit an ellipse instead of a circle (an off-axis ball seen through a wide lens).
    bool ellipse = false;
    /// Skip the coarse search and refine from this outline (the user's rough circle).
    std::optional<BallOutline> initial;
    /// The camera, when its focal length is known: the outline is then fitted as the image of
    /// the cone tangent to the ball (three parameters: the ball's direction and angular
    /// radius), which is exact for a ball anywhere in the frame. Otherwise a circle (or, with
    /// `ellipse`, a free ellipse).
    std::optional<PinholeCamera> camera;
    Reporter reporter;
};

/// One edge point found on a ray.
struct EdgePoint {
    Vec2 pos{0, 0};       ///< image position (pixels)
    double strength = 0;  ///< |radial derivative| of the tonemapped luminance at the peak
    bool inlier = false;  ///< used by the final fit
};

/// The fitted ball and how far to trust it.
struct BallDetection {
    BallOutline outline;
    /// 0 (no idea) to 1 (every ray agrees); the CLI refuses below 0.5 by default.
    double confidence = 0;
    double inlierFraction = 0;   ///< of the rays whose search window lies in the image
    double frameCoverage = 0;    ///< fraction of rays whose window lies in the image
    double largestGapDeg = 0;    ///< largest angular gap between inlier rays
    double residualRmsPx = 0;    ///< RMS distance of the inliers to the outline
    double runnerUpScore = 0;    ///< score of the best clearly different candidate (0..1)
    double score = 0;            ///< score of the chosen candidate (0..1)
    double rimBlurPx = 0;        ///< blur (Gaussian σ, px) of the rim model that fitted best
    /// Mean contrast evidence across the outline on the rays that could see it (0..1; a step at
    /// the noise level scores about 0.1, a clear one 0.5 and more).
    double edgeContrast = 0;
    /// Share of the rays whose edge point lies within max(0.5 px, 0.2 % of R) of the outline.
    double tightFraction = 0;
    /// Share of the rays whose rim-model edge lies within 0.35 px of the outline (0 when the
    /// rim model was not used).
    double rimAgreement = 0;
    /// Radial over tangential contrast in the band 1–4 % of R inside the outline: a ball's rim
    /// compresses what it reflects radially (2.2–5 measured on real balls); a wrong circle, or a
    /// rim that reflects something plain, shows about 1; below 1.8 the confidence drops
    /// (docs/crop.md).
    double rimCompression = 0;
    std::vector<EdgePoint> edges;
    /// The candidates (full-resolution pixels) and their scores: the chosen outline first, then
    /// the other coarse candidates by score (what `sphmap crop --candidate N` takes).
    std::vector<std::pair<BallOutline, double>> candidates;
    /// Plain-language reasons for a lowered confidence ("the edge was found on 31 % of rays").
    std::vector<std::string> doubts;
};

/// Finds the ball. Fails on unusable input (an image under 16 px a side) and when no candidate
/// circle has an edge at all ("no ball-like edge found in the photo"); a doubtful result comes
/// back with a low confidence and its doubts.
Result<BallDetection> detectBall(const Image& photo, const DetectOptions& options = {});

/// Robust geometric circle fit (Gauss–Newton on the orthogonal distances, Tukey weights,
/// started from the Kåsa fit). `weights` may be empty. Empty when under 3 points.
std::optional<BallOutline> fitCircle(const std::vector<Vec2>& points, std::vector<double>* residuals = nullptr);
/// Robust ellipse fit (Fitzgibbon's direct fit, refitted without outliers).
std::optional<BallOutline> fitEllipse(const std::vector<Vec2>& points, std::vector<double>* residuals = nullptr);

/// Draws the outline (green), inlier edge points (yellow) and outliers (red) onto a copy of the
/// photo, scaled so that the photo's 99th-percentile luminance is white, and the first five
/// candidates numbered (1 the chosen one; the others in cyan).
Image detectionOverlay(const Image& photo, const BallDetection& detection);

} // namespace sphmap
