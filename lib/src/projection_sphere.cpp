// Sphere map (the lecture's and OpenGL's GL_SPHERE_MAP): an orthographic view of a mirror ball
// along −z. Lambert's azimuthal equal-area projection scaled by 1/4: ρ = sin(θ/2), so every
// in-disc texel covers 16/N² sr.
#include <algorithm>
#include <cmath>

#include "fast_kernels.h"
#include "projection_impl.h"

namespace sphmap {

namespace {

class SphereProjection final : public Projection {
public:
    SphereProjection(int w, int h) : Projection(w, h), n_(w), half_(0.5 * w) {}
    Layout layout() const override { return Layout::Sphere; }

    std::optional<Vec2> dirToPixel(const Vec3& dir) const override {
        const Vec3 r = safeNormalize(dir);
        // m = 2·sqrt(rx² + ry² + (rz+1)²) = 2·sqrt(2(1+rz)); for rz < 0 take 1+rz = (rx²+ry²)/(1−rz)
        // to avoid the cancellation near the rim.
        const double q = r.z >= 0 ? 1.0 + r.z : (r.x * r.x + r.y * r.y) / (1.0 - r.z);
        const double m = 2.0 * std::sqrt(2.0 * q);
        double s, t;
        if (m <= 0) {  // r = −z exactly: every rim point is its image; take the right-hand one.
            s = 1.0;
            t = 0.5;
        } else {
            s = r.x / m + 0.5;
            t = r.y / m + 0.5;
        }
        return Vec2(s * n_, (1.0 - t) * n_);
    }

    std::optional<Vec3> pixelToDir(const Vec2& p) const override {
        const double x = p.x / half_ - 1.0, y = 1.0 - p.y / half_;
        const double rho2 = x * x + y * y;
        if (rho2 > 1.0) return std::nullopt;
        return fromDisc(x, y, rho2);
    }

    Vec3 pixelToDirExtended(const Vec2& p) const override {
        double x = p.x / half_ - 1.0, y = 1.0 - p.y / half_;
        double rho2 = x * x + y * y;
        if (rho2 > 1.0) {
            // Through the rim: (ρ, φ) → (2 − ρ, φ + π).
            const double rho = std::sqrt(rho2);
            const double rho2nd = std::max(0.0, 2.0 - rho);
            x = -x / rho * rho2nd;
            y = -y / rho * rho2nd;
            rho2 = rho2nd * rho2nd;
        }
        return fromDisc(x, y, std::min(rho2, 1.0));
    }

    bool texelValid(int x, int y) const override {
        if (x < 0 || y < 0 || x >= n_ || y >= n_) return false;
        const double dx = x + 0.5 - half_, dy = y + 0.5 - half_;
        return dx * dx + dy * dy <= half_ * half_;
    }

    void rowToDirs(double x0, double step, double y, int count, double* dx, double* dy, double* dz,
                   std::uint8_t* valid) const override {
        fast::sphereRowToDirs(count, x0, step, y, n_, dx, dy, dz, valid);
    }

    void dirsToPixels(int count, const double* dx, const double* dy, const double* dz, double* px, double* py,
                      std::uint8_t* flags) const override {
        fast::sphereDirsToPixels(count, {dx, dy, dz}, {px, py, flags}, n_);
        redoExactly(*this, count, dx, dy, dz, px, py, flags);
    }

    double texelSolidAngle(int x, int y) const override {
        const double s = 2.0 / n_;
        const double x0 = x * s - 1.0, y0 = 1.0 - (y + 1) * s;
        // 4 sr per unit area of the normalised disc (4π over an area of π).
        return 4.0 * rectDiscArea(x0, x0 + s, y0, y0 + s, 1.0);
    }

    double solidAngleDensity(const Vec2& p) const override {
        const double x = p.x / half_ - 1.0, y = 1.0 - p.y / half_;
        return x * x + y * y <= 1.0 ? 16.0 / (double(n_) * n_) : 0.0;
    }

private:
    static Vec3 fromDisc(double x, double y, double rho2) {
        // r = (2x·w, 2y·w, 1 − 2ρ²), w = sqrt(1 − ρ²) = sqrt((1−ρ)(1+ρ))
        const double rho = std::sqrt(rho2);
        const double w = std::sqrt(std::max(0.0, (1.0 - rho) * (1.0 + rho)));
        return safeNormalize(Vec3(2.0 * x * w, 2.0 * y * w, 1.0 - 2.0 * rho2));
    }

    int n_;
    double half_;
};

// ∫_{a0}^{a1} min(sqrt(r² − x²)⁺, h) dx for 0 ≤ a0 ≤ a1, h ≥ 0.
double underArc(double a0, double a1, double h, double r) {
    if (h <= 0 || a1 <= a0) return 0;
    const double xs = h >= r ? 0.0 : std::sqrt(r * r - h * h);
    double area = h * std::max(0.0, std::min(a1, xs) - a0);
    const auto f = [r](double x) { return 0.5 * (x * std::sqrt(std::max(0.0, r * r - x * x)) + r * r * std::asin(std::clamp(x / r, -1.0, 1.0))); };
    const double lo = std::clamp(std::max(a0, xs), 0.0, r), hi = std::clamp(a1, 0.0, r);
    if (hi > lo) area += f(hi) - f(lo);
    return area;
}

// Splits [a, b] into pieces on the non-negative half-axis (mirrored).
template <class F>
void splitAbs(double a, double b, F&& f) {
    if (a < 0 && b > 0) {
        f(0.0, -a);
        f(0.0, b);
    } else if (b <= 0) {
        f(-b, -a);
    } else {
        f(a, b);
    }
}

} // namespace

double rectDiscArea(double x0, double x1, double y0, double y1, double r) {
    double total = 0;
    splitAbs(x0, x1, [&](double a0, double a1) {
        splitAbs(y0, y1, [&](double b0, double b1) { total += underArc(a0, a1, b1, r) - underArc(a0, a1, b0, r); });
    });
    return total;
}

std::unique_ptr<Projection> makeSphereProjection(int w, int h) { return std::make_unique<SphereProjection>(w, h); }

} // namespace sphmap
