// Latitude–longitude (equirectangular) map, OpenEXR's convention:
// u = 0.5 − atan2(x, z)/(2π), v = 0.5 − lat/π, v = 0 the top row; the centre is +z, +x at u = 0.25.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "fast_kernels.h"
#include "projection_impl.h"
#include "sphere_math.h"

namespace sphmap {

namespace {


class LatLongProjection final : public Projection {
public:
    LatLongProjection(int w, int h) : Projection(w, h), w_(w), h_(h), sinLon_(w), cosLon_(w) {
        // The longitudes of the texel centres, for rowToDirs (the same values pixelToDir computes).
        for (int x = 0; x < w; ++x) {
            const double lon = (0.5 - (x + 0.5) / w_) * 2 * kPi;
            sinLon_[x] = std::sin(lon);
            cosLon_[x] = std::cos(lon);
        }
    }
    Layout layout() const override { return Layout::LatLong; }

    std::optional<Vec2> dirToPixel(const Vec3& dir) const override {
        const Vec3 d = safeNormalize(dir);
        const double lon = std::atan2(d.x, d.z);
        const double lat = std::atan2(d.y, std::hypot(d.x, d.z));  // never asin of a float
        double px = (0.5 - lon / (2 * kPi)) * w_;
        if (px >= w_) px -= w_;
        if (px < 0) px += w_;
        return Vec2(px, (0.5 - lat / kPi) * h_);
    }

    std::optional<Vec3> pixelToDir(const Vec2& p) const override {
        if (p.x < 0 || p.x > w_ || p.y < 0 || p.y > h_) return std::nullopt;
        return pixelToDirExtended(p);
    }

    Vec3 pixelToDirExtended(const Vec2& p) const override {
        // Past the top or bottom the latitude passes ±90° and cos(lat) < 0 carries the direction
        // over the pole to longitude φ + π; past the sides u wraps.
        const double lon = (0.5 - p.x / w_) * 2 * kPi;
        const double lat = (0.5 - p.y / h_) * kPi;
        const double c = std::cos(lat);
        return safeNormalize(Vec3(std::sin(lon) * c, std::sin(lat), std::cos(lon) * c));
    }

    bool texelValid(int x, int y) const override { return x >= 0 && y >= 0 && x < w_ && y < h_; }

    void rowToDirs(double x0, double step, double y, int count, double* dx, double* dy, double* dz,
                   std::uint8_t* valid) const override {
        const double lat = (0.5 - y / h_) * kPi;
        const double c = std::cos(lat), s = std::sin(lat);
        const int xi = int(std::floor(x0));
        if (step == 1.0 && x0 - xi == 0.5 && xi >= 0 && xi + count <= w_) {
            // Texel centres: the longitudes' sines and cosines are tabulated.
            const double* sl = sinLon_.data() + xi;
            const double* cl = cosLon_.data() + xi;
            for (int i = 0; i < count; ++i) {
                dx[i] = sl[i] * c;
                dy[i] = s;
                dz[i] = cl[i] * c;
                valid[i] = 1;
            }
            return;
        }
        fast::latlongRowToDirs(count, x0, step, w_, c, s, dx, dy, dz);
        for (int i = 0; i < count; ++i) valid[i] = 1;
    }

    void dirsToPixels(int count, const double* dx, const double* dy, const double* dz, double* px, double* py,
                      std::uint8_t* flags) const override {
        fast::latlongDirsToPixels(count, {dx, dy, dz}, {px, py, flags}, w_, h_);
        redoExactly(*this, count, dx, dy, dz, px, py, flags);
    }

    void dirsToPixelsWithin(double tolerancePx, int count, const double* dx, const double* dy, const double* dz, double* px,
                            double* py, std::uint8_t* flags) const override {
        if (!(fast::latlongFloatErrorPx(w_, h_) <= tolerancePx)) return dirsToPixels(count, dx, dy, dz, px, py, flags);
        fast::latlongDirsToPixelsFloat(count, {dx, dy, dz}, {px, py, flags}, w_, h_);
        redoExactly(*this, count, dx, dy, dz, px, py, flags);
    }

    double texelSolidAngle(int, int y) const override {
        // ΔΩ = Δφ · (sin lat_top − sin lat_bottom)
        const double top = (0.5 - double(y) / h_) * kPi, bottom = (0.5 - double(y + 1) / h_) * kPi;
        return (2 * kPi / w_) * (std::sin(top) - std::sin(bottom));
    }

    double solidAngleDensity(const Vec2& p) const override {
        if (p.y < 0 || p.y > h_) return 0;
        const double lat = (0.5 - p.y / h_) * kPi;
        return std::cos(lat) * (2 * kPi / w_) * (kPi / h_);
    }

private:
    int w_, h_;
    std::vector<double> sinLon_, cosLon_;
};

} // namespace

std::unique_ptr<Projection> makeLatLongProjection(int w, int h) { return std::make_unique<LatLongProjection>(w, h); }

} // namespace sphmap
