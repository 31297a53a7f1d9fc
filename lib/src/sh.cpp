#include "sphmap/sh.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sphmap/parallel.h"
#include "sphere_math.h"

namespace sphmap {

namespace {

double factorial(int n) {
    double r = 1;
    for (int i = 2; i <= n; ++i) r *= i;
    return r;
}

/// Normalisation of band l, order |m|: sqrt((2l+1)/4π · (l−|m|)!/(l+|m|)!), times √2 for m ≠ 0.
double normalisation(int l, int m) {
    const int am = std::abs(m);
    const double k = std::sqrt((2.0 * l + 1.0) / (4.0 * kPi) * factorial(l - am) / factorial(l + am));
    return am == 0 ? k : std::sqrt(2.0) * k;
}

struct Norms {
    double k[kMaxShBands * kMaxShBands];
    Norms() {
        for (int l = 0; l < kMaxShBands; ++l)
            for (int m = -l; m <= l; ++m) k[shIndex(l, m)] = normalisation(l, m);
    }
};
const Norms& norms() {
    static const Norms n;
    return n;
}
} // namespace

void shBasis(int bands, const Vec3& dirIn, double* out) {
    bands = std::clamp(bands, 0, kMaxShBands);
    if (bands == 0) return;
    const Vec3 d = safeNormalize(dirIn);
    const double x = d.x, y = d.y, z = d.z;
    // Associated Legendre functions without the Condon–Shortley phase, divided by sin^m θ:
    // Q_m^m = (2m − 1)!!, Q_{m+1}^m = (2m + 1)·z·Q_m^m, then the three-term recurrence in l.
    // The sin^m θ·(cos mφ, sin mφ) factor is Re/Im of (x + iy)^m, which needs no angle.
    const Norms& n = norms();
    double cm = 1.0, sm = 0.0;  // Re, Im of (x + iy)^m
    double qmm = 1.0;
    for (int m = 0; m < bands; ++m) {
        if (m > 0) {
            const double c = cm * x - sm * y, s = sm * x + cm * y;
            cm = c;
            sm = s;
            qmm *= 2.0 * m - 1.0;
        }
        double q2 = 0.0, q1 = qmm;  // Q_{l−2}^m, Q_{l−1}^m as l climbs from m
        for (int l = m; l < bands; ++l) {
            double q;
            if (l == m) q = qmm;
            else if (l == m + 1) q = (2.0 * m + 1.0) * z * qmm;
            else q = ((2.0 * l - 1.0) * z * q1 - (l + m - 1.0) * q2) / double(l - m);
            if (l > m) {
                q2 = q1;
                q1 = q;
            }
            if (m == 0) {
                out[shIndex(l, 0)] = n.k[shIndex(l, 0)] * q;
            } else {
                out[shIndex(l, m)] = n.k[shIndex(l, m)] * q * cm;
                out[shIndex(l, -m)] = n.k[shIndex(l, -m)] * q * sm;
            }
        }
    }
}

glm::dvec3 ShCoefficients::eval(const Vec3& dir) const {
    double y[kMaxShBands * kMaxShBands];
    shBasis(bands, dir, y);
    glm::dvec3 v(0.0);
    for (int i = 0; i < bands * bands && i < int(c.size()); ++i) v += c[i] * y[i];
    return v;
}

double clampedCosineBand(int l) {
    if (l < 0) return 0;
    if (l == 0) return kPi;
    if (l == 1) return 2.0 * kPi / 3.0;
    if (l % 2 == 1) return 0.0;
    // Even l ≥ 2 (Ramamoorthi and Hanrahan 2001, eq. 8):
    // 2π·(−1)^{l/2−1}/((l + 2)(l − 1)) · l!/(2^l·((l/2)!)²).
    const int h = l / 2;
    const double sign = (h % 2 == 1) ? 1.0 : -1.0;
    return 2.0 * kPi * sign / double((l + 2) * (l - 1)) * factorial(l) / (std::ldexp(1.0, l) * factorial(h) * factorial(h));
}

Result<ShCoefficients> projectSH(const Image& image, const Projection& proj, int bands, const Mat3& rotation, int threads) {
    if (bands < 1 || bands > kMaxShBands)
        return Status::error("spherical harmonics: bands must be 1 to " + std::to_string(kMaxShBands) + ", got " +
                             std::to_string(bands));
    if (image.empty() || image.width != proj.width() || image.height != proj.height())
        return Status::error("spherical harmonics: the image does not match its projection's size");
    const int count = bands * bands, W = image.width, H = image.height, nc = image.channels;
    // One partial sum per row, added in row order afterwards: the result does not depend on the
    // thread count.
    std::vector<glm::dvec3> rows(size_t(H) * count, glm::dvec3(0.0));
    parallelFor(H, 8, threads, [&](int y0, int y1) {
        double basis[kMaxShBands * kMaxShBands];
        for (int y = y0; y < y1; ++y) {
            glm::dvec3* acc = rows.data() + size_t(y) * count;
            for (int x = 0; x < W; ++x) {
                const double omega = proj.texelSolidAngle(x, y);
                if (!(omega > 0)) continue;
                // A rim texel whose centre is off a disc but that overlaps it still counts: its
                // direction from the extended inverse (within the texel of the rim).
                const Vec2 centre(x + 0.5, y + 0.5);
                const auto dir = proj.pixelToDir(centre);
                const Vec3 d = rotation * (dir ? *dir : proj.pixelToDirExtended(centre));
                const float* p = image.at(x, y);
                const glm::dvec3 L = nc >= 3 ? glm::dvec3(p[0], p[1], p[2]) : glm::dvec3(p[0]);
                if (!std::isfinite(L.x) || !std::isfinite(L.y) || !std::isfinite(L.z)) continue;
                shBasis(bands, d, basis);
                const glm::dvec3 w = L * omega;
                for (int i = 0; i < count; ++i) acc[i] += w * basis[i];
            }
        }
    });
    ShCoefficients sh;
    sh.bands = bands;
    sh.c.assign(count, glm::dvec3(0.0));
    for (int y = 0; y < H; ++y)
        for (int i = 0; i < count; ++i) sh.c[i] += rows[size_t(y) * count + i];
    return sh;
}

ShCoefficients irradianceSH(const ShCoefficients& radiance) {
    ShCoefficients e = radiance;
    for (int l = 0; l < e.bands; ++l)
        for (int m = -l; m <= l; ++m) e.c[shIndex(l, m)] *= clampedCosineBand(l);
    return e;
}

double shWindowWeight(ShWindow window, int l, double width) {
    if (window == ShWindow::None || l == 0) return 1.0;
    if (!(width > 0) || l >= width) return 0.0;
    const double t = kPi * l / width;
    return window == ShWindow::Hanning ? 0.5 * (1.0 + std::cos(t)) : std::sin(t) / t;
}

ShCoefficients applyWindow(const ShCoefficients& sh, ShWindow window, double width) {
    ShCoefficients out = sh;
    for (int l = 0; l < out.bands; ++l)
        for (int m = -l; m <= l; ++m) out.c[shIndex(l, m)] *= shWindowWeight(window, l, width);
    return out;
}

Image renderSH(const ShCoefficients& sh, const Projection& proj, double scale, int threads) {
    const int W = proj.width(), H = proj.height();
    Image img(W, H, 3, 0.0f);
    parallelFor(H, 4, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < W; ++x) {
                if (!(proj.texelSolidAngle(x, y) > 0)) continue;
                const Vec2 centre(x + 0.5, y + 0.5);
                const auto dir = proj.pixelToDir(centre);
                const glm::dvec3 v = sh.eval(dir ? *dir : proj.pixelToDirExtended(centre)) * scale;
                float* o = img.at(x, y);
                for (int c = 0; c < 3; ++c) o[c] = std::isfinite(v[c]) ? float(v[c]) : 0.0f;
            }
    });
    return img;
}

ShCoefficients toConvention(const ShCoefficients& sh, ShConvention convention, bool irradiance) {
    ShCoefficients out = sh;
    if (convention == ShConvention::ThreeJs) return out;
    if (convention == ShConvention::FilamentShader) {
        // The basis constants of p_i: Y_i = k_i·p_i (sh.h's table, with 3z² − 1 and x² − y² whole).
        const double k[9] = {0.5 * std::sqrt(1 / kPi),        std::sqrt(3 / (4 * kPi)),       std::sqrt(3 / (4 * kPi)),
                             std::sqrt(3 / (4 * kPi)),        0.5 * std::sqrt(15 / kPi),      0.5 * std::sqrt(15 / kPi),
                             0.25 * std::sqrt(5 / kPi),       0.5 * std::sqrt(15 / kPi),      0.25 * std::sqrt(15 / kPi)};
        out.bands = std::min(sh.bands, 3);
        out.c.resize(size_t(out.bands) * out.bands);
        for (size_t i = 0; i < out.c.size(); ++i) out.c[i] *= k[i] / kPi;
        return out;
    }
    for (int l = 0; l < out.bands; ++l)
        for (int m = -l; m <= l; ++m) {
            double f = (std::abs(m) % 2 == 1) ? -1.0 : 1.0;
            if (irradiance) f /= kPi;
            out.c[shIndex(l, m)] *= f;
        }
    return out;
}

double sphericalGaussianBand(double lambda, int l) {
    if (l < 0 || !(lambda > 0)) return l == 0 && lambda == 0 ? 4.0 * kPi : 0.0;
    // g_l = 4π·e^{−λ}·i_l(λ).
    if (lambda < 30) {
        // Power series i_l(x) = x^l/(2l+1)!! · Σ_k (x²/2)^k / (k!·(2l+3)(2l+5)…(2l+2k+1)): all
        // terms positive (no cancellation), e^λ < 1.1e13 keeps it in range.
        double term = 1.0;
        for (int k = 1; k <= 2 * l + 1; k += 2) term /= k;
        term *= std::pow(lambda, l);
        double sum = 0.0;
        for (int k = 0; k < 400; ++k) {
            sum += term;
            term *= 0.5 * lambda * lambda / (double(k + 1) * (2.0 * l + 2.0 * (k + 1) + 1.0));
            if (term < 1e-18 * sum) break;
        }
        return 4.0 * kPi * std::exp(-lambda) * sum;
    }
    // Large λ: e^{−x}·i_l(x) = 1/(2x)·[Σ_{k≤l} (−1)^k a_k/x^k − (−1)^l e^{−2x} Σ_{k≤l} a_k/x^k],
    // a_k = (l+k)!/(k!(l−k)!·2^k); the second sum is below e^{−60} of the first and dropped.
    double sum = 0.0;
    for (int k = 0; k <= l; ++k) {
        const double a = factorial(l + k) / (factorial(k) * factorial(l - k) * std::ldexp(1.0, k));
        sum += ((k % 2) ? -1.0 : 1.0) * a / std::pow(lambda, k);
    }
    return 4.0 * kPi * sum / (2.0 * lambda);
}

ShCoefficients shOfAnalytic(const AnalyticEnvironment& env, int bands) {
    bands = std::clamp(bands, 1, kMaxShBands);
    ShCoefficients sh;
    sh.bands = bands;
    sh.c.assign(bands * bands, glm::dvec3(0.0));
    // A constant c has only c_0 = c·√(4π).
    sh.c[0] += env.constant * std::sqrt(4.0 * kPi);
    double basis[kMaxShBands * kMaxShBands];
    for (const auto& g : env.lobes) {
        shBasis(bands, g.axis, basis);
        for (int l = 0; l < bands; ++l) {
            const double gl = sphericalGaussianBand(g.sharpness, l);
            for (int m = -l; m <= l; ++m) sh.c[shIndex(l, m)] += g.amplitude * (gl * basis[shIndex(l, m)]);
        }
    }
    return sh;
}

} // namespace sphmap
