// The photo of a mirror ball as a Projection (docs/design.md, "Mirror-ball geometry"; docs/crop.md).
//
// Perspective: the ball (radius 1) has its centre at C = axis·k, k = 1/sin β, from the pinhole.
// pixel → direction is one ray–sphere intersection and a reflection; direction → pixel is the
// mirror-point problem, solved in the plane of the pinhole, the centre and r as a bracketed
// 1-D root (the fixed point from the orthographic guess diverges for close-ups).
#include "sphmap/mirror_ball.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "projection_impl.h"
#include "sphere_math.h"

namespace sphmap {

namespace {


// How far past the silhouette (as a fraction of its radius) a position still counts as on the
// ball: dirToPixel puts directions grazing the blind cone exactly on the silhouette, and its
// rounding (~1e-15 of the radius) must not throw them out. 1e-9 of the radius is < 1e-5 px for
// any photo (R < 10⁴ px). In squared terms: normalised radius² ≤ 1 + 2e-9.
constexpr double kRimSlack2 = 2e-9;

// Any unit vector orthogonal to unit n.
Vec3 anyPerpendicular(const Vec3& n) {
    const Vec3 a = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    return safeNormalize(glm::cross(n, a));
}

} // namespace

// ---- camera

Vec3 PinholeCamera::rayThrough(const Vec2& pixel) const {
    // Image y grows downward, camera +y is up; the camera looks along −z.
    return safeNormalize(Vec3(pixel.x - principalPoint.x, principalPoint.y - pixel.y, -focalPx));
}

std::optional<Vec2> PinholeCamera::project(const Vec3& dir) const {
    if (!(dir.z < 0)) return std::nullopt;
    const double s = focalPx / -dir.z;
    return Vec2(principalPoint.x + s * dir.x, principalPoint.y - s * dir.y);
}

// ---- outline

double BallOutline::normalizedRadius(const Vec2& p) const {
    const double c = std::cos(angleRad), s = std::sin(angleRad);
    const Vec2 d = p - center;
    const double u = d.x * c + d.y * s, v = -d.x * s + d.y * c;
    if (semiMajor <= 0 || semiMinor <= 0) return 1e300;
    return std::hypot(u / semiMajor, v / semiMinor);
}

Vec2 BallOutline::pointAt(double angle) const {
    // Ray from the centre at image angle `angle`; intersect with the ellipse.
    const Vec2 dir(std::cos(angle), std::sin(angle));
    const double n = normalizedRadius(center + dir);
    return center + dir / n;
}

double BallCone::distance() const { return betaRad > 0 ? 1.0 / std::sin(betaRad) : 1e300; }

std::optional<BallCone> coneFromOutline(const BallOutline& outline, const PinholeCamera& camera) {
    if (!(outline.semiMajor > 0) || !(outline.semiMinor > 0) || !(camera.focalPx > 0)) return std::nullopt;
    // The radial line from the principal point through the outline's centre holds the images
    // of the two generators in the plane of the optical axis and the ball's centre.
    Vec2 radial = outline.center - camera.principalPoint;
    const double len = glm::length(radial);
    const double angle = len > 1e-9 * outline.meanRadius() ? std::atan2(radial.y, radial.x) : outline.angleRad;
    const Vec2 p1 = outline.pointAt(angle), p2 = outline.pointAt(angle + kPi);
    const Vec3 d1 = camera.rayThrough(p1), d2 = camera.rayThrough(p2);
    const double half = 0.5 * std::atan2(glm::length(glm::cross(d1, d2)), glm::dot(d1, d2));
    if (!(half > 0) || !(half < 0.5 * kPi)) return std::nullopt;
    return BallCone{safeNormalize(d1 + d2), half};
}

BallOutline outlineFromCone(const BallCone& cone, const PinholeCamera& camera) {
    // In the plane of the optical axis and the cone's axis, at angle α off axis, the two
    // generators at α ± β meet the image plane at radial distances f·tan(α ± β): the ends of
    // the major axis. The half-width at the ellipse's centre u0 (normalised by f) follows from
    // (u0·sin α + cos α)² = cos²β·(u0² + v² + 1).
    const Vec3 a = safeNormalize(cone.axis);
    const double alpha = std::atan2(std::hypot(a.x, a.y), -a.z);
    const double beta = cone.betaRad, f = camera.focalPx;
    const double u1 = std::tan(alpha + beta), u2 = std::tan(alpha - beta);
    const double u0 = 0.5 * (u1 + u2);
    const double cb = std::cos(beta);
    const double w = u0 * std::sin(alpha) + std::cos(alpha);
    const double v2 = std::max(0.0, w * w / (cb * cb) - u0 * u0 - 1.0);
    // Image direction of the radial line (y down).
    const double phi = std::hypot(a.x, a.y) > 1e-15 ? std::atan2(-a.y, a.x) : 0.0;
    BallOutline o;
    o.center = camera.principalPoint + f * u0 * Vec2(std::cos(phi), std::sin(phi));
    o.semiMajor = 0.5 * f * (u1 - u2);
    o.semiMinor = f * std::sqrt(v2);
    o.angleRad = phi;
    if (o.semiMinor > o.semiMajor) {  // only by rounding (on axis both equal f·tan β)
        o.semiMinor = o.semiMajor = 0.5 * (o.semiMinor + o.semiMajor);
    }
    if (alpha < 1e-12) o.semiMinor = o.semiMajor;
    return o;
}

// ---- the mirror-point problem

namespace {

// Safeguarded Newton on g(a) = θ − 2a + atan2(−sin a, k − cos a) over [0, aMax], from a0.
// g' = −2 + (1 − k·cos a)/(k² − 2k·cos a + 1) < −2 on the bracket: g is monotone.
double solveMirror(double k, double theta, double aMax, double a, int maxIter) {
    double lo = 0.0, hi = aMax;
    a = std::clamp(a, lo, hi);
    for (int it = 0; it < maxIter; ++it) {
        const double sa = std::sin(a), ca = std::cos(a);
        const double ga = theta - 2.0 * a + std::atan2(-sa, k - ca);
        if (ga > 0) lo = a; else hi = a;
        const double dg = -2.0 + (1.0 - k * ca) / (k * k - 2.0 * k * ca + 1.0);
        double next = a - ga / dg;
        if (!(next >= lo && next <= hi)) next = 0.5 * (lo + hi);
        const double step = std::abs(next - a);
        a = next;
        // Newton converges quadratically here (|g''/2g'| < 1): a step below 1e-7 leaves an
        // error below ~1e-14.
        if (step <= 1e-7 || hi - lo <= 1e-15) break;
    }
    return a;
}

} // namespace

std::optional<double> mirrorNormalAngle(double k, double theta) {
    if (!(k > 1.0) || !std::isfinite(theta)) return std::nullopt;
    theta = std::clamp(theta, 0.0, kPi);
    // g(aMax) = θ − π + β (the silhouette's normal reflects at π − β): beyond is the blind cone.
    const double beta = std::asin(1.0 / k), aMax = 0.5 * kPi - beta;
    if (theta > kPi - beta + 1e-12) return std::nullopt;
    if (theta >= kPi - beta) return aMax;
    if (theta == 0) return 0.0;
    // Start from one fixed-point step off the orthographic guess θ/2.
    const double h = 0.5 * theta;
    const double a0 = 0.5 * (theta - std::atan2(std::sin(h), k - std::cos(h)));
    return solveMirror(k, theta, aMax, a0, 100);
}

double mirrorNormalAngleFixedPoint(double k, double theta, int iterations) {
    // In the plane: e1 = (1, 0) from the ball's centre toward the camera, r = (cos θ, sin θ),
    // the camera at k·e1 from the centre; the normal bisects r and the direction back to the
    // camera from the mirror point, v = normalize(k·e1 − N).
    const Vec2 r(std::cos(theta), std::sin(theta));
    Vec2 n = glm::normalize(r + Vec2(1, 0));
    if (!std::isfinite(n.x)) n = Vec2(0, 1);
    for (int i = 0; i < iterations; ++i) {
        const Vec2 v = glm::normalize(Vec2(k, 0) - n);
        const Vec2 s = r + v;
        const double len = glm::length(s);
        if (!(len > 0)) break;
        n = s / len;
    }
    return std::atan2(n.y, n.x);
}

// ---- the projection

MirrorBallPhoto MirrorBallPhoto::perspective(int width, int height, const PinholeCamera& camera, const BallCone& cone) {
    MirrorBallPhoto p(width, height);
    p.model_ = BallModel::Perspective;
    p.camera_ = camera;
    p.cone_ = cone;
    p.cone_.axis = safeNormalize(cone.axis);
    const double k = cone.distance();
    p.centre_ = p.cone_.axis * k;
    // |C|² − 1 = k² − 1 = cos²β / sin²β, without cancellation for distant balls.
    const double t = std::cos(cone.betaRad) / std::sin(cone.betaRad);
    p.c2m1_ = t * t;
    p.e1_ = -p.cone_.axis;
    p.outline_ = outlineFromCone(p.cone_, camera);
    // a(θ) on a uniform grid over [0, π − β]: a start one Newton step from the root (the grid's
    // linear interpolation is off by ~h²/8·|a''| ≈ 1e-7 rad, Newton squares that).
    const double thetaMax = kPi - cone.betaRad;
    p.thetaStep_ = thetaMax / (kTableSize - 1);
    p.table_.resize(kTableSize);
    for (int i = 0; i < kTableSize; ++i) p.table_[size_t(i)] = *mirrorNormalAngle(k, std::min(i * p.thetaStep_, thetaMax));
    return p;
}

MirrorBallPhoto MirrorBallPhoto::orthographic(int width, int height, const Vec2& center, double radius) {
    MirrorBallPhoto p(width, height);
    p.model_ = BallModel::Orthographic;
    p.outline_ = BallOutline::circle(center, radius);
    p.cone_ = BallCone{Vec3(0, 0, -1), 0.0};
    p.e1_ = Vec3(0, 0, 1);
    return p;
}

std::string MirrorBallPhoto::describe() const {
    char buf[256];
    if (model_ == BallModel::Perspective) {
        std::snprintf(buf, sizeof buf, "mirror-ball photo, perspective, f = %.1f px, beta = %.3f deg, k = %.3f radii",
                      camera_.focalPx, cone_.betaRad * 180 / kPi, cone_.distance());
    } else {
        std::snprintf(buf, sizeof buf, "mirror-ball photo, orthographic, centre (%.2f, %.2f), radius %.2f px",
                      outline_.center.x, outline_.center.y, outline_.semiMajor);
    }
    return buf;
}

bool MirrorBallPhoto::inBlindCone(const Vec3& dir) const {
    if (model_ != BallModel::Perspective) return false;
    const Vec3 r = safeNormalize(dir);
    // θ > π − β  ⇔  r·(−e1) > cos β
    return -glm::dot(r, e1_) > std::cos(cone_.betaRad);
}

std::optional<Vec3> MirrorBallPhoto::normalAt(const Vec2& pixel) const {
    if (model_ == BallModel::Orthographic) {
        const double R = outline_.semiMajor;
        const double x = (pixel.x - outline_.center.x) / R, y = (outline_.center.y - pixel.y) / R;
        const double rho2 = x * x + y * y;
        if (!(rho2 <= 1.0 + kRimSlack2)) return std::nullopt;
        return safeNormalize(Vec3(x, y, std::sqrt(std::max(0.0, 1.0 - rho2))));
    }
    const Vec3 d = camera_.rayThrough(pixel);
    const double b = glm::dot(d, centre_);
    // b² − |C|² + 1 = 1 − |C × d|² for unit d, without the cancellation of two ~k² terms.
    const Vec3 cxd = glm::cross(centre_, d);
    // |C × d| is the normalised radius of the ray in the cone (sin of its angle to the axis
    // over sin β): 1 on the silhouette. Just past it (rounding) the ray is taken as tangent.
    const double disc = 1.0 - glm::dot(cxd, cxd);
    if (!(disc >= -kRimSlack2) || !(b > 0)) return std::nullopt;
    // Nearer root of t² − 2bt + |C|² − 1 = 0, cancellation-free.
    const double t = c2m1_ / (b + std::sqrt(std::max(0.0, disc)));
    return safeNormalize(t * d - centre_);
}

std::optional<Vec3> MirrorBallPhoto::pixelToDir(const Vec2& pixel) const {
    if (model_ == BallModel::Orthographic) {
        const double R = outline_.semiMajor;
        const double x = (pixel.x - outline_.center.x) / R, y = (outline_.center.y - pixel.y) / R;
        const double rho2 = x * x + y * y;
        if (!(rho2 <= 1.0 + kRimSlack2)) return std::nullopt;
        // The sphere map's inverse: r = (2x·w, 2y·w, 1 − 2ρ²), w = sqrt((1−ρ)(1+ρ)).
        const double rho = std::sqrt(rho2);
        const double w = std::sqrt(std::max(0.0, (1.0 - rho) * (1.0 + rho)));
        return safeNormalize(Vec3(2 * x * w, 2 * y * w, 1.0 - 2.0 * rho2));
    }
    const auto n = normalAt(pixel);
    if (!n) return std::nullopt;
    const Vec3 d = camera_.rayThrough(pixel);
    return safeNormalize(d - 2.0 * glm::dot(d, *n) * *n);
}

std::optional<Vec2> MirrorBallPhoto::dirToPixel(const Vec3& dir) const {
    const Vec3 r = safeNormalize(dir);
    if (model_ == BallModel::Orthographic) {
        // Sphere map: m = 2·sqrt(2(1+rz)), with 1+rz = (rx²+ry²)/(1−rz) for rz < 0.
        const double q = r.z >= 0 ? 1.0 + r.z : (r.x * r.x + r.y * r.y) / (1.0 - r.z);
        const double m = 2.0 * std::sqrt(2.0 * q);
        double x = 1.0, y = 0.0;
        if (m > 0) {
            x = 2.0 * r.x / m;
            y = 2.0 * r.y / m;
        }
        const double R = outline_.semiMajor;
        return inImage(Vec2(outline_.center.x + R * x, outline_.center.y - R * y));
    }
    const double c = glm::dot(r, e1_);
    Vec3 perp = r - c * e1_;
    const double s = glm::length(perp);
    const double theta = std::atan2(s, c);
    const Vec3 e2 = s > 1e-300 ? perp / s : anyPerpendicular(e1_);
    const double beta = cone_.betaRad;
    if (theta > kPi - beta + 1e-12) return std::nullopt;
    double a;
    if (theta >= kPi - beta) {
        a = 0.5 * kPi - beta;
    } else {
        const double f = theta / thetaStep_;
        const int i = std::min(int(f), kTableSize - 2);
        const double w = f - i;
        const double a0 = table_[size_t(i)] + w * (table_[size_t(i) + 1] - table_[size_t(i)]);
        a = solveMirror(cone_.distance(), theta, 0.5 * kPi - beta, a0, 100);
    }
    const Vec3 n = std::cos(a) * e1_ + std::sin(a) * e2;
    if (const auto p = camera_.project(centre_ + n)) return inImage(*p);
    return std::nullopt;
}

std::optional<Vec2> MirrorBallPhoto::inImage(const Vec2& p) const {
    // The Projection contract: no position without a texel. A ball partly out of the frame
    // sees these directions, but the photo does not hold them. Written so NaN fails.
    if (p.x >= 0 && p.y >= 0 && p.x <= width() && p.y <= height()) return p;
    return std::nullopt;
}

Vec3 MirrorBallPhoto::pixelToDirExtended(const Vec2& pixel) const {
    if (auto d = pixelToDir(pixel)) return *d;
    // Clamp to the rim along the ray from the outline's centre.
    const double nr = outline_.normalizedRadius(pixel);
    for (double shrink = 1e-9; shrink < 0.5; shrink *= 10) {
        const Vec2 q = outline_.center + (pixel - outline_.center) * ((1.0 - shrink) / std::max(nr, 1e-300));
        if (auto d = pixelToDir(q)) return *d;
    }
    return -e1_;
}

bool MirrorBallPhoto::texelValid(int x, int y) const {
    if (x < 0 || y < 0 || x >= width() || y >= height()) return false;
    if (model_ == BallModel::Orthographic) return normalAt(Vec2(x + 0.5, y + 0.5)).has_value();
    // The ray v (not normalised) hits the ball when |C × v|² ≤ |v|² and it points toward C.
    const Vec3 v(x + 0.5 - camera_.principalPoint.x, camera_.principalPoint.y - (y + 0.5), -camera_.focalPx);
    const Vec3 c = glm::cross(centre_, v);
    return glm::dot(c, c) <= glm::dot(v, v) * (1.0 + kRimSlack2) && glm::dot(v, centre_) > 0;
}

double MirrorBallPhoto::solidAngleDensity(const Vec2& pixel) const {
    if (model_ == BallModel::Orthographic) {
        // A sphere map of radius R: 4π sr over πR² px².
        const double R = outline_.semiMajor;
        return normalAt(pixel) ? 4.0 / (R * R) : 0.0;
    }
    const auto d0 = pixelToDir(pixel);
    if (!d0) return 0.0;
    // |∂r/∂x × ∂r/∂y| by central differences (one-sided where a neighbour is off the ball).
    const double h = 0.25;
    const auto diff = [&](const Vec2& step) -> Vec3 {
        const auto a = pixelToDir(pixel + step), b = pixelToDir(pixel - step);
        if (a && b) return (*a - *b) / (2.0 * h);
        if (a) return (*a - *d0) / h;
        if (b) return (*d0 - *b) / h;
        return Vec3(0.0);
    };
    return glm::length(glm::cross(diff(Vec2(h, 0)), diff(Vec2(0, h))));
}

double MirrorBallPhoto::texelSolidAngle(int x, int y) const {
    if (x < 0 || y < 0 || x >= width() || y >= height()) return 0.0;
    double sum = 0;
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
            sum += kGauss4W[i] * kGauss4W[j] * solidAngleDensity(Vec2(x + kGauss4X[i], y + kGauss4X[j]));
    return sum;
}

double MirrorBallPhoto::coverage() const {
    // Everything but the blind cone of half-angle β: 4π − 2π(1 − cos β).
    return 2.0 * kPi * (1.0 + std::cos(blindConeHalfAngle()));
}

} // namespace sphmap
