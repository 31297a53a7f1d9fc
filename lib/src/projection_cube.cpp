// Cube maps: six faces with OpenEXR's face order and axes (ImfEnvmap.h), placed in a vertical
// strip (OpenEXR's layout), a horizontal or vertical cross, or six files (stored as a strip).
//
// Each face is seen from inside the cube: direction = c + a·u + b·v with a, b in [−1, 1] growing
// to the right and down in the face image. The table is derived from ImfEnvmap's
// pixelPosition/direction pairs (their texel centres sit on the face edges; ours at +0.5).
#include <algorithm>
#include <array>
#include <cmath>

#include "fast_kernels.h"
#include "projection_impl.h"

namespace sphmap {

namespace {

struct FaceAxes {
    Vec3 c, u, v;
};

// Face order +X, −X, +Y, −Y, +Z, −Z.
const std::array<FaceAxes, 6> kFaces = {{
    {{1, 0, 0}, {0, 0, 1}, {0, -1, 0}},
    {{-1, 0, 0}, {0, 0, -1}, {0, -1, 0}},
    {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},
    {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
    {{0, 0, 1}, {-1, 0, 0}, {0, -1, 0}},
    {{0, 0, -1}, {1, 0, 0}, {0, -1, 0}},
}};

struct Placement {
    int col, row;
    bool rotated;  // turned 180° in the image
};

// Where each face (in face order) sits, in face-size cells. The crosses centre +Z (the centre of
// the latlong and of the sphere map); ±Y (and −Z in the vertical cross) are turned 180° so that
// every shared edge in the image is shared on the cube.
std::array<Placement, 6> placementsFor(Layout layout) {
    switch (layout) {
    case Layout::CrossH: return {{{0, 1, false}, {2, 1, false}, {1, 0, true}, {1, 2, true}, {1, 1, false}, {3, 1, false}}};
    case Layout::CrossV: return {{{0, 1, false}, {2, 1, false}, {1, 0, true}, {1, 2, true}, {1, 1, false}, {1, 3, true}}};
    default: return {{{0, 0, false}, {0, 1, false}, {0, 2, false}, {0, 3, false}, {0, 4, false}, {0, 5, false}}};
    }
}

// Edge directions are placed this fraction of a face inside their face (toImage), so that a
// position held in float stays on its own face: at six faces' height a float's half ulp is at most
// 6·2⁻²⁴ ≈ 3.6e-7 of a face, under 5e-7. The cost is the round trip of a direction on a face's far
// edge: 5e-7 of a face is 1e-6 in tangent units, at most 5e-7 rad (dθ/ds ≤ 1/2 at the edge);
// test_stress_projection bounds those directions at 6e-7 rad and every other at 1e-7.
constexpr double kEdgeNudge = 5e-7;

// F(x, y) = atan2(x·y, sqrt(x² + y² + 1)): solid angle of the face rectangle [0,x]×[0,y].
double cornerSolidAngle(double x, double y) { return std::atan2(x * y, std::sqrt(x * x + y * y + 1.0)); }

class CubeProjection final : public Projection {
public:
    CubeProjection(Layout layout, int w, int h)
        : Projection(w, h), layout_(layout), n_(layoutResolution(layout, w, h)), place_(placementsFor(layout)) {
        cellFace_.fill(-1);
        for (int f = 0; f < 6; ++f) cellFace_[place_[f].row * 4 + place_[f].col] = f;
    }
    Layout layout() const override { return layout_; }

    std::optional<Vec2> dirToPixel(const Vec3& dir) const override {
        const Vec3 d = safeNormalize(dir);
        const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
        int f;
        if (ax >= ay && ax >= az) f = d.x >= 0 ? 0 : 1;
        else if (ay >= az) f = d.y >= 0 ? 2 : 3;
        else f = d.z >= 0 ? 4 : 5;
        const FaceAxes& fa = kFaces[f];
        const double depth = glm::dot(d, fa.c);
        const double a = std::clamp(glm::dot(d, fa.u) / depth, -1.0, 1.0);
        const double b = std::clamp(glm::dot(d, fa.v) / depth, -1.0, 1.0);
        return toImage(f, (a + 1.0) * 0.5 * n_, (b + 1.0) * 0.5 * n_);
    }

    std::optional<Vec3> pixelToDir(const Vec2& p) const override {
        // Written so that NaN positions fail too.
        if (!(p.x >= 0 && p.y >= 0 && p.x <= width() && p.y <= height())) return std::nullopt;
        const int col = std::min(int(p.x / n_), width() / n_ - 1), row = std::min(int(p.y / n_), height() / n_ - 1);
        const int f = cellFace_[row * 4 + col];
        if (f < 0) return std::nullopt;
        return dirInFace(f, p);
    }

    Vec3 pixelToDirExtended(const Vec2& p) const override {
        const Chart c = chartAt(p);
        return dirInFace(faceOfChart(c), p);
    }

    Vec3 dirInChart(const Vec2& p, const Chart& chart) const { return dirInFace(faceOfChart(chart), p); }

    // dirInChart's inverse: where dir meets the plane of chart's face, in image pixels (past the
    // face's cell where dir lies on another face); none where dir does not reach the plane.
    std::optional<Vec2> pixelInChart(const Vec3& dir, const Chart& chart) const {
        const int f = faceOfChart(chart);
        const FaceAxes& fa = kFaces[f];
        const double depth = glm::dot(dir, fa.c);
        if (!(depth > 1e-6 * glm::length(dir))) return std::nullopt;
        double lx = (glm::dot(dir, fa.u) / depth + 1.0) * 0.5 * n_, ly = (glm::dot(dir, fa.v) / depth + 1.0) * 0.5 * n_;
        if (place_[f].rotated) lx = n_ - lx, ly = n_ - ly;
        return Vec2(place_[f].col * n_ + lx, place_[f].row * n_ + ly);
    }

    bool texelValid(int x, int y) const override {
        if (x < 0 || y < 0 || x >= width() || y >= height()) return false;
        return cellFace_[(y / n_) * 4 + x / n_] >= 0;
    }

    void rowToDirs(double x0, double step, double y, int count, double* dx, double* dy, double* dz,
                   std::uint8_t* valid) const override {
        const int row = std::clamp(int(y / n_), 0, height() / n_ - 1);
        forEachCell(x0, step, count, [&](int i0, int i1, int col) {
            const int f = cellFace_[row * 4 + col];
            if (f < 0) {
                for (int i = i0; i < i1; ++i) dx[i] = dy[i] = 0, dz[i] = 1, valid[i] = 0;
                return;
            }
            // faceCoords per texel, the face's axes hoisted (one branch-free loop per face).
            const FaceAxes& fa = kFaces[f];
            const FaceRow fr = faceRow(f, y);
            const double bx = fr.b * fa.v.x, by = fr.b * fa.v.y, bz = fr.b * fa.v.z;
            for (int i = i0; i < i1; ++i) {
                const double a = fr.a(x0 + i * step);
                // In pixelToDir's order of operations: the same bits as the scalar form.
                const double vx = fa.c.x + a * fa.u.x + bx, vy = fa.c.y + a * fa.u.y + by, vz = fa.c.z + a * fa.u.z + bz;
                const double inv = 1.0 / std::sqrt(vx * vx + vy * vy + vz * vz);  // length in [1, √3]
                dx[i] = vx * inv;
                dy[i] = vy * inv;
                dz[i] = vz * inv;
                valid[i] = 1;
            }
        });
    }

    void rowDensities(double x0, double step, double y, int count, double* out) const override {
        if (!(y >= 0 && y <= height())) {
            std::fill_n(out, count, 0.0);
            return;
        }
        const int row = std::min(int(y / n_), height() / n_ - 1);
        const double k = 4.0 / (double(n_) * n_), w = width();
        forEachCell(x0, step, count, [&](int i0, int i1, int col) {
            const int f = cellFace_[row * 4 + col];
            if (f < 0) {
                std::fill(out + i0, out + i1, 0.0);
                return;
            }
            const FaceRow fr = faceRow(f, y);
            for (int i = i0; i < i1; ++i) {
                const double x = x0 + i * step, a = fr.a(x);
                const double r2 = 1.0 + a * a + fr.b * fr.b;
                out[i] = (x >= 0 && x <= w) ? k / (r2 * std::sqrt(r2)) : 0.0;
            }
        });
    }

    void dirsToPixels(int count, const double* dx, const double* dy, const double* dz, double* px, double* py,
                      std::uint8_t* flags) const override {
        constexpr int kBlock = 256;
        std::uint8_t face[kBlock];
        for (int i0 = 0; i0 < count; i0 += kBlock) {
            const int m = std::min(kBlock, count - i0);
            fast::cubeDirsToFaces(m, {dx + i0, dy + i0, dz + i0}, px + i0, py + i0, face, flags + i0, n_);
            for (int j = 0; j < m; ++j) {
                const int i = i0 + j;
                if (flags[i] != fast::kOnMap) continue;
                const Vec2 p = toImage(face[j], px[i], py[i]);
                px[i] = p.x;
                py[i] = p.y;
                // Interior: the 2×2 texels from floor(p − 0.5) lie in p's face cell.
                const Placement& pl = place_[face[j]];
                const double fx = std::floor(p.x - 0.5), fy = std::floor(p.y - 0.5);
                const double cx = pl.col * n_, cy = pl.row * n_;
                if (fx >= cx && fx + 1 < cx + n_ && fy >= cy && fy + 1 < cy + n_) flags[i] = fast::kInterior;
            }
        }
        redoExactly(*this, count, dx, dy, dz, px, py, flags);
    }

    Chart chartAt(const Vec2& q) const override {
        // The face cell containing p; outside every face, the nearest face cell. A non-finite
        // position is taken as the origin.
        const Vec2 p = std::isfinite(q.x) && std::isfinite(q.y) ? glm::clamp(q, Vec2(-1e9), Vec2(1e9)) : Vec2(0.0);
        int col = std::clamp(int(std::floor(p.x / n_)), 0, width() / n_ - 1);
        int row = std::clamp(int(std::floor(p.y / n_)), 0, height() / n_ - 1);
        if (cellFace_[row * 4 + col] < 0) {
            double best = 1e300;
            for (int f = 0; f < 6; ++f) {
                const double cx = (place_[f].col + 0.5) * n_, cy = (place_[f].row + 0.5) * n_;
                const double dd = (cx - p.x) * (cx - p.x) + (cy - p.y) * (cy - p.y);
                if (dd < best) {
                    best = dd;
                    col = place_[f].col;
                    row = place_[f].row;
                }
            }
        }
        return Chart{col * n_, row * n_, (col + 1) * n_, (row + 1) * n_};
    }

    double texelSolidAngle(int x, int y) const override {
        if (!texelValid(x, y)) return 0;
        const int f = cellFace_[(y / n_) * 4 + x / n_];
        double lx = x - place_[f].col * n_, ly = y - place_[f].row * n_;
        const double s = 2.0 / n_;
        const double a0 = lx * s - 1, b0 = ly * s - 1, a1 = a0 + s, b1 = b0 + s;
        return cornerSolidAngle(a1, b1) - cornerSolidAngle(a0, b1) - cornerSolidAngle(a1, b0) + cornerSolidAngle(a0, b0);
    }

    double solidAngleDensity(const Vec2& p) const override {
        if (!(p.x >= 0 && p.y >= 0 && p.x <= width() && p.y <= height())) return 0;
        const int col = std::min(int(p.x / n_), width() / n_ - 1), row = std::min(int(p.y / n_), height() / n_ - 1);
        const int f = cellFace_[row * 4 + col];
        if (f < 0) return 0;
        const Vec2 ab = faceCoords(f, p);
        const double r2 = 1.0 + ab.x * ab.x + ab.y * ab.y;
        return (4.0 / (double(n_) * n_)) / (r2 * std::sqrt(r2));
    }

private:
    // faceCoords along one image row y of face f: b for the row, a(x) per position (the same
    // operations as faceCoords, so the same bits).
    struct FaceRow {
        bool turned;
        double ox, n, b;
        double a(double x) const {
            const double lx = x - ox;
            return (turned ? n - lx : lx) / n * 2.0 - 1.0;
        }
    };
    FaceRow faceRow(int f, double y) const {
        const bool turned = place_[f].rotated;
        const double ly = y - place_[f].row * n_;
        return {turned, double(place_[f].col * n_), double(n_), (turned ? n_ - ly : ly) / n_ * 2.0 - 1.0};
    }

    // Calls fn(i0, i1, col) for the runs of positions x0 + i·step (i < count) in one cell column,
    // col = int(x / n) clamped to the layout's columns, as solidAngleDensity and the scalar row
    // take it per position (any step: the runs are found for step > 0 and checked per position).
    template <class Fn>
    void forEachCell(double x0, double step, int count, Fn&& fn) const {
        const int cols = width() / n_;
        const auto colAt = [&](int i) { return std::clamp(int((x0 + i * step) / n_), 0, cols - 1); };
        for (int i = 0; i < count;) {
            const int col = colAt(i);
            // The run's end from the column's right edge, then corrected to the per-position rule.
            const double guess = std::ceil(((col + 1) * double(n_) - x0) / step);  // NaN or ±Inf for step ≤ 0: i + 1
            int e = col == cols - 1 ? count : guess >= count ? count : guess > i + 1 ? int(guess) : i + 1;
            while (e > i + 1 && colAt(e - 1) != col) --e;
            while (e < count && colAt(e) == col) ++e;
            fn(i, e, col);
            i = e;
        }
    }

    int faceOfChart(const Chart& c) const { return std::max(0, cellFace_[(c.y0 / n_) * 4 + c.x0 / n_]); }

    // Face coordinates (a, b) of image position p taken in face f's cell (unbounded).
    Vec2 faceCoords(int f, const Vec2& p) const {
        double lx = p.x - place_[f].col * n_, ly = p.y - place_[f].row * n_;
        if (place_[f].rotated) {
            lx = n_ - lx;
            ly = n_ - ly;
        }
        return Vec2(lx / n_ * 2.0 - 1.0, ly / n_ * 2.0 - 1.0);
    }

    Vec3 dirInFace(int f, const Vec2& p) const {
        const Vec2 ab = faceCoords(f, p);
        const FaceAxes& fa = kFaces[f];
        return safeNormalize(fa.c + ab.x * fa.u + ab.y * fa.v);
    }

    Vec2 toImage(int f, double lx, double ly) const {
        if (place_[f].rotated) {
            lx = n_ - lx;
            ly = n_ - ly;
        }
        // Keep the position inside the face's cell (a boundary direction lands on its own face).
        const double eps = kEdgeNudge * n_;
        lx = std::clamp(lx, 0.0, n_ - eps);
        ly = std::clamp(ly, 0.0, n_ - eps);
        return Vec2(place_[f].col * n_ + lx, place_[f].row * n_ + ly);
    }

    Layout layout_;
    int n_;
    std::array<Placement, 6> place_;
    std::array<int, 24> cellFace_;
};

} // namespace

std::unique_ptr<Projection> makeCubeProjection(Layout layout, int w, int h) {
    return std::make_unique<CubeProjection>(layout, w, h);
}

Vec3 pixelToDirExtendedInChart(const Projection& proj, const Vec2& pixel, const Chart& chart) {
    if (auto* cube = dynamic_cast<const CubeProjection*>(&proj)) return cube->dirInChart(pixel, chart);
    return proj.pixelToDirExtended(pixel);
}

std::optional<Vec2> dirToPixelInChart(const Projection& proj, const Vec3& dir, const Chart& chart) {
    if (auto* cube = dynamic_cast<const CubeProjection*>(&proj)) return cube->pixelInChart(dir, chart);
    return proj.dirToPixel(dir);
}

} // namespace sphmap
