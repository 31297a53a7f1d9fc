// The layout table, the shared Projection behaviour and the small direction helpers.
#include "sphmap/projection.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "fast_kernels.h"
#include "projection_impl.h"
#include "sphere_math.h"
#include "sphmap/parallel.h"

namespace sphmap {

namespace {

struct LayoutEntry {
    Layout layout;
    std::string_view name;
    std::vector<std::string_view> aliases;
};

// The one list of layouts: names the command line accepts, in help order.
const std::vector<LayoutEntry>& layoutTable() {
    static const std::vector<LayoutEntry> table = {
        {Layout::Sphere, "sphere", {"spheremap", "sphere-map", "mirrorball"}},
        {Layout::LatLong, "latlong", {"equirect", "equirectangular", "latlon"}},
        {Layout::Angular, "angular", {"angular-map", "lightprobe"}},
        {Layout::CubeStrip, "cube", {"cube-strip", "vstrip", "cubemap"}},
        {Layout::CrossH, "cross-h", {"hcross", "horizontal-cross"}},
        {Layout::CrossV, "cross-v", {"vcross", "vertical-cross"}},
        {Layout::CubeFaces, "faces", {"cube-faces", "six-faces"}},
    };
    return table;
}

} // namespace

std::string Projection::name() const { return std::string(layoutName(layout())); }

bool Projection::texelValid(int x, int y) const {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return false;
    return pixelToDir(Vec2(x + 0.5, y + 0.5)).has_value();
}

Chart Projection::chartAt(const Vec2&) const { return Chart{0, 0, width_, height_}; }

void Projection::rowToDirs(double x0, double step, double y, int count, double* dx, double* dy, double* dz,
                           std::uint8_t* valid) const {
    for (int i = 0; i < count; ++i) {
        const auto d = pixelToDir(Vec2(x0 + i * step, y));
        const Vec3 v = d ? *d : Vec3(0, 0, 1);
        dx[i] = v.x;
        dy[i] = v.y;
        dz[i] = v.z;
        valid[i] = d.has_value();
    }
}

void Projection::rowDensities(double x0, double step, double y, int count, double* out) const {
    for (int i = 0; i < count; ++i) out[i] = solidAngleDensity(Vec2(x0 + i * step, y));
}

void Projection::dirsToPixels(int count, const double* dx, const double* dy, const double* dz, double* px, double* py,
                              std::uint8_t* flags) const {
    const double w = width(), h = height();
    for (int i = 0; i < count; ++i) {
        const auto p = dirToPixel(Vec3(dx[i], dy[i], dz[i]));
        px[i] = p ? p->x : 0.0;
        py[i] = p ? p->y : 0.0;
        // A position outside the image has no data (a mirror ball partly out of the photo).
        flags[i] = p && p->x >= 0 && p->y >= 0 && p->x <= w && p->y <= h;
    }
}

void Projection::dirsToPixelsWithin(double, int count, const double* dx, const double* dy, const double* dz, double* px,
                                    double* py, std::uint8_t* flags) const {
    dirsToPixels(count, dx, dy, dz, px, py, flags);
}

glm::ivec2 Projection::resolveTexel(int x, int y, const Chart& chart) const {
    if (chart.contains(x, y) && texelValid(x, y)) return {x, y};
    // Across a seam: continue the chart's parametrisation to the virtual texel's centre, find
    // the texel that direction falls in.
    const Vec3 dir = pixelToDirExtendedInChart(*this, Vec2(x + 0.5, y + 0.5), chart);
    if (auto p = dirToPixel(dir)) {
        const int xi = std::clamp(int(std::floor(p->x)), 0, width_ - 1);
        const int yi = std::clamp(int(std::floor(p->y)), 0, height_ - 1);
        if (texelValid(xi, yi)) return {xi, yi};
        // At a disc's rim the texel under p may have its centre just outside the disc: take the
        // valid neighbour whose centre is nearest p.
        double best = 1e300;
        glm::ivec2 found(-1, -1);
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int u = xi + dx, v = yi + dy;
                if (!texelValid(u, v)) continue;
                const double d2 = (u + 0.5 - p->x) * (u + 0.5 - p->x) + (v + 0.5 - p->y) * (v + 0.5 - p->y);
                if (d2 < best) {
                    best = d2;
                    found = {u, v};
                }
            }
        if (found.x >= 0) return found;
    }
    return {std::clamp(x, chart.x0, chart.x1 - 1), std::clamp(y, chart.y0, chart.y1 - 1)};
}

void redoExactly(const Projection& proj, int count, const double* dx, const double* dy, const double* dz, double* px,
                 double* py, std::uint8_t* flags) {
    if (std::find(flags, flags + count, fast::kRedo) == flags + count) return;  // the common case
    for (int i = 0; i < count; ++i) {
        if (flags[i] != fast::kRedo) continue;
        const auto p = proj.dirToPixel(Vec3(dx[i], dy[i], dz[i]));
        px[i] = p ? p->x : 0.0;
        py[i] = p ? p->y : 0.0;
        flags[i] = p ? fast::kOnMap : fast::kNoTexel;
    }
}

std::string_view layoutName(Layout layout) {
    for (const auto& e : layoutTable())
        if (e.layout == layout) return e.name;
    return "unknown";
}

std::optional<Layout> parseLayout(std::string_view name) {
    std::string lower(name);
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    for (const auto& e : layoutTable()) {
        if (lower == e.name) return e.layout;
        for (auto a : e.aliases)
            if (lower == a) return e.layout;
    }
    return std::nullopt;
}

std::string layoutNameList() {
    std::string out;
    for (const auto& e : layoutTable()) {
        if (!out.empty()) out += ", ";
        out += e.name;
    }
    return out;
}

glm::ivec2 layoutSizeFor(Layout layout, int n) {
    switch (layout) {
    case Layout::Sphere:
    case Layout::Angular: return {n, n};
    case Layout::LatLong: return {2 * n, n};
    case Layout::CubeStrip:
    case Layout::CubeFaces: return {n, 6 * n};
    case Layout::CrossH: return {4 * n, 3 * n};
    case Layout::CrossV: return {3 * n, 4 * n};
    }
    return {n, n};
}

int layoutResolution(Layout layout, int width, int height) {
    switch (layout) {
    case Layout::Sphere:
    case Layout::Angular: return std::min(width, height);
    case Layout::LatLong: return height;
    case Layout::CubeStrip:
    case Layout::CubeFaces: return width;
    case Layout::CrossH: return width / 4;
    case Layout::CrossV: return width / 3;
    }
    return height;
}

Status checkLayoutSize(Layout layout, int width, int height) {
    if (width < 1 || height < 1) return Status::error("image size must be at least 1×1");
    const glm::ivec2 want = layoutSizeFor(layout, layoutResolution(layout, width, height));
    if (layout == Layout::LatLong) {
        // Any aspect is usable for a latlong (texels need not be square); 2:1 is the norm.
        return {};
    }
    if (want.x != width || want.y != height || layoutResolution(layout, width, height) < 1) {
        return Status::error("a " + std::string(layoutName(layout)) + " map needs " +
                             (layout == Layout::Sphere || layout == Layout::Angular ? "a square image (N×N)"
                              : layout == Layout::CrossH ? "a 4:3 image (4N×3N)"
                              : layout == Layout::CrossV ? "a 3:4 image (3N×4N)"
                                                         : "a 1:6 image (N×6N)") +
                             ", got " + std::to_string(width) + "×" + std::to_string(height));
    }
    return {};
}

std::optional<Layout> guessLayoutFromSize(int width, int height) {
    if (width <= 0 || height <= 0) return std::nullopt;
    if (width == 2 * height) return Layout::LatLong;
    if (width == height) return Layout::Sphere;
    if (height == 6 * width) return Layout::CubeStrip;
    if (width * 3 == height * 4 && width % 4 == 0) return Layout::CrossH;
    if (width * 4 == height * 3 && width % 3 == 0) return Layout::CrossV;
    return std::nullopt;
}

Result<std::unique_ptr<Projection>> makeProjection(Layout layout, int width, int height) {
    if (width < 1 || height < 1)
        return Status::error("map size must be at least 1×1, got " + std::to_string(width) + "×" + std::to_string(height));
    if (Status s = checkLayoutSize(layout, width, height); !s) return s;
    std::unique_ptr<Projection> p;
    switch (layout) {
    case Layout::Sphere: p = makeSphereProjection(width, height); break;
    case Layout::LatLong: p = makeLatLongProjection(width, height); break;
    case Layout::Angular: p = makeAngularProjection(width, height); break;
    case Layout::CubeStrip:
    case Layout::CrossH:
    case Layout::CrossV:
    case Layout::CubeFaces: p = makeCubeProjection(layout, width, height); break;
    }
    return p;
}

glm::ivec2 matchingSize(Layout from, int width, int height, Layout to) {
    // Texels per radian where the source samples best: sphere map N/4 at the centre (ρ = sin(θ/2),
    // dρ/dθ = 1/2 at θ = 0, radius N/2), latlong H/π, angular N/(2π), cube face N/2.
    const int n = layoutResolution(from, width, height);
    double perRad = 1;
    switch (from) {
    case Layout::Sphere: perRad = n / 4.0; break;
    case Layout::LatLong: perRad = height / std::numbers::pi; break;
    case Layout::Angular: perRad = n / (2 * std::numbers::pi); break;
    default: perRad = n / 2.0; break;
    }
    int m = 1;
    switch (to) {
    case Layout::Sphere: m = int(std::lround(perRad * 4)); break;
    case Layout::LatLong: m = int(std::lround(perRad * std::numbers::pi)); break;
    case Layout::Angular: m = int(std::lround(perRad * 2 * std::numbers::pi)); break;
    default: m = int(std::lround(perRad * 2)); break;
    }
    return layoutSizeFor(to, std::max(m, 1));
}

Vec2 texelAngularExtent(const Projection& proj, int x, int y, int grid) {
    grid = std::max(1, grid);
    const auto angle = [](const Vec3& a, const Vec3& b) { return chordToAngle(glm::length(a - b)); };
    const auto at = [&](int i, int j) { return proj.pixelToDirExtended(Vec2(x + double(i) / grid, y + double(j) / grid)); };
    double ex = 0, ey = 0;
    for (int j = 0; j <= grid; ++j)
        for (int i = 0; i <= grid; ++i) {
            const Vec3 here = at(i, j);
            if (i < grid) ex = std::max(ex, angle(here, at(i + 1, j)));
            if (j < grid) ey = std::max(ey, angle(here, at(i, j + 1)));
        }
    return Vec2(ex * grid, ey * grid);
}

double uniformDensity(const Projection& proj) {
    // The sphere map is equal-area: 4π sr over the disc of diameter n px, 16/n² sr/px².
    return proj.layout() == Layout::Sphere ? 16.0 / (double(proj.width()) * proj.width()) : 0.0;
}

std::vector<double> latlongLongerSides(const Projection& proj) {
    // texelAngularExtent per row in closed form: the chord between the corners along a parallel
    // is 2·cos(lat)·sin(π/w) (largest on the edge nearer the equator), along a meridian
    // 2·sin(π/(2h)); converted to an angle the way texelAngularExtent does.
    const double w = proj.width(), h = proj.height();
    std::vector<double> side(size_t(proj.height()));
    for (int y = 0; y < proj.height(); ++y) {
        const double top = (0.5 - double(y) / h) * kPi, bottom = (0.5 - double(y + 1) / h) * kPi;
        const double cosMax = std::max(std::abs(std::cos(top)), std::abs(std::cos(bottom)));
        side[size_t(y)] = std::max(chordToAngle(2.0 * cosMax * std::sin(kPi / w)), chordToAngle(2.0 * std::sin(kPi / (2.0 * h))));
    }
    return side;
}

glm::ivec2 inwardTexel(const Projection& proj, int x, int y) {
    const Chart c = proj.chartAt(Vec2(x + 0.5, y + 0.5));
    if (x + 1 >= c.x1 && x - 1 >= c.x0) --x;
    if (y + 1 >= c.y1 && y - 1 >= c.y0) --y;
    return {x, y};
}

double texelLongerSide(const Projection& proj, int x, int y) {
    const glm::ivec2 t = inwardTexel(proj, x, y);
    const Vec2 e = texelAngularExtent(proj, t.x, t.y, 1);
    return std::max(e.x, e.y);
}

LongerSides longerSidesTable(const Projection& proj, int threads) {
    const Chart c = proj.chartAt(Vec2(0.5, 0.5));
    LongerSides t;
    if (c.x1 - c.x0 < 2 || c.y1 - c.y0 < 2) return t;
    t.w = c.x1 - c.x0;
    t.h = c.y1 - c.y0;
    t.sides.resize(size_t(t.w) * size_t(t.h));
    parallelFor(t.h, 8, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < t.w; ++x) t.sides[size_t(y) * size_t(t.w) + size_t(x)] = texelLongerSide(proj, c.x0 + x, c.y0 + y);
    });
    return t;
}

Vec3 safeNormalizeScaled(const Vec3& v) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return Vec3(0, 0, 1);
    const double s = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    if (s == 0 || !std::isfinite(s)) return Vec3(0, 0, 1);
    const Vec3 w = v / s;  // largest component ±1: no overflow or underflow in the squares
    return w / std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z);
}

Mat3 rotationFromYawPitchRoll(double yawDeg, double pitchDeg, double rollDeg) {
    const double d = std::numbers::pi / 180.0;
    const double cy = std::cos(yawDeg * d), sy = std::sin(yawDeg * d);
    const double cp = std::cos(pitchDeg * d), sp = std::sin(pitchDeg * d);
    const double cr = std::cos(rollDeg * d), sr = std::sin(rollDeg * d);
    // glm matrices are column-major: Mat3(col0, col1, col2).
    const Mat3 ry(Vec3(cy, 0, -sy), Vec3(0, 1, 0), Vec3(sy, 0, cy));
    const Mat3 rx(Vec3(1, 0, 0), Vec3(0, cp, sp), Vec3(0, -sp, cp));
    const Mat3 rz(Vec3(cr, sr, 0), Vec3(-sr, cr, 0), Vec3(0, 0, 1));
    return ry * rx * rz;
}

} // namespace sphmap
