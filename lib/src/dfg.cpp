#include "sphmap/dfg.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <vector>

#include "sphmap/parallel.h"
#include "sphere_math.h"

namespace sphmap {

namespace {

/// Gauss–Legendre nodes and weights on [0, 1] (n points, Newton on P_n).
struct GaussLegendre {
    std::vector<double> x, w;
    explicit GaussLegendre(int n) : x(n), w(n) {
        for (int i = 0; i < n; ++i) {
            double t = std::cos(kPi * (i + 0.75) / (n + 0.5));
            double dp = 1;
            for (int it = 0; it < 100; ++it) {
                double p0 = 1, p1 = t;
                for (int k = 2; k <= n; ++k) {
                    const double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n * (t * p1 - p0) / (t * t - 1.0);
                const double dt = p1 / dp;
                t -= dt;
                if (std::abs(dt) < 1e-15) break;
            }
            x[i] = 0.5 * (1.0 - t);
            w[i] = 1.0 / ((1.0 - t * t) * dp * dp);  // 2/((1−t²)P′²) on [−1, 1], halved for [0, 1]
        }
    }
};

/// The Gauss–Legendre rule of n points, computed once per n.
const GaussLegendre& rule(int n) {
    static std::mutex mutex;
    static std::map<int, std::unique_ptr<GaussLegendre>> rules;
    std::lock_guard<std::mutex> lock(mutex);
    auto& r = rules[n];
    if (!r) r = std::make_unique<GaussLegendre>(n);
    return *r;
}

/// Smith's height-correlated visibility V = G₂/(4 (n·v)(n·l)) for GGX (Heitz 2014, eq. 99):
/// 1/2 / (n·v·√((n·l)²(1 − α²) + α²) + n·l·√((n·v)²(1 − α²) + α²)).
double visibility(double nv, double nl, double a2) {
    const double lv = nl * std::sqrt(nv * nv * (1.0 - a2) + a2);
    const double ll = nv * std::sqrt(nl * nl * (1.0 - a2) + a2);
    return 0.5 / (lv + ll);
}
} // namespace

glm::dvec2 dfgIntegral(double nDotV, double perceptualRoughness, bool multiscatter, const DfgQuadrature& q) {
    const int kCellsU = std::clamp(q.cellsU, 1, 4096), kPointsU = std::clamp(q.pointsU, 1, 64),
              kPointsPhi = std::clamp(q.pointsPhi, 1, 256);
    const double mu = std::clamp(std::isfinite(nDotV) ? nDotV : 1.0, 1e-4, 1.0);
    const double r = std::clamp(std::isfinite(perceptualRoughness) ? perceptualRoughness : 0.0, 0.0, 1.0);
    const double alpha = r * r, a2 = alpha * alpha;
    const double sinV = std::sqrt(std::max(0.0, 1.0 - mu * mu));
    const GaussLegendre& gu = rule(kPointsU);
    const GaussLegendre& gp = rule(kPointsPhi);
    // v = (sin θv, 0, μ); the integrand is symmetric in the half vector's azimuth φ, so
    // φ ∈ [0, π] is counted twice. Over the half vector's polar angle θh, composite
    // Gauss–Legendre on the cells built below (dω_h = sin θh dθh dφ); at each θh node,
    // Gauss–Legendre over the azimuths where n·l > 0, that range in closed form:
    // n·l = 2(v·h)(n·h) − μ > 0  ⇔  cos φ > c* = (μ/(2 cos θh) − μ cos θh)/(sin θv sin θh).
    const auto azimuths = [&](double cosH, double sinH, double& ix, double& iy) {
        ix = iy = 0.0;
        const double b = sinV * sinH;
        double phiMax;
        if (b < 1e-300) {
            phiMax = (2.0 * mu * cosH * cosH - mu) > 0 ? kPi : 0.0;
        } else {
            const double cStar = (mu / (2.0 * cosH) - mu * cosH) / b;
            phiMax = cStar >= 1 ? 0.0 : cStar <= -1 ? kPi : std::acos(cStar);
        }
        if (phiMax <= 0) return;
        for (int j = 0; j < kPointsPhi; ++j) {
            const double phi = phiMax * gp.x[j];
            const double vh = b * std::cos(phi) + mu * cosH;
            const double nl = 2.0 * vh * cosH - mu;
            if (!(nl > 0) || !(vh > 0)) continue;
            // D·V·(n·l)·|dω_l/dω_h| = D·V·(n·l)·4(v·h), D applied by the caller.
            const double g = 4.0 * visibility(mu, nl, a2) * nl * vh;
            const double fc = std::pow(1.0 - vh, 5.0);
            ix += gp.w[j] * g * (multiscatter ? fc : 1.0 - fc);
            iy += gp.w[j] * g * (multiscatter ? 1.0 : fc);
        }
        ix *= phiMax;  // the Gauss weights sum to 1 over [0, 1]
        iy *= phiMax;
    };
    // A mirror (α = 0): D is a delta at h = n, G₂ = 1, and the integrals are Fresnel at v·h = μ.
    if (alpha < 1e-7) {
        const double fc = std::pow(1.0 - mu, 5.0);
        return multiscatter ? glm::dvec2(fc, 1.0) : glm::dvec2(1.0 - fc, fc);
    }
    // θh in cells: [0, α/4], then geometric cells, kCellsU per doubling of θh: D's peak (width α)
    // and its α²/θh⁴ tail, which grazing views reach, both get cells of their own scale. Since
    // c* = −cot θv·cot 2θh, all azimuths see n·l > 0 up to θ1 = (90° − θv)/2, none beyond
    // θ2 = (90° + θv)/2; both are cell edges, so the kinks of the visible range lie on edges.
    // dω_h = sin θh dθh dφ.
    const double thetaV = std::acos(mu), theta1 = 0.5 * (kPi / 2 - thetaV), theta2 = 0.5 * (kPi / 2 + thetaV);
    std::vector<double> edges{0.0};
    const double ratio = std::exp2(1.0 / kCellsU);
    for (double e = alpha / 4.0; e < theta2; e *= ratio) edges.push_back(e);
    edges.push_back(theta1);
    edges.push_back(theta2);
    // The visible range opens like √ at θ1 and closes like √ at θ2 (acos near ±1): cells that
    // shrink geometrically toward both, down to 1/64 of a quarter radian.
    for (const double b : {theta1, theta2})
        for (double w = 0.25; w > 0.25 / 64; w /= ratio) {
            if (b - w > 0) edges.push_back(b - w);
            if (b + w < theta2) edges.push_back(b + w);
        }
    std::sort(edges.begin(), edges.end());
    double sx = 0.0, sy = 0.0;
    for (size_t k = 0; k + 1 < edges.size(); ++k) {
        const double lo = edges[k], hi = edges[k + 1];
        if (!(hi > lo)) continue;
        for (int i = 0; i < kPointsU; ++i) {
            const double th = lo + (hi - lo) * gu.x[i], wt = (hi - lo) * gu.w[i];
            const double cosH = std::cos(th), sinH = std::sin(th);
            const double f = cosH * cosH * (a2 - 1.0) + 1.0;
            const double d = a2 / (kPi * f * f);
            double ix, iy;
            azimuths(cosH, sinH, ix, iy);
            // both halves of φ
            sx += 2.0 * wt * sinH * d * ix;
            sy += 2.0 * wt * sinH * d * iy;
        }
    }
    return {std::clamp(sx, 0.0, 1.0), std::clamp(sy, 0.0, 1.0)};
}

Result<Image> dfgTable(int size, bool multiscatter, int threads, const Reporter& reporter) {
    if (size < 1 || size > 1024) return Status::error("DFG table: size must be 1 to 1024, got " + std::to_string(size));
    Image img(size, size, 3, 0.0f);
    std::atomic<int> rowsDone{0};
    std::mutex reportMutex;
    parallelFor(size, 1, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const double roughness = 1.0 - (y + 0.5) / size;
            for (int x = 0; x < size; ++x) {
                const glm::dvec2 v = dfgIntegral((x + 0.5) / size, roughness, multiscatter);
                float* o = img.at(x, y);
                o[0] = float(v.x);
                o[1] = float(v.y);
            }
            const int done = ++rowsDone;
            std::lock_guard<std::mutex> lock(reportMutex);
            reporter.step("dfg", double(done) / size);
        }
    });
    return img;
}

} // namespace sphmap
