// The lobes blur convolves with. Each closed form is derived in a comment above its code; the
// tests check every one against numeric integration of value().
#include "sphmap/kernel.h"
#include "sphere_math.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sphmap {
namespace {


std::string formatNumber(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

/// vMF e^{κ(c−1)}: ∫_{c}^{1} 2π e^{κ(t−1)} dt = 2π (1 − e^{κ(c−1)}) / κ.
class GaussianKernel final : public Kernel {
public:
    explicit GaussianKernel(double kappa) : kappa_(kappa) {}
    KernelType type() const override { return KernelType::Gaussian; }
    std::string name() const override {
        return "gaussian(sigma=" + formatNumber(sigmaDegFromKappa(kappa_)) + "deg, kappa=" +
               formatNumber(kappa_) + ")";
    }
    double value(double c) const override { return std::exp(kappa_ * (std::clamp(c, -1.0, 1.0) - 1.0)); }
    double energyAbove(double c) const override {
        c = std::clamp(c, -1.0, 1.0);
        const double x = kappa_ * (c - 1.0);
        // −expm1(x)/κ → (1 − c) as κ → 0.
        return kappa_ > 1e-12 ? 2.0 * kPi * -std::expm1(x) / kappa_ : 2.0 * kPi * (1.0 - c);
    }
    double coreKappa() const override { return kappa_; }
    double equivalentKappa() const override { return kappa_; }
    double meanCosine() const override { return vmfMeanCosine(kappa_); }

private:
    double kappa_;
};

/// Phong max(c,0)^n: ∫_{c}^{1} 2π t^n dt = 2π (1 − c^{n+1}) / (n+1) for c ≥ 0;
/// mean cosine ∫t^{n+1}/∫t^n = (n+1)/(n+2); d ln(c^n)/dc at 1 = n.
class PhongKernel final : public Kernel {
public:
    explicit PhongKernel(double n) : n_(n) {}
    KernelType type() const override { return KernelType::Phong; }
    std::string name() const override { return "phong(n=" + formatNumber(n_) + ")"; }
    double value(double c) const override { return c > 0.0 ? std::pow(std::min(c, 1.0), n_) : 0.0; }
    double energyAbove(double c) const override {
        const double cc = std::clamp(c, 0.0, 1.0);
        return 2.0 * kPi * (1.0 - std::pow(cc, n_ + 1.0)) / (n_ + 1.0);
    }
    double coreKappa() const override { return n_; }
    double meanCosine() const override { return (n_ + 1.0) / (n_ + 2.0); }

private:
    double n_;
};

/// Blinn ((1+c)/2)^m with m = n/2 (cos^n of the half angle θ/2): with u = (1+t)/2,
/// ∫_{c}^{1} 2π u^m dt = 4π (1 − u_c^{m+1}) / (m+1); mean cosine ∫(2u−1)u^m/∫u^m = m/(m+2);
/// d ln/dc at c = 1 is m/2 = n/4.
class BlinnKernel final : public Kernel {
public:
    explicit BlinnKernel(double n) : n_(n), m_(0.5 * n) {}
    KernelType type() const override { return KernelType::Blinn; }
    std::string name() const override { return "blinn(n=" + formatNumber(n_) + ")"; }
    double value(double c) const override { return std::pow(0.5 * (1.0 + std::clamp(c, -1.0, 1.0)), m_); }
    double energyAbove(double c) const override {
        const double u = 0.5 * (1.0 + std::clamp(c, -1.0, 1.0));
        return 4.0 * kPi * (1.0 - std::pow(u, m_ + 1.0)) / (m_ + 1.0);
    }
    double coreKappa() const override { return 0.25 * n_; }
    double meanCosine() const override { return m_ / (m_ + 2.0); }

private:
    double n_, m_;
};

/// GGX for the reflected direction with view = normal: θ_h = θ/2, pdf(ω) = D(h)/4, where
/// D = α² / (π (α² cos²θ_h + sin²θ_h)²). Scaled to peak 1 the lobe is
/// α⁴ / (α² cos²θ_h + sin²θ_h)², its energy 4πα² and the energy inside θ (the sampling CDF)
/// 4πα² · sin²θ_h / (α² cos²θ_h + sin²θ_h). Mean cosine: cos θ = 1 − 2 sin²θ_h with
/// E[sin²θ_h] = α² ∫₀¹ ξ/(1 − bξ) dξ, b = 1 − α², = α² (−ln α² / b² − 1/b).
/// Core: d ln/dc at c = 1 is (1 − α²)/α², i.e. σ = α/√(1 − α²).
class GgxKernel final : public Kernel {
public:
    explicit GgxKernel(double alpha) : alpha_(alpha), a2_(alpha * alpha) {}
    KernelType type() const override { return KernelType::Ggx; }
    std::string name() const override { return "ggx(alpha=" + formatNumber(alpha_) + ")"; }
    double value(double c) const override {
        c = std::clamp(c, -1.0, 1.0);
        const double ch2 = 0.5 * (1.0 + c), sh2 = 0.5 * (1.0 - c);
        const double d = a2_ * ch2 + sh2;
        return a2_ * a2_ / (d * d);
    }
    double energyAbove(double c) const override {
        c = std::clamp(c, -1.0, 1.0);
        const double ch2 = 0.5 * (1.0 + c), sh2 = 0.5 * (1.0 - c);
        return 4.0 * kPi * a2_ * sh2 / (a2_ * ch2 + sh2);
    }
    double coreKappa() const override { return std::max(0.0, (1.0 - a2_) / a2_); }
    double meanCosine() const override {
        const double b = 1.0 - a2_;
        double integral;  // ∫₀¹ ξ/(1 − bξ) dξ
        if (std::abs(b) < 0.05) {
            integral = 0.0;  // Σ b^k/(k+2): 30 terms reach 1e-40 for |b| < 0.05
            double bk = 1.0;
            for (int k = 0; k < 30; ++k, bk *= b) integral += bk / (k + 2.0);
        } else {
            integral = -std::log(a2_) / (b * b) - 1.0 / b;
        }
        return 1.0 - 2.0 * a2_ * integral;
    }

private:
    double alpha_, a2_;
};

/// Clamped cosine: energy π (1 − c²) above c ≥ 0, π in all; mean cosine (1/3)/(1/2) = 2/3.
class CosineKernel final : public Kernel {
public:
    KernelType type() const override { return KernelType::Cosine; }
    std::string name() const override { return "cosine(irradiance)"; }
    double value(double c) const override { return c > 0.0 ? std::min(c, 1.0) : 0.0; }
    double energyAbove(double c) const override {
        const double cc = std::clamp(c, 0.0, 1.0);
        return kPi * (1.0 - cc * cc);
    }
    double coreKappa() const override { return 1.0; }
    double meanCosine() const override { return 2.0 / 3.0; }
};

} // namespace

double Kernel::equivalentKappa() const { return kappaFromMeanCosine(meanCosine()); }

double Kernel::truncationAngle(double tail) const {
    const double total = energy();
    if (!(tail > 0.0)) return kPi;
    const double want = (1.0 - tail) * total;
    if (energyAbove(std::cos(kPi)) < want) return kPi;
    // energyAbove(cos θ) grows with θ: bisect on θ (not on c, which loses θ near 0).
    double lo = 0.0, hi = kPi;
    for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (energyAbove(std::cos(mid)) >= want) hi = mid; else lo = mid;
    }
    return hi;
}

double Kernel::coreSigma() const {
    const double k = coreKappa();
    return k > 1.0 / (kPi * kPi) ? 1.0 / std::sqrt(k) : kPi;
}

double vmfMeanCosine(double kappa) {
    if (kappa < 1e-3) return kappa / 3.0 - kappa * kappa * kappa / 45.0;  // Laurent series of coth
    if (kappa > 20.0) return 1.0 - 1.0 / kappa;  // coth κ = 1 + 2e^{−2κ} + …, below 1e-17 here
    return 1.0 / std::tanh(kappa) - 1.0 / kappa;
}

double kappaFromMeanCosine(double m) {
    if (!(m > 0.0)) return 0.0;
    if (m >= 1.0) return 1e300;
    if (m > 1.0 - 1.0 / 20.0) return 1.0 / (1.0 - m);  // inverse of 1 − 1/κ (exact for κ > 20)
    double lo = std::log(1e-12), hi = std::log(20.0);
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (vmfMeanCosine(std::exp(mid)) < m) lo = mid; else hi = mid;
    }
    return std::exp(0.5 * (lo + hi));
}

double kappaFromSigmaDeg(double sigmaDeg) {
    const double s = sigmaDeg * kPi / 180.0;
    return 1.0 / (s * s);
}

double sigmaDegFromKappa(double kappa) { return 180.0 / kPi / std::sqrt(kappa); }

std::unique_ptr<Kernel> makeGaussianKernel(double kappa) { return std::make_unique<GaussianKernel>(kappa); }
std::unique_ptr<Kernel> makePhongKernel(double exponent) { return std::make_unique<PhongKernel>(exponent); }
std::unique_ptr<Kernel> makeBlinnKernel(double exponent) { return std::make_unique<BlinnKernel>(exponent); }
std::unique_ptr<Kernel> makeGgxKernel(double alpha) { return std::make_unique<GgxKernel>(alpha); }
std::unique_ptr<Kernel> makeCosineKernel() { return std::make_unique<CosineKernel>(); }

} // namespace sphmap
