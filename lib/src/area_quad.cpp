#include "area_quad.h"

#include <algorithm>
#include <cmath>

#include "projection_impl.h"
#include "sphmap/parallel.h"

namespace sphmap::area {

namespace {

// The box over the source's texels as constant squares is first-order accurate where it cuts
// texels, so small or thin footprints keep the interpolated (bicubic) sub-samples, which are more
// accurate there; from 3 source texels of area and 1 across the quad is as good and exact for a
// lone texel. Not 4: a 2:1 reduction's footprints are 4 texels exactly, and rounding would pick
// either path.
constexpr double kMinQuadArea = 3.0;
constexpr double kMinQuadWidth = 1.0;
// The footprint's centre may sit this fraction of √area off its corners' mean (across a long,
// thin one: see fairQuadArea): a bend that moves the quad's sides by about a quarter of that,
// 0.5 % of its size.
constexpr double kBend = 0.02;
// ... or this many source pixels, whichever is more: a misplacement far below a source texel.
constexpr double kBendPx = 0.05;

} // namespace

SourceOmega::SourceOmega(const Projection& p, int threads) : p_(p), w_(p.width()), h_(p.height()) {
    const Layout l = p.layout();
    if (l == Layout::LatLong) {
        kind_ = Kind::Rows;
        rows_.resize(size_t(h_));
        for (int y = 0; y < h_; ++y) rows_[size_t(y)] = p.texelSolidAngle(0, y);
        return;
    }
    if (isCubeLayout(l)) {
        kind_ = Kind::Face;
        n_ = layoutResolution(l, w_, h_);
        // Every face's texels have the same solid angles in the face's own coordinates (the
        // cube's symmetry): take the first face the image holds.
        int fx = -1, fy = -1;
        for (int cy = 0; cy * n_ < h_ && fx < 0; ++cy)
            for (int cx = 0; cx * n_ < w_ && fx < 0; ++cx)
                if (p.texelValid(cx * n_, cy * n_)) fx = cx * n_, fy = cy * n_;
        if (fx < 0) fx = fy = 0;
        face_.resize(size_t(n_) * size_t(n_));
        for (int y = 0; y < n_; ++y)
            for (int x = 0; x < n_; ++x) face_[size_t(y) * size_t(n_) + size_t(x)] = p.texelSolidAngle(fx + x, fy + y);
        return;
    }
    if (l == Layout::Sphere) {
        kind_ = Kind::Disc;
        uniform_ = uniformDensity(p);
        return;
    }
    kind_ = Kind::Table;
    table_.assign(size_t(w_) * size_t(h_), 0.0);
    parallelFor(h_, 8, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w_; ++x)
                if (p.texelValid(x, y)) table_[size_t(y) * size_t(w_) + size_t(x)] = p.texelSolidAngle(x, y);
    });
}

double SourceOmega::discAt(int x, int y) const {
    // The disc of radius w/2 about the centre: a texel whose farthest corner is inside is whole
    // (its solid angle the density times one pixel); the rim's texels are cut by the disc.
    const double r = 0.5 * w_;
    const double ax = std::max(std::abs(x - r), std::abs(x + 1 - r)), ay = std::max(std::abs(y - r), std::abs(y + 1 - r));
    if (ax * ax + ay * ay <= r * r) return uniform_;
    return p_.texelValid(x, y) ? p_.texelSolidAngle(x, y) : 0.0;
}

void SourceOmega::row(int y, int x0, int n, double* out) const {
    switch (kind_) {
    case Kind::Rows: std::fill_n(out, n, rows_[size_t(y)]); return;
    case Kind::Table: std::copy_n(table_.data() + size_t(y) * size_t(w_) + size_t(x0), n, out); return;
    case Kind::Disc: {
        // Whole texels of this row: those whose farther corner in x is inside the disc at the
        // row's farther edge.
        const double r = 0.5 * w_, ay = std::max(std::abs(y - r), std::abs(y + 1 - r));
        const double half = ay < r ? std::sqrt(r * r - ay * ay) : -1.0;
        for (int i = 0; i < n; ++i) {
            const int x = x0 + i;
            const double ax = std::max(std::abs(x - r), std::abs(x + 1 - r));
            out[i] = ax <= half ? uniform_ : discAt(x, y);
        }
        return;
    }
    default:
        for (int i = 0; i < n; ++i) out[i] = at(x0 + i, y);
    }
}

void buildTable(QuadTable& t, const Image& src, const SourceOmega& omega, int x0, int x1, int y0, int y1, bool wrapX) {
    const int nc = src.channels, S = nc + 1;
    t.x0 = x0;
    t.y0 = y0;
    t.w = x1 - x0;
    t.h = y1 - y0;
    t.S = S;
    const size_t rowStride = size_t(t.w + 1) * size_t(S);
    if (t.P.size() < rowStride * size_t(t.h)) t.P.resize(rowStride * size_t(t.h));
    const int W = src.width, H = src.height;
    float lo[4] = {3.4e38f, 3.4e38f, 3.4e38f, 3.4e38f}, hi[4] = {-3.4e38f, -3.4e38f, -3.4e38f, -3.4e38f};
    std::vector<double>& om = t.omega;
    if (om.size() < size_t(t.w)) om.resize(size_t(t.w));
    for (int r = 0; r < t.h; ++r) {
        const int yy = std::clamp(y0 + r, 0, H - 1);
        double* p = t.P.data() + size_t(r) * rowStride;
        double run[5] = {0, 0, 0, 0, 0};
        for (int c = 0; c < S; ++c) p[c] = 0.0;
        // The window's columns as runs of the image's (a wrapped latlong: up to three).
        for (int k = 0; k < t.w;) {
            int xx = x0 + k, n;
            if (wrapX) {
                xx %= W;
                if (xx < 0) xx += W;
                n = std::min(t.w - k, W - xx);
            } else if (xx < 0 || xx >= W) {
                xx = std::clamp(xx, 0, W - 1);
                n = 1;
            } else {
                n = std::min(t.w - k, W - xx);
            }
            omega.row(yy, xx, n, om.data());
            const float* v = src.at(xx, yy);
            double* q = p + size_t(k + 1) * size_t(S);
            if (nc == 3) {
                for (int i = 0; i < n; ++i, v += 3, q += 4) {
                    const double o = om[size_t(i)];
                    q[0] = run[0] += double(v[0]) * o;
                    q[1] = run[1] += double(v[1]) * o;
                    q[2] = run[2] += double(v[2]) * o;
                    q[3] = run[3] += o;
                }
                v = src.at(xx, yy);
                for (int i = 0; i < n; ++i, v += 3)
                    for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], v[c]), hi[c] = std::max(hi[c], v[c]);
            } else {
                for (int i = 0; i < n; ++i, v += nc, q += S) {
                    const double o = om[size_t(i)];
                    for (int c = 0; c < nc; ++c) {
                        q[c] = run[c] += double(v[c]) * o;
                        lo[c] = std::min(lo[c], v[c]);
                        hi[c] = std::max(hi[c], v[c]);
                    }
                    q[nc] = run[nc] += o;
                }
            }
            k += n;
        }
    }
    std::copy_n(lo, 4, t.lo);
    std::copy_n(hi, 4, t.hi);
}

namespace {

// edgeIntegral for S values per table entry. The edge is walked texel by texel (a 2-D DDA): the
// parameter s ∈ [0, 1] of the next column and row crossings, the texel (j, k) between them.
template <int S>
void edgeIntegralT(const QuadTable& t, double xa, double ya, double xb, double yb, double* acc) {
    const double dy = yb - ya;
    if (dy == 0) return;
    xa -= t.x0;
    xb -= t.x0;
    ya -= t.y0;
    yb -= t.y0;
    const double dx = xb - xa;
    const int s = S > 0 ? S : t.S;
    // Column crossings at s = (kx − xa) / dx, kx stepping by ±1, and the first column.
    double sx = 2, stepSx = 0;
    int k, stepK = 0;
    if (dx > 0) {
        k = int(std::floor(xa));
        sx = (k + 1 - xa) / dx;
        stepSx = 1 / dx;
        stepK = 1;
    } else if (dx < 0) {
        k = int(std::ceil(xa)) - 1;
        sx = (k - xa) / dx;
        stepSx = -1 / dx;
        stepK = -1;
    } else {
        k = int(std::floor(xa));
    }
    int j, stepJ;
    double sy, stepSy;
    if (dy > 0) {
        j = int(std::floor(ya));
        sy = (j + 1 - ya) / dy;
        stepSy = 1 / dy;
        stepJ = 1;
    } else {
        j = int(std::ceil(ya)) - 1;
        sy = (j - ya) / dy;
        stepSy = -1 / dy;
        stepJ = -1;
    }
    const size_t rowStride = size_t(t.w + 1) * size_t(s);
    const double* P = t.P.data();
    double sum[S > 0 ? S : 5] = {};
    double s0 = 0;
    // Branch-free steps (which crossing comes next is data: a branch on it mispredicts half the
    // time). A piece of zero length adds 0.
    for (;;) {
        const double s1 = std::min(std::min(sx, sy), 1.0);
        const int jj = std::clamp(j, 0, t.h - 1), kk = std::clamp(k, 0, t.w - 1);
        const double xm = xa + dx * (0.5 * (s0 + s1));
        const double fr = xm - kk, w = dy * (s1 - s0);
        const double* p = P + size_t(jj) * rowStride + size_t(kk) * size_t(s);
        for (int c = 0; c < s; ++c) sum[c] += w * (p[c] + fr * (p[s + c] - p[c]));
        if (s1 >= 1) break;
        const bool cx = sx <= s1, cy = sy <= s1;
        k += cx ? stepK : 0;
        j += cy ? stepJ : 0;
        sx += double(cx) * stepSx;
        sy += double(cy) * stepSy;
        s0 = s1;
    }
    for (int c = 0; c < s; ++c) acc[c] += sum[c];
}

} // namespace

void edgeIntegral(const QuadTable& t, double xa, double ya, double xb, double yb, double* acc) {
    switch (t.S) {
    case 4: return edgeIntegralT<4>(t, xa, ya, xb, yb, acc);
    case 5: return edgeIntegralT<5>(t, xa, ya, xb, yb, acc);
    case 2: return edgeIntegralT<2>(t, xa, ya, xb, yb, acc);
    default: return edgeIntegralT<0>(t, xa, ya, xb, yb, acc);
    }
}

void quadIntegral(const QuadTable& t, const double qx[4], const double qy[4], double* out) {
    for (int c = 0; c < t.S; ++c) out[c] = 0.0;
    for (int e = 0; e < 4; ++e) {
        const int a = e, b = (e + 1) & 3;
        edgeIntegral(t, qx[a], qy[a], qx[b], qy[b], out);
    }
}

double fairQuadArea(const double qx[4], const double qy[4], double cx, double cy, double maxExtent, QuadVerdict* verdict) {
    QuadVerdict dummy;
    QuadVerdict& v = verdict ? *verdict : dummy;
    v = QuadVerdict::Small;
    double area2 = 0;
    for (int i = 0; i < 4; ++i) {
        const int j = (i + 1) & 3;
        area2 += qx[i] * qy[j] - qx[j] * qy[i];
    }
    const double area = 0.5 * area2;
    if (!(std::abs(area) >= kMinQuadArea)) return 0;  // NaN fails too
    // The mid-lines (the width across the longer one: area / its length).
    const double ax = 0.5 * (qx[1] + qx[2] - qx[0] - qx[3]), ay = 0.5 * (qy[1] + qy[2] - qy[0] - qy[3]);
    const double bx = 0.5 * (qx[3] + qx[2] - qx[0] - qx[1]), by = 0.5 * (qy[3] + qy[2] - qy[0] - qy[1]);
    const double la2 = ax * ax + ay * ay, lb2 = bx * bx + by * by;
    if (area * area < kMinQuadWidth * kMinQuadWidth * std::max(la2, lb2)) {
        v = QuadVerdict::Thin;
        return 0;
    }
    const double lo = std::min({qx[0], qx[1], qx[2], qx[3]}), hi = std::max({qx[0], qx[1], qx[2], qx[3]});
    const double bo = std::min({qy[0], qy[1], qy[2], qy[3]}), to = std::max({qy[0], qy[1], qy[2], qy[3]});
    v = QuadVerdict::Bent;  // large and wide enough: what fails from here on is the map's shape
    if (!(hi - lo <= maxExtent && to - bo <= maxExtent)) return 0;
    for (int i = 0; i < 4; ++i) {
        const int p = (i + 3) & 3, n = (i + 1) & 3;
        const double turn = (qx[i] - qx[p]) * (qy[n] - qy[i]) - (qy[i] - qy[p]) * (qx[n] - qx[i]);
        if (!(turn * area > 0)) return 0;
    }
    // The centre's offset from the corners' mean. Across the texel it measures how the map bends
    // its sides. Along a long, thin footprint (a sphere map's outermost rings: slices 40 source
    // pixels long and 1/20 wide around the point opposite the view) it measures only how
    // unevenly the map spaces the texel's length, which leaves its straight sides where they
    // are; it is then allowed up to a quarter of that length.
    const double mx = 0.25 * (qx[0] + qx[1] + qx[2] + qx[3]), my = 0.25 * (qy[0] + qy[1] + qy[2] + qy[3]);
    const double dx = cx - mx, dy = cy - my;
    const double tol2 = std::max(kBend * kBend * std::abs(area), kBendPx * kBendPx);
    // Long and thin: the longer mid-line more than 4× the width across it (area / length; the
    // other mid-line may be as long where the texel is sheared).
    if (std::max(la2, lb2) * std::max(la2, lb2) > 16 * area * area) {
        const double ux = la2 >= lb2 ? ax : bx, uy = la2 >= lb2 ? ay : by, l2 = std::max(la2, lb2);
        const double along = (dx * ux + dy * uy), across = (dx * uy - dy * ux);  // × length
        if (!(across * across <= tol2 * l2 && along * along <= 0.0625 * l2 * l2)) return 0;
    } else if (!(dx * dx + dy * dy <= tol2)) {
        return 0;
    }
    v = QuadVerdict::Fair;
    return area;
}

} // namespace sphmap::area
