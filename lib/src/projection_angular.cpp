// Angular map (Debevec's light probes): radius in the image proportional to the angle from +z,
// (u, v) = (x, y) · acos(z) / (π·sqrt(x² + y²)), in [−1, 1]², v up.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "fast_kernels.h"
#include "projection_impl.h"
#include "sphere_math.h"

namespace sphmap {

namespace {


class AngularProjection final : public Projection {
public:
    AngularProjection(int w, int h) : Projection(w, h), n_(w), half_(0.5 * w) {}
    Layout layout() const override { return Layout::Angular; }

    std::optional<Vec2> dirToPixel(const Vec3& dir) const override {
        const Vec3 d = safeNormalize(dir);
        const double h = std::hypot(d.x, d.y);
        const double theta = std::atan2(h, d.z);  // accurate near both poles, unlike acos(z)
        double u, v;
        if (h > 0) {
            const double r = theta / kPi;
            u = d.x / h * r;
            v = d.y / h * r;
        } else {  // on the axis: 0/0 guarded; −z is the whole rim, take its right-hand point
            u = d.z > 0 ? 0.0 : 1.0;
            v = 0.0;
        }
        return Vec2((u + 1.0) * half_, (1.0 - v) * half_);
    }

    std::optional<Vec3> pixelToDir(const Vec2& p) const override {
        const double u = p.x / half_ - 1.0, v = 1.0 - p.y / half_;
        if (u * u + v * v > 1.0) return std::nullopt;
        return pixelToDirExtended(p);
    }

    Vec3 pixelToDirExtended(const Vec2& p) const override {
        // Past the rim θ = π·r > π continues through −z to the other side.
        const double u = p.x / half_ - 1.0, v = 1.0 - p.y / half_;
        const double r = std::hypot(u, v);
        if (r == 0) return Vec3(0, 0, 1);
        const double theta = kPi * std::min(r, 2.0);
        const double s = std::sin(theta) / r;
        return safeNormalize(Vec3(u * s, v * s, std::cos(theta)));
    }

    bool texelValid(int x, int y) const override {
        if (x < 0 || y < 0 || x >= n_ || y >= n_) return false;
        const double dx = x + 0.5 - half_, dy = y + 0.5 - half_;
        return dx * dx + dy * dy <= half_ * half_;
    }

    void rowToDirs(double x0, double step, double y, int count, double* dx, double* dy, double* dz,
                   std::uint8_t* valid) const override {
        fast::angularRowToDirs(count, x0, step, y, n_, dx, dy, dz, valid);
    }

    void dirsToPixels(int count, const double* dx, const double* dy, const double* dz, double* px, double* py,
                      std::uint8_t* flags) const override {
        fast::angularDirsToPixels(count, {dx, dy, dz}, {px, py, flags}, n_);
        redoExactly(*this, count, dx, dy, dz, px, py, flags);
    }

    double texelSolidAngle(int x, int y) const override {
        // dω = sin θ dθ dφ with θ = π r: density π·sin(πr)/r per unit area of the [−1,1]² square.
        // 8×8 Gauss–Legendre over the texel (the density is smooth, and ~0 at the rim).
        double sum = 0;
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j)
                for (int a = 0; a < 2; ++a)
                    for (int b = 0; b < 2; ++b) {
                        const Vec2 p(x + 0.5 * (a + kGauss4X[i]), y + 0.5 * (b + kGauss4X[j]));
                        sum += 0.25 * kGauss4W[i] * kGauss4W[j] * solidAngleDensity(p);
                    }
        return sum;
    }

    double solidAngleDensity(const Vec2& p) const override {
        const double u = p.x / half_ - 1.0, v = 1.0 - p.y / half_;
        const double r = std::hypot(u, v);
        if (r > 1.0) return 0;
        const double perUnitArea = r > 1e-12 ? kPi * std::sin(kPi * r) / r : kPi * kPi;
        return perUnitArea / (half_ * half_);
    }

private:
    int n_;
    double half_;
};

} // namespace

std::unique_ptr<Projection> makeAngularProjection(int w, int h) { return std::make_unique<AngularProjection>(w, h); }

} // namespace sphmap
