// Kernel closed forms (energy, mean cosine, truncation, Gaussian equivalents) against numeric
// integration of value() over the sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "sphmap/kernel.h"

using namespace sphmap;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// ∫ f(θ) 2π sin θ dθ over [a, b] by composite Simpson with n (even) intervals.
double integrate(const std::function<double(double)>& f, double a, double b, int n = 200000) {
    const double h = (b - a) / n;
    double s = 0;
    for (int i = 0; i <= n; ++i) {
        const double t = a + i * h;
        const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
        s += w * f(t) * 2.0 * kPi * std::sin(t);
    }
    return s * h / 3.0;
}

struct Case {
    std::string label;
    std::shared_ptr<Kernel> kernel;
};

std::vector<Case> cases() {
    return {
        {"gaussian sigma 1deg", makeGaussianKernel(kappaFromSigmaDeg(1))},
        {"gaussian sigma 8deg", makeGaussianKernel(kappaFromSigmaDeg(8))},
        {"gaussian sigma 60deg", makeGaussianKernel(kappaFromSigmaDeg(60))},
        {"gaussian kappa 0.01", makeGaussianKernel(0.01)},
        {"phong 1", makePhongKernel(1)},
        {"phong 64", makePhongKernel(64)},
        {"phong 5000", makePhongKernel(5000)},
        {"blinn 4", makeBlinnKernel(4)},
        {"blinn 256", makeBlinnKernel(256)},
        {"ggx 0.05", makeGgxKernel(0.05)},
        {"ggx 0.3", makeGgxKernel(0.3)},
        {"ggx 0.97", makeGgxKernel(0.97)},
        {"ggx 1", makeGgxKernel(1.0)},
        {"cosine", makeCosineKernel()},
    };
}

/// Sharp lobes need the integration grid concentrated near θ = 0: integrate piecewise.
double numericEnergy(const Kernel& k, double thetaMax, const std::function<double(double)>& weight) {
    const double s = std::min(kPi, 40.0 * k.coreSigma());
    auto f = [&](double t) { return k.value(std::cos(t)) * weight(t); };
    if (thetaMax <= s) return integrate(f, 0, thetaMax);
    return integrate(f, 0, s) + integrate(f, s, thetaMax);
}

} // namespace

TEST(Kernel, PeakIsOneAndValuesAreNonNegative) {
    for (const auto& c : cases()) {
        SCOPED_TRACE(c.label);
        EXPECT_NEAR(c.kernel->value(1.0), 1.0, 1e-12);
        for (int i = 0; i <= 1000; ++i) {
            const double v = c.kernel->value(-1.0 + 2.0 * i / 1000.0);
            EXPECT_GE(v, 0.0);
            EXPECT_TRUE(std::isfinite(v));
        }
    }
}

TEST(Kernel, EnergyMatchesNumericIntegration) {
    for (const auto& c : cases()) {
        SCOPED_TRACE(c.label);
        const Kernel& k = *c.kernel;
        for (double theta : {0.01, 0.1, 0.5, 1.0, 2.0, kPi}) {
            const double numeric = numericEnergy(k, theta, [](double) { return 1.0; });
            // Simpson with 2e5 intervals per piece: relative error well below 1e-7 for these
            // smooth integrands; 1e-6 leaves room for the kinks of Phong / cosine at 90°.
            EXPECT_NEAR(k.energyAbove(std::cos(theta)), numeric, 1e-6 * k.energy() + 1e-12) << "theta " << theta;
        }
    }
}

TEST(Kernel, MeanCosineMatchesNumericIntegration) {
    for (const auto& c : cases()) {
        SCOPED_TRACE(c.label);
        const Kernel& k = *c.kernel;
        const double e = numericEnergy(k, kPi, [](double) { return 1.0; });
        const double m = numericEnergy(k, kPi, [](double t) { return std::cos(t); }) / e;
        EXPECT_NEAR(k.meanCosine(), m, 1e-6);  // same quadrature as above
    }
}

TEST(Kernel, EquivalentGaussianHasTheSameMeanCosine) {
    // The conversion to the equivalent vMF: the vMF lobe e^{κ(c−1)} with κ = equivalentKappa(),
    // integrated numerically, has the kernel's mean cosine.
    for (const auto& c : cases()) {
        SCOPED_TRACE(c.label);
        const double kappa = c.kernel->equivalentKappa();
        const auto g = makeGaussianKernel(kappa);
        const double e = numericEnergy(*g, kPi, [](double) { return 1.0; });
        const double m = numericEnergy(*g, kPi, [](double t) { return std::cos(t); }) / e;
        EXPECT_NEAR(m, c.kernel->meanCosine(), 1e-6);
    }
}

TEST(Kernel, ConversionRulesOfThumb) {
    // docs/design.md, blur: Phong cosⁿ ≈ vMF κ = n, Blinn n ≈ 4× Phong. By mean cosine the exact
    // equivalents are κ = n + 2 (Phong) and n/4 + 1 (Blinn) for large n (coth κ = 1 to 1e-17);
    // by the curvature at the peak, n and n/4 exactly.
    for (double n : {50.0, 200.0, 1000.0}) {
        EXPECT_NEAR(makePhongKernel(n)->equivalentKappa(), n + 2.0, 1e-6 * n);
        EXPECT_NEAR(makeBlinnKernel(n)->equivalentKappa(), n / 4.0 + 1.0, 1e-6 * n);
        EXPECT_DOUBLE_EQ(makePhongKernel(n)->coreKappa(), n);
        EXPECT_DOUBLE_EQ(makeBlinnKernel(n)->coreKappa(), n / 4.0);
        // Blinn 4n and Phong n have the same core width.
        EXPECT_NEAR(makeBlinnKernel(4 * n)->coreSigma(), makePhongKernel(n)->coreSigma(), 1e-12);
    }
}

TEST(Kernel, CoreKappaIsTheCurvatureAtThePeak) {
    // d ln k / dc at c = 1 by a one-sided finite difference (step 1e-6: truncation error
    // ~1e-6 · d² ln k / dc², rounding ~1e-10 / 1e-6): relative 1e-4.
    for (const auto& c : cases()) {
        SCOPED_TRACE(c.label);
        const Kernel& k = *c.kernel;
        const double h = 1e-6;
        const double fd = (std::log(k.value(1.0)) - std::log(k.value(1.0 - h))) / h;
        EXPECT_NEAR(k.coreKappa(), fd, 1e-4 * std::max(1.0, fd) + 1e-3);
    }
}

TEST(Kernel, GgxCoreAndTail) {
    for (double alpha : {0.05, 0.1, 0.2}) {
        const auto k = makeGgxKernel(alpha);
        // The core's σ is α/√(1 − α²) (not docs/design.md's √2·α, which is Beckmann's): within
        // 1e-12.
        EXPECT_NEAR(k->coreSigma(), alpha / std::sqrt(1.0 - alpha * alpha), 1e-12);
        // docs/design.md, blur: with σ = √2·α, 18 % of the mass lies beyond 3σ (fat tail).
        // Closed form: 1 − sin²θh/(α²cos²θh + sin²θh) at θh = 1.5·√2·α; small-angle limit
        // 1/5.5 = 0.182.
        const double theta = 3.0 * std::sqrt(2.0) * alpha;
        const double outside = 1.0 - numericEnergy(*k, theta, [](double) { return 1.0; }) / k->energy();
        const double th = 0.5 * theta, sh2 = std::sin(th) * std::sin(th), ch2 = 1.0 - sh2;
        EXPECT_NEAR(outside, 1.0 - sh2 / (alpha * alpha * ch2 + sh2), 1e-6);  // quadrature error
        // The α² terms lower it as α grows (0.164 at α = 0.2): docs/design.md's 18 % holds for
        // α ≤ 0.1.
        if (alpha <= 0.1) EXPECT_NEAR(outside, 0.18, 0.01);
    }
}

TEST(Kernel, TruncationAngleHoldsTheStatedEnergy) {
    for (const auto& c : cases()) {
        SCOPED_TRACE(c.label);
        const Kernel& k = *c.kernel;
        for (double tail : {1e-2, 1e-4, 1e-6}) {
            const double theta = k.truncationAngle(tail);
            ASSERT_GT(theta, 0.0);
            ASSERT_LE(theta, kPi);
            if (theta >= kPi) continue;  // the whole sphere is needed (wide lobes, tiny tails)
            const double outside = 1.0 - numericEnergy(k, theta, [](double) { return 1.0; }) / k.energy();
            // The bisection stops within 1e-24 rad; what is left is quadrature error (1e-7).
            EXPECT_NEAR(outside, tail, 0.01 * tail + 2e-7) << "tail " << tail;
        }
    }
}

TEST(Kernel, GaussianTruncationIsAFewSigma) {
    // For a sharp vMF the fraction outside θ is e^{−κ(1−cos θ)} (to e^{−2κ}): tail 1e-6 →
    // 1 − cos θ = ln(1e6)/κ, θ ≈ σ·√(2 ln 1e6) = 5.26σ.
    const double kappa = kappaFromSigmaDeg(2.0);
    const auto k = makeGaussianKernel(kappa);
    EXPECT_NEAR(k->truncationAngle(1e-6), std::acos(1.0 - std::log(1e6) / kappa), 1e-9);
    EXPECT_NEAR(k->truncationAngle(1e-6) / k->coreSigma(), 5.26, 0.01);
}

TEST(Kernel, VmfMeanCosineInverse) {
    for (double kappa : {1e-6, 1e-3, 0.5, 2.0, 19.9, 20.1, 1e3, 1e6}) {
        EXPECT_NEAR(kappaFromMeanCosine(vmfMeanCosine(kappa)) / kappa, 1.0, 1e-6) << kappa;
    }
    EXPECT_NEAR(sigmaDegFromKappa(kappaFromSigmaDeg(8.0)), 8.0, 1e-12);
}

TEST(Kernel, NamesSayWhatTheyAre) {
    EXPECT_EQ(makePhongKernel(64)->name(), "phong(n=64)");
    EXPECT_EQ(makeGgxKernel(0.3)->name(), "ggx(alpha=0.3)");
    EXPECT_NE(makeGaussianKernel(kappaFromSigmaDeg(8))->name().find("sigma=8deg"), std::string::npos);
    EXPECT_EQ(makeCosineKernel()->name(), "cosine(irradiance)");
}
