#pragma once
// The photo of a mirror ball as a Projection: perspective (exact) or orthographic (the
// classic sphere-map assumption). Geometry in docs/crop.md and docs/design.md (mirror-ball geometry).
//
// Camera frame (the frame of every direction here): +x the camera's right, +y its up, +z out
// of the lens (the camera looks toward −z). An on-axis ball's centre reflects +z.
// Image positions: x right, y down, origin at the top-left corner, pixel centres at +0.5.
#include <optional>
#include <string>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/projection.h"
#include "sphmap/resample.h"

namespace sphmap {

/// A pinhole camera: focal length and principal point, in pixels.
struct PinholeCamera {
    double focalPx = 0;          ///< focal length in pixels (> 0)
    Vec2 principalPoint{0, 0};   ///< where the optical axis meets the image (usually its centre)

    /// The camera ray through an image position (unit, camera frame).
    Vec3 rayThrough(const Vec2& pixel) const;
    /// The image position a camera-frame direction projects to; empty behind the camera.
    std::optional<Vec2> project(const Vec3& dir) const;
};

/// The ball's outline in the photo: an ellipse, a circle when the semi-axes are equal.
struct BallOutline {
    Vec2 center{0, 0};       ///< pixels
    double semiMajor = 0;    ///< pixels
    double semiMinor = 0;    ///< pixels
    double angleRad = 0;     ///< direction of the major axis, from +x toward +y (image down)

    static BallOutline circle(const Vec2& center, double radius) { return {center, radius, radius, 0.0}; }
    /// The mean semi-axis (the radius of a circle).
    double meanRadius() const { return 0.5 * (semiMajor + semiMinor); }
    bool isCircle() const { return semiMajor == semiMinor; }
    /// Signed distance-like value: < 1 inside, 1 on the outline, > 1 outside.
    double normalizedRadius(const Vec2& p) const;
    /// The outline point in direction `angleRad` (image angle from the centre, +x toward +y).
    Vec2 pointAt(double angleRad) const;
};

/// The cone of rays from the pinhole that touch the ball.
struct BallCone {
    Vec3 axis{0, 0, -1};    ///< unit, camera frame: from the pinhole toward the ball's centre
    double betaRad = 0;     ///< half-angle: sin β = ball radius / distance to its centre
    /// Distance from the pinhole to the ball's centre, in ball radii (k = 1 / sin β).
    double distance() const;
};

/// The cone whose image is `outline`: the two outline points on the line from the principal
/// point through the outline's centre are the images of two opposite generators of the cone
/// (exact for the ellipse a sphere images as; for a circle fitted to an off-axis ball the error
/// is second order in the off-axis angle). Empty when the outline is degenerate.
std::optional<BallCone> coneFromOutline(const BallOutline& outline, const PinholeCamera& camera);
/// The ellipse a cone images as (the silhouette of the ball).
BallOutline outlineFromCone(const BallCone& cone, const PinholeCamera& camera);

enum class BallModel { Perspective, Orthographic };

/// The photo of a perfect mirror ball: pixel ↔ reflected direction.
class MirrorBallPhoto final : public Projection {
public:
    /// The exact model: a pinhole camera and the ball's cone.
    static MirrorBallPhoto perspective(int width, int height, const PinholeCamera& camera, const BallCone& cone);
    /// The classic model: the ball seen from infinitely far (a sphere map in the outline's
    /// circle; an ellipse is used through its mean radius).
    static MirrorBallPhoto orthographic(int width, int height, const Vec2& center, double radius);

    Layout layout() const override { return Layout::Sphere; }
    /// "mirror-ball photo, perspective, f = 955.4 px, β = 11.54°" (name() is the layout's).
    std::string describe() const;

    BallModel model() const { return model_; }
    const PinholeCamera& camera() const { return camera_; }
    const BallCone& cone() const { return cone_; }
    /// The ball's silhouette in the photo.
    const BallOutline& outline() const { return outline_; }
    /// Half-angle of the blind cone around −axis (directions the ball cannot show): β, or 0
    /// for the orthographic model.
    double blindConeHalfAngle() const { return model_ == BallModel::Perspective ? cone_.betaRad : 0.0; }
    /// Is the direction inside the blind cone?
    bool inBlindCone(const Vec3& dir) const;
    /// Unit vector from the ball's centre toward the pinhole (−axis; +z for the orthographic
    /// model): the direction the ball's centre reflects. θ is measured from it.
    const Vec3& towardCamera() const { return e1_; }

    /// Empty in the blind cone and when the mirror point's pixel lies outside the image
    /// [0, W]×[0, H] (a ball partly out of frame). Directions grazing the blind cone land on
    /// the silhouette, where pixelToDir still answers.
    std::optional<Vec2> dirToPixel(const Vec3& dir) const override;
    /// Empty off the ball. Positions up to 1e-9 of the radius past the silhouette count as on
    /// it (the tangent ray), so that dirToPixel's rounding there is undone, not refused.
    std::optional<Vec3> pixelToDir(const Vec2& pixel) const override;
    /// Outside the silhouette: the direction of the outline point nearest along the ray from
    /// the centre (a clamp to the rim), so that filters never read the background.
    Vec3 pixelToDirExtended(const Vec2& pixel) const override;
    double texelSolidAngle(int x, int y) const override;
    double solidAngleDensity(const Vec2& pixel) const override;
    bool texelValid(int x, int y) const override;
    double coverage() const override;

    /// The ball's surface normal (camera frame) seen at an image position; empty off the ball.
    std::optional<Vec3> normalAt(const Vec2& pixel) const;

private:
    MirrorBallPhoto(int w, int h) : Projection(w, h) {}
    std::optional<Vec2> inImage(const Vec2& p) const;
    BallModel model_ = BallModel::Orthographic;
    PinholeCamera camera_;
    BallCone cone_;
    BallOutline outline_;
    // Perspective: the ball's centre in ball radii (C = axis·k) and |C|² − 1.
    Vec3 centre_{0, 0, -1};
    double c2m1_ = 0;
    // Frame with e1 from the ball's centre toward the pinhole.
    Vec3 e1_{0, 0, 1};
    // Perspective: the mirror normal's angle a(θ) tabulated, to start Newton next to the root.
    static constexpr int kTableSize = 2048;
    std::vector<double> table_;
    double thetaStep_ = 1;
};

/// One photo of the ball for fusion: its pixels, its model, and how its camera sits in the
/// common (world) frame.
struct BallView {
    const Image* photo = nullptr;
    const MirrorBallPhoto* ball = nullptr;
    Mat3 worldFromCamera = Mat3(1.0);
};

/// What fusion did.
struct FuseStats {
    size_t uncovered = 0;  ///< destination texels no view saw (alpha 0)
};

/// Fuses several photos of one ball into `dst` (in the world frame): each view is resampled
/// (with `options`' filter and threads; its rotation and alpha are set here) and the views are
/// blended with weight cos⁴(θ/2)·alpha, θ the angle from the view's front (the direction its
/// ball's centre reflects). The weight falls as the sphere map's anisotropy 1/cos²(θ/2) grows,
/// smoothly, and is 0 in each blind cone, so views 90° apart cover each other's blind cones and
/// the photographer. The result has alpha (0 where no view saw).
Result<Image> fuseViews(const std::vector<BallView>& views, const Projection& dst, const ResampleOptions& options = {},
                        FuseStats* stats = nullptr);

/// Solves the mirror-point problem for a ball at distance k (ball radii) and a reflected
/// direction at angle θ from e1 (the direction from the ball's centre toward the camera): the
/// angle a of the surface normal from e1, root of g(a) = θ − 2a + atan2(−sin a, k − cos a) on
/// [0, acos(1/k)] (bracketed Newton). Empty in the blind cone (θ > π − asin(1/k)).
std::optional<double> mirrorNormalAngle(double k, double thetaRad);

/// The fixed-point iteration N ← normalize(r + normalize(−(C + N))) from the orthographic
/// guess, as published elsewhere: kept only to show (in the tests) where it fails. Returns
/// the normal angle from e1 after `iterations` steps.
double mirrorNormalAngleFixedPoint(double k, double thetaRad, int iterations);

} // namespace sphmap
