#pragma once
// Environments whose values (and blurred values) are known in closed form, for tests and
// benchmarks: a constant plus spherical Gaussians μ·e^{λ(ω·p − 1)}.
#include <cstdint>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/projection.h"

namespace sphmap {

struct SphericalGaussian {
    Vec3 axis;        ///< unit lobe axis p
    double sharpness; ///< λ
    glm::dvec3 amplitude; ///< μ per colour channel
};

struct AnalyticEnvironment {
    glm::dvec3 constant{0.0};
    std::vector<SphericalGaussian> lobes;

    /// Radiance in direction w (unit).
    glm::dvec3 eval(const Vec3& w) const;
    /// Radiance after convolution with a normalised von Mises–Fisher kernel of concentration κ
    /// (closed form; see docs/design.md, blur).
    glm::dvec3 evalBlurred(const Vec3& w, double kappa) const;
    /// Total flux ∫ L dω over the sphere (closed form).
    glm::dvec3 flux() const;

    /// A constant plus `count` lobes of sharpness log-uniform in [minSharp, maxSharp], axes and
    /// colours from a fixed seed.
    static AnalyticEnvironment random(uint32_t seed, int count = 12, double minSharp = 20,
                                      double maxSharp = 2000);
};

/// Renders an environment into a map, each texel the average over its area: composite 2-point
/// Gauss–Legendre over the texel with at least samplesPerAxis nodes per axis, more where the texel
/// spans more than half the narrowest lobe's width, weighted by solid angle. kappa > 0 renders
/// the vMF-blurred version.
Image renderAnalytic(const AnalyticEnvironment& env, const Projection& proj, int samplesPerAxis = 4,
                     double kappa = 0.0, int threads = 0);

} // namespace sphmap
