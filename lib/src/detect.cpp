// Finding the mirror ball: coarse candidates (Hough circles on a reduced image, plus
// frame-centred guesses for pre-cropped balls), each refined on the reduced image by edge
// points along rays and a robust fit (the cone where the camera is known, else a circle) and
// scored by the contrast across it; the chosen one refined again at full resolution with
// sub-pixel edge points and the rim model (docs/crop.md, "Finding the ball").
#include "sphmap/detect.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "sphmap/parallel.h"
#include "sphere_math.h"

namespace sphmap {

namespace {

// Candidates scoring at least this share of the best one count as fitting nearly as well.
constexpr double kNearlyAsGood = 0.85;
// Radial derivatives (tonemapped luminance per pixel) at or below this are no edge.
constexpr double kNoEdge = 1e-5;
// On the full-resolution pass, the outermost edge of at least this share of the strongest on a ray.
constexpr double kOuterShare = 0.4;

// Tonemapped luminance: sqrt(L / (1 + L)), monotone and bounded so that HDR highlights do not
// swamp the edge search and 8-bit photos keep roughly their encoded contrast.
inline float tonemap(const float* p, int channels) {
    double L = channels >= 3 ? 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2] : p[0];
    if (!(L > 0)) L = 0;  // NaN and negatives
    if (L > 1e30) L = 1e30;
    return float(std::sqrt(L / (1.0 + L)));
}

// A gray view: either its own pixels (the reduced image) or the photo itself, tonemapped on the
// fly (the full-resolution search reads only a band around the outline).
struct Gray {
    int w = 0, h = 0;
    std::vector<float> v;
    const Image* photo = nullptr;
    float at(int x, int y) const {
        return photo ? tonemap(photo->at(x, y), photo->channels) : v[size_t(y) * size_t(w) + size_t(x)];
    }
    // Bilinear at a continuous position (pixel centres at +0.5), clamped to the image.
    float sample(double x, double y) const {
        const double fx = std::clamp(x - 0.5, 0.0, double(w - 1)), fy = std::clamp(y - 0.5, 0.0, double(h - 1));
        const int x0 = std::min(int(fx), std::max(0, w - 2)), y0 = std::min(int(fy), std::max(0, h - 2));
        const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
        const float ax = float(fx - x0), ay = float(fy - y0);
        const float v00 = at(x0, y0), v10 = at(x1, y0), v01 = at(x0, y1), v11 = at(x1, y1);
        const float a = v00 + ax * (v10 - v00);
        const float b = v01 + ax * (v11 - v01);
        return a + ay * (b - a);
    }
    bool inside(double x, double y, double margin) const {
        return x >= margin && y >= margin && x <= w - margin && y <= h - margin;
    }
};

Gray fullView(const Image& img) {
    Gray g;
    g.w = img.width;
    g.h = img.height;
    g.photo = &img;
    return g;
}

// The photo reduced by an integer factor k: the mean luminance of each k×k block (the last row
// and column of blocks hold what the photo has), then tonemapped. One pass over the photo.
Gray reduce(const Image& img, int k) {
    Gray out;
    out.w = (img.width + k - 1) / k;
    out.h = (img.height + k - 1) / k;
    out.v.assign(size_t(out.w) * size_t(out.h), 0.0f);
    const int c = img.channels;
    parallelFor(out.h, 4, 0, [&](int by0, int by1) {
        std::vector<double> acc(size_t(out.w));
        for (int by = by0; by < by1; ++by) {
            std::fill(acc.begin(), acc.end(), 0.0);
            const int y0 = by * k, y1 = std::min(img.height, y0 + k);
            for (int y = y0; y < y1; ++y) {
                const float* p = img.at(0, y);
                for (int x = 0; x < img.width; ++x, p += c) {
                    double L = c >= 3 ? 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2] : p[0];
                    if (!(L > 0)) L = 0;  // NaN and negatives
                    acc[size_t(x / k)] += std::min(L, 1e30);
                }
            }
            for (int bx = 0; bx < out.w; ++bx) {
                const int n = (std::min(img.width, (bx + 1) * k) - bx * k) * (y1 - y0);
                const float L = float(acc[size_t(bx)] / n);
                out.v[size_t(by) * size_t(out.w) + size_t(bx)] = tonemap(&L, 1);
            }
        }
    });
    return out;
}

struct Peak {
    double r = 0;
    double strength = 0;
};

// Local maxima of |d/dr| of the tangentially averaged, Gaussian-smoothed radial profile on
// [r0, r1] along the ray c + r·u. Empty `valid` when too little of the window is in the image.
struct RayProfile {
    bool valid = false;
    std::vector<Peak> peaks;  // strongest first
};

RayProfile rayPeaks(const Gray& g, const Vec2& c, const Vec2& u, double r0, double r1, double sigma, double step,
                    size_t maxPeaks = 4) {
    RayProfile out;
    r0 = std::max(r0, 2.0);
    const Vec2 t(-u.y, u.x);
    const double pad = 3.0 * sigma;
    // Keep the part of [r0 − pad, r1 + pad] that lies in the image (a ball cut by the frame).
    const double margin = 1.0 + std::max(1.0, sigma);
    double lo = r0 - pad, hi = r1 + pad;
    const auto in = [&](double r) { const Vec2 p = c + r * u; return g.inside(p.x, p.y, margin); };
    if (!in(lo) && !in(hi)) {
        // Both ends outside: find an inside stretch, if any, by scanning.
        double a = -1;
        for (double r = lo; r <= hi; r += step) if (in(r)) { a = r; break; }
        if (a < 0) return out;
        lo = a;
    }
    while (lo < hi && !in(lo)) lo += step;
    while (hi > lo && !in(hi)) hi -= step;
    if (hi - lo < 0.5 * (r1 - r0) + 2 * pad) return out;
    const int n = int((hi - lo) / step) + 1;
    if (n < 8) return out;
    std::vector<float> prof(static_cast<size_t>(n));
    const double tw = std::max(1.0, sigma);
    for (int i = 0; i < n; ++i) {
        const Vec2 p = c + (lo + i * step) * u;
        prof[size_t(i)] = (g.sample(p.x - tw * t.x, p.y - tw * t.y) + g.sample(p.x, p.y) + g.sample(p.x + tw * t.x, p.y + tw * t.y)) / 3.0f;
    }
    // Gaussian smoothing (σ in samples), then the central-difference derivative.
    const double s = std::max(0.5, sigma / step);
    const int kr = int(std::ceil(3 * s));
    std::vector<double> k(static_cast<size_t>(2 * kr + 1));
    double ks = 0;
    for (int i = -kr; i <= kr; ++i) ks += k[size_t(i + kr)] = std::exp(-0.5 * i * i / (s * s));
    std::vector<double> sm(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
        double acc = 0, wsum = 0;
        for (int j = -kr; j <= kr; ++j) {
            const int q = i + j;
            if (q < 0 || q >= n) continue;
            acc += k[size_t(j + kr)] * prof[size_t(q)];
            wsum += k[size_t(j + kr)];
        }
        sm[size_t(i)] = acc / wsum;
    }
    std::vector<double> d(static_cast<size_t>(n), 0.0);
    for (int i = 1; i + 1 < n; ++i) d[size_t(i)] = std::abs(sm[size_t(i + 1)] - sm[size_t(i - 1)]) / (2 * step);
    const int iLo = std::max(2, int(std::ceil((std::max(r0, lo + pad) - lo) / step)));
    const int iHi = std::min(n - 3, int(std::floor((std::min(r1, hi - pad) - lo) / step)));
    out.valid = iHi - iLo >= 3;
    for (int i = iLo; i <= iHi; ++i) {
        // A derivative this small is float rounding in a flat region (the smallest step of an
        // 8-bit photo is over 1e-3 in these units), not an edge.
        if (d[size_t(i)] <= kNoEdge || d[size_t(i)] < d[size_t(i - 1)] || d[size_t(i)] < d[size_t(i + 1)]) continue;
        if (d[size_t(i)] == d[size_t(i - 1)]) continue;  // one peak per plateau
        // Parabola through the three derivative samples.
        const double a = d[size_t(i - 1)], b = d[size_t(i)], cc = d[size_t(i + 1)];
        const double den = a - 2 * b + cc;
        const double off = den < 0 ? std::clamp(0.5 * (a - cc) / den, -0.5, 0.5) : 0.0;
        out.peaks.push_back({lo + (i + off) * step, b - 0.25 * (a - cc) * off});
    }
    std::sort(out.peaks.begin(), out.peaks.end(), [](const Peak& a, const Peak& b) { return a.strength > b.strength; });
    if (out.peaks.size() > maxPeaks) out.peaks.resize(maxPeaks);
    return out;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    const size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + long(m), v.end());
    return v[m];
}

// Tukey biweights of residuals e, the scale their MAD (at least minScale).
void tukeyWeights(const std::vector<double>& e, double minScale, std::vector<double>& w) {
    std::vector<double> ae(e.size());
    for (size_t i = 0; i < e.size(); ++i) ae[i] = std::abs(e[i]);
    const double cT = 4.685 * std::max(minScale, 1.4826 * median(ae));
    w.resize(e.size());
    for (size_t i = 0; i < e.size(); ++i) {
        const double q = e[i] / cT;
        w[i] = std::abs(q) < 1 ? (1 - q * q) * (1 - q * q) : 0.0;
    }
}

// Geometric circle fit from a start, with Tukey weights (IRLS + Gauss–Newton).
std::optional<BallOutline> robustCircle(const std::vector<Vec2>& pts, BallOutline start, double minScale,
                                        std::vector<double>* residuals) {
    if (pts.size() < 3) return std::nullopt;
    double cx = start.center.x, cy = start.center.y, r = start.meanRadius();
    std::vector<double> e(pts.size()), w(pts.size(), 1.0);
    const auto computeResiduals = [&] {
        for (size_t i = 0; i < pts.size(); ++i) e[i] = std::hypot(pts[i].x - cx, pts[i].y - cy) - r;
    };
    for (int outer = 0; outer < 12; ++outer) {
        computeResiduals();
        tukeyWeights(e, minScale, w);
        for (int gn = 0; gn < 4; ++gn) {
            double A[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, b[3] = {0, 0, 0};
            for (size_t i = 0; i < pts.size(); ++i) {
                if (w[i] <= 0) continue;
                const double dx = pts[i].x - cx, dy = pts[i].y - cy, dist = std::hypot(dx, dy);
                if (dist <= 0) continue;
                const double J[3] = {-dx / dist, -dy / dist, -1.0};
                const double res = dist - r;
                for (int a = 0; a < 3; ++a) {
                    b[a] -= w[i] * J[a] * res;
                    for (int c = 0; c < 3; ++c) A[a][c] += w[i] * J[a] * J[c];
                }
            }
            // Solve the 3×3 system (Cramer).
            const double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                               A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
            if (!(std::abs(det) > 1e-300)) return std::nullopt;
            double x[3];
            for (int col = 0; col < 3; ++col) {
                double M[3][3];
                for (int a = 0; a < 3; ++a)
                    for (int c = 0; c < 3; ++c) M[a][c] = c == col ? b[a] : A[a][c];
                x[col] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                          M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
            }
            cx += x[0];
            cy += x[1];
            r += x[2];
            if (std::abs(x[0]) + std::abs(x[1]) + std::abs(x[2]) < 1e-10 * r) break;
        }
        if (!(r > 0) || !std::isfinite(cx) || !std::isfinite(cy)) return std::nullopt;
    }
    computeResiduals();
    if (residuals) *residuals = e;
    return BallOutline::circle(Vec2(cx, cy), r);
}

// The circle of the τ-quantile of the signed distances (outward positive): least absolute
// deviations weighted τ outside and 1 − τ inside (IRLS on the geometric distances, started from
// `start`). Points more than `cut` from the start carry no weight. Used for the rim model's edge
// points, whose errors are mostly inward (docs/crop.md): τ above ½ leans on the outer ones.
std::optional<BallOutline> quantileCircle(const std::vector<Vec2>& pts, const BallOutline& start, double tau, double cut) {
    if (pts.size() < 3) return std::nullopt;
    double cx = start.center.x, cy = start.center.y, r = start.meanRadius();
    std::vector<char> use(pts.size(), 0);
    size_t used = 0;
    for (size_t i = 0; i < pts.size(); ++i)
        if (std::abs(std::hypot(pts[i].x - cx, pts[i].y - cy) - r) <= cut) use[i] = 1, ++used;
    if (used < 3) return std::nullopt;
    constexpr double kFloor = 0.02;  // px: |residual| below this counts as this (the IRLS weight stays finite)
    for (int it = 0; it < 50; ++it) {
        double A[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, b[3] = {0, 0, 0};
        for (size_t i = 0; i < pts.size(); ++i) {
            if (!use[i]) continue;
            const double dx = pts[i].x - cx, dy = pts[i].y - cy, dist = std::hypot(dx, dy);
            if (dist <= 0) continue;
            const double res = dist - r;
            const double w = (res > 0 ? tau : 1 - tau) / std::max(kFloor, std::abs(res));
            const double J[3] = {-dx / dist, -dy / dist, -1.0};
            for (int a = 0; a < 3; ++a) {
                b[a] -= w * J[a] * res;
                for (int c = 0; c < 3; ++c) A[a][c] += w * J[a] * J[c];
            }
        }
        // Gaussian elimination with partial pivoting on the 3×3 normal equations.
        double M[3][4];
        for (int a = 0; a < 3; ++a) {
            for (int c = 0; c < 3; ++c) M[a][c] = A[a][c];
            M[a][3] = b[a];
        }
        for (int k = 0; k < 3; ++k) {
            int piv = k;
            for (int a = k + 1; a < 3; ++a) if (std::abs(M[a][k]) > std::abs(M[piv][k])) piv = a;
            if (!(std::abs(M[piv][k]) > 1e-300)) return std::nullopt;
            if (piv != k) for (int c = 0; c < 4; ++c) std::swap(M[k][c], M[piv][c]);
            for (int a = k + 1; a < 3; ++a) {
                const double f = M[a][k] / M[k][k];
                for (int c = k; c < 4; ++c) M[a][c] -= f * M[k][c];
            }
        }
        double x[3];
        for (int a = 2; a >= 0; --a) {
            double sum = M[a][3];
            for (int c = a + 1; c < 3; ++c) sum -= M[a][c] * x[c];
            x[a] = sum / M[a][a];
        }
        cx += x[0];
        cy += x[1];
        r += x[2];
        if (!(r > 0) || !std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(r)) return std::nullopt;
        if (std::abs(x[0]) + std::abs(x[1]) + std::abs(x[2]) < 1e-6) break;
    }
    return BallOutline::circle(Vec2(cx, cy), r);
}

// Approximate orthogonal distance of p to an ellipse: the radial excess scaled by the local
// radius.
double ellipseResidual(const BallOutline& o, const Vec2& p) {
    const double nr = o.normalizedRadius(p);
    const double len = glm::length(p - o.center);
    return nr > 0 ? len - len / nr : 0.0;
}

std::optional<BallOutline> robustEllipse(const std::vector<Vec2>& pts, BallOutline start, double minScale,
                                         std::vector<double>* residuals) {
    if (pts.size() < 6) return std::nullopt;
    BallOutline cur = start;
    std::vector<double> e(pts.size());
    for (int it = 0; it < 6; ++it) {
        for (size_t i = 0; i < pts.size(); ++i) e[i] = ellipseResidual(cur, pts[i]);
        std::vector<double> ae(e.size());
        for (size_t i = 0; i < e.size(); ++i) ae[i] = std::abs(e[i]);
        const double scale = std::max(minScale, 1.4826 * median(ae));
        std::vector<cv::Point2f> in;
        // Subtract the centre for float precision.
        for (size_t i = 0; i < pts.size(); ++i)
            if (std::abs(e[i]) < 3.0 * scale) in.emplace_back(float(pts[i].x - start.center.x), float(pts[i].y - start.center.y));
        if (in.size() < 6) break;
        const cv::RotatedRect rr = cv::fitEllipseDirect(in);
        BallOutline o;
        o.center = start.center + Vec2(rr.center.x, rr.center.y);
        double a = 0.5 * rr.size.width, b = 0.5 * rr.size.height, ang = rr.angle * kPi / 180.0;
        if (b > a) {
            std::swap(a, b);
            ang += 0.5 * kPi;
        }
        o.semiMajor = a;
        o.semiMinor = b;
        o.angleRad = std::remainder(ang, kPi);
        if (!(a > 0) || !(b > 0) || !std::isfinite(o.center.x)) break;
        cur = o;
    }
    for (size_t i = 0; i < pts.size(); ++i) e[i] = ellipseResidual(cur, pts[i]);
    if (residuals) *residuals = e;
    return cur;
}

// The perspective silhouette: the cone of rays tangent to the ball, three parameters (its
// axis and half-angle β). An edge point's ray d lies on it when angle(d, axis) = β, so the fit
// is a small circle on the sphere of ray directions (Gauss–Newton, Tukey weights on the pixel
// distance to the cone's ellipse). Exact for a ball anywhere in the frame.
std::optional<BallCone> fitCone(const std::vector<Vec2>& pts, const BallCone& start, const PinholeCamera& cam,
                                const std::vector<double>& w0) {
    Vec3 a = glm::normalize(start.axis);
    double beta = start.betaRad;
    std::vector<Vec3> d(pts.size());
    std::vector<double> g(pts.size());
    const Vec3 optical(0, 0, -1);
    for (size_t i = 0; i < pts.size(); ++i) {
        d[i] = cam.rayThrough(pts[i]);
        // Pixels per radian across the cone, near enough for weights: f / cos² of the ray's angle
        // to the optical axis.
        const double c = std::max(0.05, glm::dot(d[i], optical));
        g[i] = cam.focalPx / (c * c);
    }
    for (int it = 0; it < 20; ++it) {
        const Vec3 helper = std::abs(a.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
        const Vec3 e1 = glm::normalize(glm::cross(a, helper)), e2 = glm::cross(a, e1);
        double A[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, b[3] = {0, 0, 0};
        for (size_t i = 0; i < pts.size(); ++i) {
            if (w0[i] <= 0) continue;
            const double ca = std::clamp(glm::dot(d[i], a), -1.0, 1.0), sa = std::sqrt(std::max(1e-12, 1 - ca * ca));
            const double res = std::acos(ca) - beta;
            const double J[3] = {-glm::dot(d[i], e1) / sa, -glm::dot(d[i], e2) / sa, -1.0};
            const double w = w0[i] * g[i] * g[i];
            for (int p = 0; p < 3; ++p) {
                b[p] -= w * J[p] * res;
                for (int q = 0; q < 3; ++q) A[p][q] += w * J[p] * J[q];
            }
        }
        cv::Matx33d M(A[0][0], A[0][1], A[0][2], A[1][0], A[1][1], A[1][2], A[2][0], A[2][1], A[2][2]);
        cv::Vec3d B(b[0], b[1], b[2]), x;
        if (!cv::solve(M, B, x, cv::DECOMP_CHOLESKY)) return std::nullopt;
        a = glm::normalize(a + x[0] * e1 + x[1] * e2);
        beta += x[2];
        if (!(beta > 0) || !(beta < 0.5 * kPi) || !std::isfinite(a.x)) return std::nullopt;
        if (std::abs(x[0]) + std::abs(x[1]) + std::abs(x[2]) < 1e-12) break;
    }
    return BallCone{a, beta};
}

// Robust cone fit from a start outline: IRLS with Tukey weights on the pixel distances to the
// cone's ellipse. Returns the cone's ellipse.
std::optional<BallOutline> robustCone(const std::vector<Vec2>& pts, const BallOutline& start, const PinholeCamera& cam,
                                      double minScale, std::vector<double>* residuals) {
    if (pts.size() < 4) return std::nullopt;
    auto cone = coneFromOutline(start, cam);
    if (!cone) return std::nullopt;
    BallOutline cur = outlineFromCone(*cone, cam);
    std::vector<double> e(pts.size()), w(pts.size(), 1.0);
    for (int outer = 0; outer < 8; ++outer) {
        for (size_t i = 0; i < pts.size(); ++i) e[i] = ellipseResidual(cur, pts[i]);
        tukeyWeights(e, minScale, w);
        auto next = fitCone(pts, *cone, cam, w);
        if (!next) return std::nullopt;
        cone = next;
        cur = outlineFromCone(*cone, cam);
    }
    for (size_t i = 0; i < pts.size(); ++i) e[i] = ellipseResidual(cur, pts[i]);
    if (residuals) *residuals = e;
    return cur;
}

std::optional<BallOutline> kasaCircle(const std::vector<Vec2>& pts) {
    if (pts.size() < 3) return std::nullopt;
    Vec2 m(0.0);
    for (const auto& p : pts) m += p;
    m /= double(pts.size());
    // x² + y² + a·x + b·y + c = 0 in centred coordinates, least squares.
    double S[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, T[3] = {0, 0, 0};
    for (const auto& p0 : pts) {
        const Vec2 p = p0 - m;
        const double row[3] = {p.x, p.y, 1.0}, rhs = -(p.x * p.x + p.y * p.y);
        for (int a = 0; a < 3; ++a) {
            T[a] += row[a] * rhs;
            for (int c = 0; c < 3; ++c) S[a][c] += row[a] * row[c];
        }
    }
    cv::Matx33d A(S[0][0], S[0][1], S[0][2], S[1][0], S[1][1], S[1][2], S[2][0], S[2][1], S[2][2]);
    cv::Vec3d B(T[0], T[1], T[2]), x;
    if (!cv::solve(A, B, x, cv::DECOMP_SVD)) return std::nullopt;
    const double cx = -0.5 * x[0], cy = -0.5 * x[1], r2 = cx * cx + cy * cy - x[2];
    if (!(r2 > 0)) return std::nullopt;
    return BallOutline::circle(m + Vec2(cx, cy), std::sqrt(r2));
}

struct Fit {
    BallOutline outline;
    std::vector<EdgePoint> edges;
    int rays = 0, valid = 0, inliers = 0;
    double rms = 0, gapDeg = 360, score = 0;
    double support = 0;  // Σ stepEvidence over the inlier rays
    bool ok = false;
};

// Edge points along rays around `start` within ±window of its outline, then a robust fit;
// repeated for each window. `tol` is the inlier distance for the score.
// The contrast across the outline on one ray: the mean of the gray values in a band just outside
// against one just inside (each `band` wide, 1 px clear of the outline), as evidence in [0, 1):
// step / (step + 0.02 + 4·noise), so that a step at the noise level counts for little and a
// clear one for nearly 1 (0.02 in tonemapped luminance is about 5 levels of an 8-bit photo).
double stepEvidence(const Gray& g, const Vec2& c, const Vec2& u, double rho, double band, double noise) {
    double in = 0, out = 0;
    int n = 0;
    for (int k = 0; k < 4; ++k) {
        const double off = 1.0 + band * (k + 0.5) / 4;
        const Vec2 a = c + (rho + off) * u, b = c + (rho - off) * u;
        if (!g.inside(a.x, a.y, 1.0) || !g.inside(b.x, b.y, 1.0)) continue;
        out += g.sample(a.x, a.y);
        in += g.sample(b.x, b.y);
        ++n;
    }
    if (n == 0) return 0;
    const double stepV = std::abs(out - in) / n;
    return stepV / (stepV + 0.02 + 4 * noise);
}

// Robust noise of a gray image: the MAD of horizontal neighbour differences, over √2.
double noiseLevel(const Gray& g, int stride = 2) {
    std::vector<double> d;
    d.reserve(size_t(g.w) * size_t(g.h) / size_t(stride * stride));
    for (int y = 0; y < g.h; y += stride)
        for (int x = 0; x + 1 < g.w; x += stride) d.push_back(std::abs(g.at(x + 1, y) - g.at(x, y)));
    return 1.4826 * median(d) / std::sqrt(2.0);
}

Fit refine(const Gray& g, BallOutline start, int rays, const std::vector<double>& windows, double sigma, double step,
           double tol, double minScale, bool ellipse, bool outermost = false, const PinholeCamera* cam = nullptr,
           double noise = 0) {
    Fit fit;
    fit.rays = rays;
    BallOutline cur = start;
    for (size_t pass = 0; pass < windows.size(); ++pass) {
        const double win = windows[pass];
        std::vector<Vec2> pts;
        std::vector<EdgePoint> edges;
        std::vector<double> angles;
        int valid = 0;
        for (int i = 0; i < rays; ++i) {
            const double phi = 2 * kPi * (i + 0.5) / rays;
            const Vec2 u(std::cos(phi), std::sin(phi));
            const double rho = glm::length(cur.pointAt(phi) - cur.center);
            const RayProfile pr = rayPeaks(g, cur.center, u, rho - win, rho + win, sigma, step);
            if (!pr.valid) continue;
            ++valid;
            if (pr.peaks.empty()) continue;
            // First pass: the strongest edge; later: the nearest of the strong ones, or with
            // `outermost`, the outermost of them (a chrome ball's rim is often a thin dark ring
            // whose outer edge is the silhouette).
            const Peak* best = &pr.peaks[0];
            if (pass > 0) {
                double bestD = 1e300;
                for (const auto& p : pr.peaks) {
                    if (p.strength < (outermost ? kOuterShare : 0.3) * pr.peaks[0].strength) continue;
                    const double dd = outermost ? -p.r : std::abs(p.r - rho);
                    if (dd < bestD) { bestD = dd; best = &p; }
                }
            }
            const Vec2 pos = cur.center + best->r * u;
            pts.push_back(pos);
            angles.push_back(phi);
            edges.push_back({pos, best->strength, false});
        }
        if (pts.size() < 6) return fit;
        std::vector<double> res;
        std::optional<BallOutline> o = cam ? robustCone(pts, cur, *cam, minScale, &res)
                                       : ellipse && pass + 1 == windows.size() ? robustEllipse(pts, cur, minScale, &res)
                                                                               : robustCircle(pts, cur, minScale, &res);
        if (!o) return fit;
        // Reject fits that ran away from the search window (a fit of clutter).
        if (glm::length(o->center - cur.center) > 2 * win + 0.5 * cur.meanRadius() || o->meanRadius() < 4) return fit;
        cur = *o;
        fit.valid = valid;
        fit.inliers = 0;
        double ss = 0;
        std::vector<double> inAngles;
        for (size_t i = 0; i < pts.size(); ++i) {
            const bool in = std::abs(res[i]) <= tol;
            edges[i].inlier = in;
            if (in) {
                ++fit.inliers;
                ss += res[i] * res[i];
                inAngles.push_back(angles[i]);
            }
        }
        fit.rms = fit.inliers ? std::sqrt(ss / fit.inliers) : 0;
        fit.gapDeg = 360;
        if (inAngles.size() >= 2) {
            double gap = 2 * kPi - (inAngles.back() - inAngles.front());
            for (size_t i = 1; i < inAngles.size(); ++i) gap = std::max(gap, inAngles[i] - inAngles[i - 1]);
            fit.gapDeg = gap * 180 / kPi;
        }
        fit.edges = std::move(edges);
        if (pass + 1 == windows.size()) {
            // Support: the contrast across the outline on the rays whose edge lies on it.
            fit.support = 0;
            for (size_t i = 0; i < pts.size(); ++i) {
                if (!fit.edges[i].inlier) continue;
                const Vec2 u(std::cos(angles[i]), std::sin(angles[i]));
                const double rho = glm::length(cur.pointAt(angles[i]) - cur.center);
                fit.support += stepEvidence(g, cur.center, u, rho, std::max(1.5, 0.03 * rho), noise);
            }
        }
    }
    fit.outline = cur;
    fit.ok = fit.valid > 0;
    // Inlier share of the rays that could see an edge, discounted when little of the outline
    // is in the frame.
    if (fit.ok) fit.score = fit.support / fit.valid * (0.5 + 0.5 * double(fit.valid) / rays);
    return fit;
}

// ---- the rim model (sub-pixel). A perfect mirror reflects at its silhouette the ray's own
// direction, and just inside it directions that turn away as the square root of the depth (the
// normal tilts as √(2x/R) at depth x): the profile across the rim is continuous with the
// background and has a square-root cusp inside, so its steepest change lies inside the
// silhouette, by a fraction of the blur. A real ball adds a step (reflectance below 1, dirt).
// On each ray the pixels near the outline are fitted, for each trial edge position e, by
//   outside (r > e): o0 + o1·(r − e);   inside: o0 + o1·(r − e) + s·1 + k·√(e − r) + l·(e − r),
// each term blurred by a Gaussian of σ (the pixel's box alone is σ = 1/√12 = 0.29 px), linear
// least squares in (o0, o1, s, k, l); the edge is the e of the least residual. σ is chosen once
// per photo, as the one of the least total residual.

// ∫ x₊^p φ(z − x) dx for σ = 1 (a blurred power of the depth), tabulated on z ∈ [−6, 20].
struct PowerTable {
    static constexpr double z0 = -6, z1 = 20, dz = 0.01;
    double p = 0.5;
    std::vector<double> v;
    explicit PowerTable(double power) : p(power) {
        const int n = int((z1 - z0) / dz) + 1;
        v.resize(static_cast<size_t>(n));
        for (int i = 0; i < n; ++i) {
            const double z = z0 + i * dz;
            double acc = 0;
            // Substitute x = t²: ∫ x^p φ(z − x) dx = ∫ 2 t^(2p+1) φ(z − t²) dt, smooth in t.
            const double tMax = std::sqrt(std::max(0.0, z) + 7.0), dt = tMax / 4000;
            for (int k = 0; k <= 4000; ++k) {
                const double t = k * dt, w = (k == 0 || k == 4000) ? 0.5 : 1.0;
                const double q = z - t * t;
                acc += w * 2 * std::pow(t, 2 * p + 1) * std::exp(-0.5 * q * q);
            }
            v[size_t(i)] = acc * dt / std::sqrt(2 * kPi);
        }
    }
    double operator()(double z) const {
        if (z <= z0) return 0;
        if (z >= z1) return std::pow(z, p) * (1 + 0.5 * p * (p - 1) / (z * z));  // the blurred power's asymptote
        const double f = (z - z0) / dz;
        const int i = std::min(int(f), int(v.size()) - 2);
        const double a = f - i;
        return v[size_t(i)] + a * (v[size_t(i + 1)] - v[size_t(i)]);
    }
};

const PowerTable& cuspTable() {
    static const PowerTable t(0.5);
    return t;
}

struct RimProfile {
    double e0 = 0;                 // the outline's radius on this ray
    std::vector<double> r, v;      // sample positions (relative to e0) and values
};

constexpr double kRimHalfWidth = 6.0;   // px each side of the outline read for the rim model
constexpr double kRimScan = 1.5;        // px each side of the outline where the edge is looked for
// The quantile of the rim points' distances the circle follows. Chosen on the 512² Venice and
// Kerner renders (docs/crop.md): the robust, median-like fit left the radius 0.2–0.3 px short,
// 0.55 leaves it 0.13–0.15 px short, 0.6 brings centre and radius within 0.1 px, 0.65–0.8 move
// Kerner's centre 0.13–0.24 px off. Where the errors are symmetric it costs little (the direction
// render: +0.01 px on the radius).
constexpr double kRimQuantile = 0.6;

std::optional<RimProfile> rimProfile(const Gray& g, const Vec2& c, const Vec2& u, double e0) {
    const Vec2 t(-u.y, u.x);
    const double lo = e0 - kRimHalfWidth, hi = e0 + kRimHalfWidth;
    if (lo < 2) return std::nullopt;
    const Vec2 a = c + lo * u, b = c + hi * u;
    if (!g.inside(a.x, a.y, 2.0) || !g.inside(b.x, b.y, 2.0)) return std::nullopt;
    RimProfile pr;
    pr.e0 = e0;
    // The pixels themselves (no interpolation, whose blur depends on the phase) whose centres lie
    // within ±1.5 px of the ray's line, at their exact distance from the centre.
    const int x0 = std::max(0, int(std::floor(std::min(a.x, b.x) - 2))), x1 = std::min(g.w - 1, int(std::ceil(std::max(a.x, b.x) + 2)));
    const int y0 = std::max(0, int(std::floor(std::min(a.y, b.y) - 2))), y1 = std::min(g.h - 1, int(std::ceil(std::max(a.y, b.y) + 2)));
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            const Vec2 d = Vec2(x + 0.5, y + 0.5) - c;
            if (std::abs(glm::dot(d, t)) > 1.5 || glm::dot(d, u) <= 0) continue;
            const double r = glm::length(d) - e0;
            if (std::abs(r) > kRimHalfWidth) continue;
            pr.r.push_back(r);
            pr.v.push_back(g.at(x, y));
        }
    if (pr.r.size() < 12) return std::nullopt;
    return pr;
}

// Residual sum of squares of the rim model with the edge at e (relative to e0) and blur σ.
double rimResidual(const RimProfile& pr, double e, double sigma) {
    const PowerTable& p05 = cuspTable();
    constexpr int N = 5;
    const size_t n = pr.r.size();
    double A[N][N] = {}, b[N] = {}, yy = 0;
    const double sq = std::sqrt(sigma), inv = 1.0 / sigma;
    for (size_t j = 0; j < n; ++j) {
        const double d = e - pr.r[j], z = d * inv;  // depth inside the edge
        const double phi = std::exp(-0.5 * z * z) / std::sqrt(2 * kPi), Phi = 0.5 * std::erfc(-z / std::sqrt(2.0));
        // 1, the outside slope, then inside: a step, √x, x (each blurred).
        const double all[N] = {1.0, -d, Phi, sq * p05(z), sigma * (z * Phi + phi)};
        const double y = pr.v[j];
        for (int a = 0; a < N; ++a) {
            b[a] += all[a] * y;
            for (int c = 0; c <= a; ++c) A[a][c] += all[a] * all[c];
        }
        yy += y * y;
    }
    // Cholesky with a small ridge (the terms are nearly collinear when σ is large).
    double L[N][N] = {};
    for (int a = 0; a < N; ++a) A[a][a] += 1e-9 * (A[a][a] + 1);
    for (int a = 0; a < N; ++a)
        for (int c = 0; c <= a; ++c) {
            double sum = A[a][c];
            for (int k = 0; k < c; ++k) sum -= L[a][k] * L[c][k];
            if (a == c) {
                if (!(sum > 0)) return 1e300;
                L[a][a] = std::sqrt(sum);
            } else L[a][c] = sum / L[c][c];
        }
    double w[N];
    for (int a = 0; a < N; ++a) {
        double sum = b[a];
        for (int k = 0; k < a; ++k) sum -= L[a][k] * w[k];
        w[a] = sum / L[a][a];
    }
    double explained = 0;
    for (int a = 0; a < N; ++a) explained += w[a] * w[a];
    return std::max(0.0, yy - explained);
}

struct RimEdge {
    double e = 0;        // edge position relative to e0
    double rss = 0;      // residual at the edge
    double rssSpread = 0;  // how much worse the worst trial edge fits (the edge's evidence)
};

RimEdge rimEdge(const RimProfile& pr, double sigma) {
    const double de = 0.05;
    const int m = int(std::lround(kRimScan / de));
    std::vector<double> rss(size_t(2 * m + 1));
    int best = 0;
    double worst = 0;
    for (int i = -m; i <= m; ++i) {
        rss[size_t(i + m)] = rimResidual(pr, i * de, sigma);
        if (rss[size_t(i + m)] < rss[size_t(best)]) best = i + m;
        worst = std::max(worst, rss[size_t(i + m)]);
    }
    RimEdge out;
    double off = 0;
    if (best > 0 && best < 2 * m) {
        const double a = rss[size_t(best - 1)], b = rss[size_t(best)], c = rss[size_t(best + 1)];
        const double den = a - 2 * b + c;
        if (den > 0) off = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
    }
    out.e = (best - m + off) * de;
    out.rss = rss[size_t(best)];
    out.rssSpread = worst - out.rss;
    return out;
}

bool similar(const BallOutline& a, const BallOutline& b, double frac) {
    const double r = std::max(a.meanRadius(), b.meanRadius());
    return glm::length(a.center - b.center) < frac * r && std::abs(a.meanRadius() - b.meanRadius()) < frac * r;
}

BallOutline scaled(const BallOutline& o, double s) {
    BallOutline r = o;
    r.center = (o.center) * s;
    r.semiMajor *= s;
    r.semiMinor *= s;
    return r;
}

// Support of concentric rings around a fitted circle: for radii in [0.6R, 1.25R] (bins of
// 0.5 % of R), the number of rays with a strong edge within a bin of that radius.
struct RingSupport {
    double R = 0, r0 = 0, binW = 1;
    std::vector<int> count;
    int here = 0;  // the support at R
    double radius(int b) const { return r0 + (b + 0.5) * binW; }
};

RingSupport ringSupport(const Gray& g, const BallOutline& o, int rays, double sigma, double step) {
    RingSupport rs;
    rs.R = o.meanRadius();
    rs.binW = 0.005 * rs.R;
    rs.r0 = 0.6 * rs.R;
    const double r1 = 1.25 * rs.R;
    const int bins = int((r1 - rs.r0) / rs.binW) + 1;
    rs.count.assign(size_t(bins), 0);
    for (int i = 0; i < rays; ++i) {
        const double phi = 2 * kPi * (i + 0.5) / rays;
        const Vec2 u(std::cos(phi), std::sin(phi));
        const RayProfile pr = rayPeaks(g, o.center, u, rs.r0, r1, sigma, step, 8);
        if (!pr.valid || pr.peaks.empty()) continue;
        std::vector<char> hit(size_t(bins), 0);
        for (const auto& p : pr.peaks) {
            if (p.strength < 0.3 * pr.peaks[0].strength) continue;
            const int b = int((p.r - rs.r0) / rs.binW);
            for (int d = -1; d <= 1; ++d)
                if (b + d >= 0 && b + d < bins) hit[size_t(b + d)] = 1;
        }
        for (int b = 0; b < bins; ++b) rs.count[size_t(b)] += hit[size_t(b)];
    }
    const int b0 = std::clamp(int((rs.R - rs.r0) / rs.binW), 0, bins - 1);
    for (int d = -1; d <= 1; ++d)
        if (b0 + d >= 0 && b0 + d < bins) rs.here = std::max(rs.here, rs.count[size_t(b0 + d)]);
    return rs;
}

// The best supported radius at least `minSeparation`·R outside R and its
// support relative to the support at R.
std::pair<double, double> concentricRival(const RingSupport& rs, double minSeparation) {
    double bestR = 0;
    int best = 0;
    for (int b = 0; b < int(rs.count.size()); ++b) {
        const double r = rs.radius(b);
        if (r - rs.R < minSeparation * rs.R) continue;  // outside only
        if (rs.count[size_t(b)] > best) {
            best = rs.count[size_t(b)];
            bestR = r;
        }
    }
    return {bestR, rs.here > 0 ? double(best) / rs.here : 0.0};
}

// The rim's compression. The band just inside a mirror ball's silhouette holds the scene
// behind the ball squeezed radially: at depth x (a fraction of R) the normal's angle θ from the
// view axis has cos²θ = 2x − x², and the reflection is compressed radially against tangentially
// by 1/cos²θ (50× at 1 % of R, 13× at 4 %). The image's radial contrast there far exceeds its
// tangential contrast (blur and JPEG keep the measured ratio at 2.2–5 on real balls). Where the
// band shows no such compression (a wrong circle; a ball or bowl whose rim reflects something
// plain) the ratio is that of the surface's own texture, about 1, and the outline is not
// confirmed. Returns the ratio of the mean |radial| to the mean |tangential| central difference
// (±1 px, tonemapped luminance) over the band from 1 % (at least 3 px, clear of the edge's own
// blur) to 4 % of R inside the outline, and the mean tangential difference (how much texture
// there is to judge by).
struct RimCompression {
    double ratio = 0;
    double texture = 0;  // mean |tangential difference|
    int samples = 0;
};

RimCompression rimCompression(const Gray& g, const BallOutline& o, int rays) {
    double gr = 0, gt = 0;
    int n = 0;
    for (int i = 0; i < rays; ++i) {
        const double phi = 2 * kPi * (i + 0.5) / rays;
        const Vec2 u(std::cos(phi), std::sin(phi)), t(-u.y, u.x);
        const double rho = glm::length(o.pointAt(phi) - o.center);
        const double d0 = std::max(3.0, 0.01 * rho), d1 = 0.04 * rho, dd = std::max(0.5, 0.002 * rho);
        for (double d = d0; d <= d1; d += dd) {
            const Vec2 p = o.center + (rho - d) * u;
            if (!g.inside(p.x, p.y, 2.0)) continue;
            gr += std::abs(g.sample(p.x + u.x, p.y + u.y) - g.sample(p.x - u.x, p.y - u.y));
            gt += std::abs(g.sample(p.x + t.x, p.y + t.y) - g.sample(p.x - t.x, p.y - t.y));
            ++n;
        }
    }
    RimCompression rc;
    rc.samples = n;
    if (n > 0) {
        rc.texture = gt / n;
        rc.ratio = gt > 0 ? gr / gt : 0;
    }
    return rc;
}

} // namespace

std::optional<BallOutline> fitCircle(const std::vector<Vec2>& points, std::vector<double>* residuals) {
    const auto start = kasaCircle(points);
    if (!start) return std::nullopt;
    return robustCircle(points, *start, 1e-9 * start->meanRadius(), residuals);
}

std::optional<BallOutline> fitEllipse(const std::vector<Vec2>& points, std::vector<double>* residuals) {
    const auto start = kasaCircle(points);
    if (!start) return std::nullopt;
    return robustEllipse(points, *start, 1e-9 * start->meanRadius(), residuals);
}

Result<BallDetection> detectBall(const Image& photo, const DetectOptions& options) {
    if (photo.empty() || photo.width < 16 || photo.height < 16)
        return Status::error("the photo is too small to look for a ball in (" + std::to_string(photo.width) + "×" +
                             std::to_string(photo.height) + ")");
    options.reporter.step("detect", 0.0);
    const Gray full = fullView(photo);
    const int longest = std::max(photo.width, photo.height);
    // The coarse search's image: reduced by the integer factor that brings the longest side
    // nearest to coarseSize (an exact scale, and one pass over the photo).
    const int factor = std::max(1, int(std::lround(double(longest) / std::max(16, options.coarseSize))));
    const double s = 1.0 / factor;
    const Gray coarse = reduce(photo, factor);
    const int minDim = std::min(coarse.w, coarse.h), maxDim = std::max(coarse.w, coarse.h);
    const int rays = std::max(64, options.rays);

    // ---- coarse candidates (in coarse pixels)
    std::vector<BallOutline> cands;
    if (options.initial) {
        cands.push_back(scaled(*options.initial, s));
    } else {
        // The gray values stretched from their 0.5th to 99.5th percentile, so that a faint ball
        // on a plain scene gives Canny edges as a contrasty one does.
        std::vector<float> sorted(coarse.v);
        std::sort(sorted.begin(), sorted.end());
        const float lo = sorted[sorted.size() / 200], hi = sorted[sorted.size() - 1 - sorted.size() / 200];
        const float gain = hi > lo ? 255.0f / (hi - lo) : 255.0f;
        cv::Mat g8(coarse.h, coarse.w, CV_8U);
        for (int y = 0; y < coarse.h; ++y)
            for (int x = 0; x < coarse.w; ++x) g8.at<uint8_t>(y, x) = uint8_t(std::clamp((coarse.at(x, y) - lo) * gain + 0.5f, 0.0f, 255.0f));
        cv::GaussianBlur(g8, g8, cv::Size(0, 0), 1.5);
        // Hough only proposes: on at most 256 px (its cost grows with edges × centres; the
        // refinement below starts ±20 % of the radius wide).
        const double hs = std::min(1.0, 256.0 / maxDim);
        if (hs < 1) cv::resize(g8, g8, cv::Size(std::max(8, int(std::lround(coarse.w * hs))), std::max(8, int(std::lround(coarse.h * hs)))), 0, 0, cv::INTER_AREA);
        // Two Canny thresholds: the strong edges first, then the faint ones.
        for (const auto& [high, votes] : {std::pair{60.0, 20.0}, std::pair{25.0, 16.0}}) {
            std::vector<cv::Vec3f> circles;
            cv::HoughCircles(g8, circles, cv::HOUGH_GRADIENT, 1.0, hs * minDim * 0.05, high, votes, int(hs * minDim * 0.08), int(hs * maxDim * 0.6));
            for (size_t i = 0, added = 0; i < circles.size() && added < 14; ++i) {
                const BallOutline c = BallOutline::circle(Vec2(circles[i][0], circles[i][1]) / hs, circles[i][2] / hs);
                bool dup = false;
                for (const auto& o : cands) dup = dup || similar(o, c, 0.03);
                if (dup) continue;
                cands.push_back(c);
                ++added;
            }
        }
        // Pre-cropped balls fill the frame; Hough often misses circles cut by the frame.
        for (double f : {0.5, 0.46, 0.4, 0.32})
            cands.push_back(BallOutline::circle(Vec2(0.5 * coarse.w, 0.5 * coarse.h), f * minDim));
    }
    options.reporter.step("detect", 0.2);

    // ---- refine each candidate on the reduced image
    const double cSigma = 1.0, cStep = 0.5, cTol = 1.5;
    const double cNoise = noiseLevel(coarse);
    std::optional<PinholeCamera> coarseCam;
    if (options.camera) coarseCam = PinholeCamera{options.camera->focalPx * s, options.camera->principalPoint * s};
    std::vector<Fit> fits;
    for (const auto& c : cands) {
        const double r = c.meanRadius();
        Fit f = refine(coarse, c, 256, {0.2 * r, 0.08 * r, 0.03 * r + 2, 4.0}, cSigma, cStep, cTol, 0.3, false, false,
                       coarseCam ? &*coarseCam : nullptr, cNoise);
        if (!f.ok) continue;
        const BallOutline& o = f.outline;
        // A ball mostly outside the frame or tiny is not what the photographer meant.
        if (o.meanRadius() < 0.04 * minDim || o.meanRadius() > 1.5 * maxDim) continue;
        fits.push_back(std::move(f));
    }
    options.reporter.step("detect", 0.6);
    if (fits.empty()) return Status::error("no ball-like edge found in the photo");
    std::sort(fits.begin(), fits.end(), [](const Fit& a, const Fit& b) { return a.score > b.score; });
    // Everything inside the ball is ball: reflections make circles inside the silhouette (a
    // round lamp, the rim's compressed rings), never outside it. So of the candidates that fit
    // nearly as well as the best one, take the largest.
    size_t pick = 0;
    for (size_t i = 1; i < fits.size(); ++i)
        if (fits[i].score >= kNearlyAsGood * fits[0].score && fits[i].outline.meanRadius() > fits[pick].outline.meanRadius())
            pick = i;
    const Fit best = fits[pick];
    // A rival is a circle that fits almost as well and is not inside the chosen one (circles
    // inside it are its reflections).
    double runnerUp = 0;
    for (size_t i = 0; i < fits.size(); ++i) {
        if (i == pick || similar(fits[i].outline, best.outline, 0.03)) continue;
        const double offset = glm::length(fits[i].outline.center - best.outline.center);
        if (offset + fits[i].outline.meanRadius() <= 1.03 * best.outline.meanRadius()) continue;
        runnerUp = std::max(runnerUp, fits[i].score);
    }

    // ---- full-resolution refinement, sub-pixel edge points
    const BallOutline start = scaled(best.outline, 1.0 / s);
    const double R = start.meanRadius();
    const double sigma = std::max(0.5, 0.6 / s);   // edge blur of the reduction, at full res
    const double step = std::clamp(sigma / 4, 0.1, 1.0);
    const double tol = std::max(1.0, 0.004 * R);    // inlier distance for the confidence: 0.4 % of R
    const double w0 = 3.0 / s + 3 * sigma;
    const PinholeCamera* cam = options.camera ? &*options.camera : nullptr;
    const double fullNoise = noiseLevel(full, std::max(2, int(std::sqrt(double(photo.pixelCount()) / 250000.0))));
    Fit fine = refine(full, start, rays, {w0, 0.5 * w0 + 2 * sigma, 4 * sigma + 1, 3 * sigma + 1}, sigma, step, tol,
                      0.05, options.ellipse, true, cam, fullNoise);
    options.reporter.step("detect", 1.0);

    BallDetection det;
    if (!fine.ok) {
        det.outline = start;
        det.confidence = 0;
        det.doubts.push_back("the full-resolution refinement found no edge around the coarse circle");
        for (const auto& f : fits) det.candidates.emplace_back(scaled(f.outline, 1.0 / s), f.score);
        return det;
    }
    det.outline = fine.outline;
    // ---- the rim model (sub-pixel): σ chosen on 180 rays, then the edge on every ray and a robust
    // fit, twice. Kept only when enough rays give an edge and the new outline stays within the
    // inlier distance of the derivative-peak one (it corrects a bias of a fraction of a pixel, it
    // does not move the ball).
    {
        BallOutline cur = fine.outline;
        std::vector<std::optional<RimProfile>> profs(static_cast<size_t>(rays));
        const auto readProfiles = [&] {
            parallelFor(rays, 16, 0, [&](int i0, int i1) {
                for (int i = i0; i < i1; ++i) {
                    const double phi = 2 * kPi * (i + 0.5) / rays;
                    const Vec2 u(std::cos(phi), std::sin(phi));
                    profs[size_t(i)] = rimProfile(full, cur.center, u, glm::length(cur.pointAt(phi) - cur.center));
                }
            });
        };
        readProfiles();
        double bestSigma = 0.5, bestTotal = 1e300;
        for (double sg : {0.29, 0.4, 0.5, 0.7, 1.0, 1.4, 2.0}) {
            double total = 0;
            for (int i = 0; i < rays; i += std::max(1, rays / 180))
                if (profs[size_t(i)]) total += rimEdge(*profs[size_t(i)], sg).rss;
            if (total < bestTotal) { bestTotal = total; bestSigma = sg; }
        }
        bool used = false;
        std::vector<Vec2> rimPoints;
        for (int round = 0; round < 2; ++round) {
            if (round > 0) readProfiles();
            std::vector<Vec2> pts(static_cast<size_t>(rays));
            std::vector<char> have(static_cast<size_t>(rays), 0);
            parallelFor(rays, 16, 0, [&](int i0, int i1) {
                for (int i = i0; i < i1; ++i) {
                    if (!profs[size_t(i)]) continue;
                    const RimEdge re = rimEdge(*profs[size_t(i)], bestSigma);
                    if (!(re.rssSpread > 0.5 * re.rss) || std::abs(re.e) > kRimScan - 0.1) continue;
                    const double phi = 2 * kPi * (i + 0.5) / rays;
                    pts[size_t(i)] = cur.center + (profs[size_t(i)]->e0 + re.e) * Vec2(std::cos(phi), std::sin(phi));
                    have[size_t(i)] = 1;
                }
            });
            std::vector<Vec2> got;
            for (int i = 0; i < rays; ++i) if (have[size_t(i)]) got.push_back(pts[size_t(i)]);
            if (got.size() < std::max<size_t>(12, size_t(fine.inliers / 3))) break;
            std::vector<double> res;
            auto o = cam ? robustCone(got, cur, *cam, 0.05, &res)
                         : options.ellipse ? robustEllipse(got, cur, 0.05, &res) : robustCircle(got, cur, 0.05, &res);
            if (!o) break;
            // The rim's errors are inward (the reflection just inside the rim can look like the
            // background for a while, never the other way): lean on the outer points.
            if (cam) {
                // The cone's half-angle grown by the quantile of the pixel distances, converted
                // through the outline's growth per radian of β.
                std::vector<double> d;
                for (const auto& p : got)
                    if (const double e = ellipseResidual(*o, p); std::abs(e) <= kRimScan) d.push_back(e);
                auto cone = coneFromOutline(*o, *cam);
                if (d.size() >= 6 && cone) {
                    std::sort(d.begin(), d.end());
                    const double q = d[std::min(d.size() - 1, size_t(kRimQuantile * double(d.size())))];
                    const double dB = 1e-4;
                    const double pxPerRad = (outlineFromCone(BallCone{cone->axis, cone->betaRad + dB}, *cam).meanRadius() -
                                             outlineFromCone(*cone, *cam).meanRadius()) / dB;
                    if (pxPerRad > 0) o = outlineFromCone(BallCone{cone->axis, cone->betaRad + q / pxPerRad}, *cam);
                }
            } else if (!options.ellipse) {
                if (auto q = quantileCircle(got, *o, kRimQuantile, kRimScan)) o = q;
            } else {
                // An ellipse: its axes grown by the same quantile of the distances (the centre
                // and shape stay the robust fit's).
                std::vector<double> d;
                for (const auto& p : got)
                    if (const double e = ellipseResidual(*o, p); std::abs(e) <= kRimScan) d.push_back(e);
                if (d.size() >= 6) {
                    std::sort(d.begin(), d.end());
                    const double q = d[std::min(d.size() - 1, size_t(kRimQuantile * double(d.size())))];
                    o->semiMajor += q;
                    o->semiMinor += q;
                }
            }
            if (glm::length(o->center - fine.outline.center) > tol || std::abs(o->meanRadius() - fine.outline.meanRadius()) > tol) break;
            cur = *o;
            used = true;
            rimPoints = std::move(got);
        }
        if (used) det.outline = cur;
        if (used && fine.valid > 0) {
            int near = 0;
            for (const auto& p : rimPoints) near += std::abs(ellipseResidual(cur, p)) <= 0.35;
            det.rimAgreement = double(near) / fine.valid;
        }
        det.rimBlurPx = bestSigma;
    }
    {
        int near = 0;
        for (const auto& e : fine.edges) near += std::abs(ellipseResidual(det.outline, e.pos)) <= std::max(0.5, 0.002 * R);
        det.tightFraction = fine.valid ? double(near) / fine.valid : 0;
    }
    det.edges = std::move(fine.edges);
    det.inlierFraction = fine.valid ? double(fine.inliers) / fine.valid : 0;
    det.frameCoverage = double(fine.valid) / rays;
    det.largestGapDeg = fine.gapDeg;
    det.residualRmsPx = fine.rms;
    det.score = best.score;
    det.runnerUpScore = runnerUp;

    // ---- confidence: agreement of the rays, spread of the agreeing rays, no close rival
    double conf = std::clamp((det.inlierFraction - 0.2) / (0.55 - 0.2), 0.0, 1.0);
    char buf[256];
    if (det.inlierFraction < 0.55) {
        std::snprintf(buf, sizeof buf, "the outline agrees with the edge found on only %.0f %% of the rays", 100 * det.inlierFraction);
        det.doubts.push_back(buf);
    }
    if (det.largestGapDeg > 120) {
        conf *= det.largestGapDeg > 200 ? 0.3 : 0.7;
        std::snprintf(buf, sizeof buf, "no edge along %.0f° of the outline", det.largestGapDeg);
        det.doubts.push_back(buf);
    }
    // The contrast across the outline where its edge was found (stepEvidence: about 0.1 for
    // steps at the noise level, 0.5 and more for clear ones).
    det.edgeContrast = fine.valid ? fine.support / fine.valid : 0;
    if (det.edgeContrast < 0.25) {
        conf *= std::max(0.0, det.edgeContrast / 0.25);
        std::snprintf(buf, sizeof buf, "the edge along the outline is faint (contrast score %.2f)", det.edgeContrast);
        det.doubts.push_back(buf);
    }
    // Precision: edge points that scatter around the outline, few of them on it and few rim-model
    // edges that agree with it, leave an outline that can be a pixel off (a scene reflected just inside the rim pulls the edge in
    // on some rays, an edge in the background just outside pulls it out). Thresholds from the
    // generated corpus (bench_crop_corpus, seed 1), where they separate the fits within 1 px
    // from the others.
    const double spread = det.residualRmsPx / tol;
    if (spread > 0.33 && det.tightFraction < 0.45 && det.rimAgreement < 0.35) {
        conf *= 0.45;
        std::snprintf(buf, sizeof buf,
                      "the edge points scatter about the outline (RMS %.2f px, %.0f %% of the rays within %.1f px): it may be a "
                      "pixel off",
                      det.residualRmsPx, 100 * det.tightFraction, std::max(0.5, 0.002 * R));
        det.doubts.push_back(buf);
    }
    if (det.frameCoverage < 0.25) {
        conf *= 0.6;
        det.doubts.push_back("most of the outline lies outside the frame");
    }
    if (runnerUp > kNearlyAsGood * best.score && best.score > 0) {
        // Two different outlines that fit about as well: which one is the ball is a guess.
        conf *= 0.45;
        std::snprintf(buf, sizeof buf, "another circle fits almost as well (score %.2f vs %.2f)", runnerUp, best.score);
        det.doubts.push_back(buf);
    }
    // Concentric edges outside the outline, nearly as widespread as on it: a dome mirror inside
    // its mount, or a ring around the ball. (Circles inside it are normal: a mirror ball shows
    // the horizon and everything else behind it as rings concentric with its rim.)
    const auto [ringR, ringShare] = concentricRival(ringSupport(full, det.outline, 360, sigma, std::max(step, 0.5)),
                                                      std::max(0.06, 6.0 / det.outline.meanRadius()));
    if (ringShare > 0.6 && ringR > det.outline.meanRadius()) {
        conf *= 0.45;
        std::snprintf(buf, sizeof buf, "concentric edges at radius %.0f px, outside the outline, are %.0f %% as widespread as at %.0f px "
                      "(a dome in a mount ring?)", ringR, 100 * ringShare, det.outline.meanRadius());
        det.doubts.push_back(buf);
    }
    // A ball's rim band shows the scene behind it compressed (rimCompression): radial contrast
    // well above tangential (2.2 and more on balls; about 1 on a wrong circle or a bowl's
    // plain rim). It is judged only where the band holds texture well above the noise (whose
    // mean |difference| is about 1.13 σ): a plain scene behind the rim, seen through noise,
    // confirms nothing either way.
    constexpr double kMinRimCompression = 1.8;
    const RimCompression rc = rimCompression(full, det.outline, 720);
    const double floor = 1.13 * fullNoise;
    det.rimCompression = rc.ratio;
    if (rc.samples > 100 && rc.texture > 3 * floor + 1e-4 && det.rimCompression < kMinRimCompression) {
        conf *= 0.45;
        std::snprintf(buf, sizeof buf,
                      "the band just inside the outline is not compressed as a ball's rim is (radial/tangential contrast %.2f, "
                      "a ball's 2.2 or more): a wrong circle, a bowl or a dome?",
                      det.rimCompression);
        det.doubts.push_back(buf);
    }
    det.confidence = std::clamp(conf, 0.0, 1.0);
    // The candidates, the chosen one first (as refined), then the others by score, one of each
    // kind (near-duplicates dropped).
    det.candidates.emplace_back(det.outline, best.score);
    for (const auto& f : fits) {
        const BallOutline o = scaled(f.outline, 1.0 / s);
        bool dup = false;
        for (const auto& [c, sc] : det.candidates) dup = dup || similar(c, o, 0.03);
        if (!dup) det.candidates.emplace_back(o, f.score);
    }
    return det;
}

Image detectionOverlay(const Image& photo, const BallDetection& det) {
    Image out(photo.width, photo.height, 3);
    // Exposure: the 99th percentile of luminance (on a sample) becomes 1.
    std::vector<float> lum;
    const size_t n = photo.pixelCount(), stride = std::max<size_t>(1, n / 20000);
    for (size_t i = 0; i < n; i += stride) {
        const float* p = photo.pixels.data() + i * size_t(photo.channels);
        const float L = photo.channels >= 3 ? 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2] : p[0];
        if (std::isfinite(L)) lum.push_back(L);
    }
    float scale = 1;
    if (!lum.empty()) {
        std::nth_element(lum.begin(), lum.begin() + long(lum.size() * 99 / 100), lum.end());
        const float p99 = lum[lum.size() * 99 / 100];
        if (p99 > 0) scale = 1.0f / p99;
    }
    for (int y = 0; y < photo.height; ++y)
        for (int x = 0; x < photo.width; ++x) {
            const float* p = photo.at(x, y);
            float* q = out.at(x, y);
            for (int c = 0; c < 3; ++c) {
                const float v = p[photo.channels >= 3 ? c : 0] * scale;
                q[c] = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
            }
        }
    const int thick = std::max(1, int(std::lround(std::max(photo.width, photo.height) / 800.0)));
    const auto dot = [&](double cx, double cy, int rad, float r, float g, float b) {
        for (int dy = -rad; dy <= rad; ++dy)
            for (int dx = -rad; dx <= rad; ++dx) {
                const int x = int(std::floor(cx)) + dx, y = int(std::floor(cy)) + dy;
                if (x < 0 || y < 0 || x >= out.width || y >= out.height) continue;
                float* q = out.at(x, y);
                q[0] = r;
                q[1] = g;
                q[2] = b;
            }
    };
    const BallOutline& o = det.outline;
    const int steps = std::max(64, int(8 * kPi * o.semiMajor));
    for (int i = 0; i < steps; ++i) {
        const Vec2 p = o.pointAt(2 * kPi * i / steps);
        dot(p.x, p.y, thick / 2, 0, 1, 0);
    }
    for (const auto& e : det.edges) dot(e.pos.x, e.pos.y, thick, e.inlier ? 1.0f : 1.0f, e.inlier ? 1.0f : 0.0f, 0.0f);
    dot(o.center.x, o.center.y, 2 * thick, 0, 1, 0);
    // The next candidates (2, 3, ...: what --candidate N takes) in cyan, numbered at their top.
    cv::Mat m(out.height, out.width, CV_32FC3, out.pixels.data());
    const double fontScale = std::max(0.5, std::max(photo.width, photo.height) / 1500.0);
    for (size_t k = 0; k < det.candidates.size() && k < 5; ++k) {
        const BallOutline& c = det.candidates[k].first;
        const cv::Scalar colour = k == 0 ? cv::Scalar(0, 1, 0) : cv::Scalar(0, 1, 1);
        if (k > 0) {
            const int n = std::max(64, int(8 * kPi * c.semiMajor));
            for (int i = 0; i < n; i += 2) {
                const Vec2 p = c.pointAt(2 * kPi * i / n);
                dot(p.x, p.y, thick / 2, 0, 1, 1);
            }
        }
        const Vec2 top = c.pointAt(-0.5 * kPi);
        const cv::Point at(int(std::clamp(top.x, 0.0, double(out.width - 20))), int(std::clamp(top.y - 6 * fontScale, 20 * fontScale, double(out.height - 4))));
        cv::putText(m, std::to_string(k + 1), at, cv::FONT_HERSHEY_SIMPLEX, fontScale, colour, std::max(1, int(2 * fontScale)), cv::LINE_AA);
    }
    return out;
}

} // namespace sphmap
