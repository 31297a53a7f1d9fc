#pragma once
// Rotationally symmetric lobes on the sphere: the kernels `blur` convolves an environment with.
//
// Every kernel is a function of the angle θ between the lobe axis and a direction, written in
// terms of c = cos θ (what a dot product gives). Values are unnormalised (peak 1); blur
// normalises the discrete weights per output texel, which keeps a constant map constant.
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace sphmap {

enum class KernelType { Gaussian, Phong, Blinn, Ggx, Cosine };

/// One lobe: its value at an angle, its energy, the angle that holds all but a fraction of its
/// energy, and the Gaussian (von Mises–Fisher) lobe that stands in for it.
class Kernel {
public:
    virtual ~Kernel() = default;
    virtual KernelType type() const = 0;
    /// "gaussian(sigma=8deg)", "phong(n=64)", ... for messages and file attributes.
    virtual std::string name() const = 0;
    /// The lobe's value at cos θ = c ∈ [−1, 1] (1 at θ = 0, never negative).
    virtual double value(double c) const = 0;
    /// ∫ value dω over directions with cos θ ≥ c (closed form), in sr. energyAbove(−1) is the
    /// lobe's total energy.
    virtual double energyAbove(double c) const = 0;
    /// The concentration κ of the vMF lobe e^{κ(c−1)} with the same curvature at the peak
    /// (d ln value / dc at c = 1): what decides how finely a blurred map must be sampled.
    virtual double coreKappa() const = 0;
    /// The concentration of the vMF lobe with the same mean cosine ∫c·k dω / ∫k dω (closed
    /// form): the Gaussian of equal overall spread. Equals coreKappa() for the Gaussian.
    virtual double equivalentKappa() const;
    /// The mean cosine ∫c·k dω / ∫k dω of the lobe (closed form).
    virtual double meanCosine() const = 0;

    /// Total energy ∫ value dω (sr).
    double energy() const { return energyAbove(-1.0); }
    /// The angle θ (radians) outside which lies at most `tail` of the energy (bisection on the
    /// closed-form energy; π when the tail must include the whole sphere).
    double truncationAngle(double tail) const;
    /// The Gaussian σ (radians) of the core: 1/√coreKappa.
    double coreSigma() const;
};

/// vMF lobe e^{κ(c−1)}; σ = 1/√κ radians is the Gaussian's standard deviation per axis.
std::unique_ptr<Kernel> makeGaussianKernel(double kappa);
/// Phong lobe max(c, 0)^n around the reflected direction.
std::unique_ptr<Kernel> makePhongKernel(double exponent);
/// Blinn–Phong lobe cos^n(θ_h) with the half vector at θ/2 (view along the normal):
/// ((1 + c)/2)^{n/2}; n ≈ 4× the Phong exponent of the same width.
std::unique_ptr<Kernel> makeBlinnKernel(double exponent);
/// GGX (Trowbridge–Reitz) lobe of the reflected direction for roughness α, view along the
/// normal: D(h)/4 with cos θ_h = cos(θ/2), scaled to peak 1: α⁴ / (α² cos²θ_h + sin²θ_h)².
std::unique_ptr<Kernel> makeGgxKernel(double alpha);
/// Clamped cosine max(c, 0): the irradiance (diffuse) lobe.
std::unique_ptr<Kernel> makeCosineKernel();

/// The vMF concentration whose mean cosine is m (inverse of coth κ − 1/κ), for m in (0, 1).
double kappaFromMeanCosine(double meanCosine);
/// Mean cosine coth κ − 1/κ of the vMF lobe (stable for small and large κ).
double vmfMeanCosine(double kappa);

/// σ in degrees ↔ κ = 1/σ² (σ in radians).
double kappaFromSigmaDeg(double sigmaDeg);
double sigmaDegFromKappa(double kappa);

} // namespace sphmap
