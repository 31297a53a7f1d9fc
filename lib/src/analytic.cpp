#include "sphmap/analytic.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "sphmap/parallel.h"
#include "sphere_math.h"

namespace sphmap {

namespace {

// Uniform double in [0, 1) from raw mt19937 output (std distributions differ between libraries).
double uniform(std::mt19937& rng) { return (double(rng() >> 5) * 67108864.0 + double(rng() >> 6)) / 9007199254740992.0; }
} // namespace

glm::dvec3 AnalyticEnvironment::eval(const Vec3& w) const {
    glm::dvec3 v = constant;
    for (const auto& g : lobes) v += g.amplitude * std::exp(g.sharpness * (glm::dot(w, g.axis) - 1.0));
    return v;
}

glm::dvec3 AnalyticEnvironment::evalBlurred(const Vec3& w, double kappa) const {
    if (kappa <= 0) return eval(w);
    // A spherical Gaussian μ·e^{λ(ω·p−1)} convolved with the normalised vMF of concentration κ:
    // with a = κω + λp, μ·κ/|a| · e^{|a|−λ−κ} · (1 − e^{−2|a|}) / (1 − e^{−2κ}). The constant
    // stays constant.
    glm::dvec3 v = constant;
    const double denom = -std::expm1(-2.0 * kappa);
    for (const auto& g : lobes) {
        const double a = glm::length(kappa * w + g.sharpness * g.axis);
        const double ratio = a > 1e-12 ? -std::expm1(-2.0 * a) / a : 2.0;
        v += g.amplitude * (kappa * ratio * std::exp(a - g.sharpness - kappa) / denom);
    }
    return v;
}

glm::dvec3 AnalyticEnvironment::flux() const {
    // ∫ μ e^{λ(ω·p−1)} dω = 2πμ (1 − e^{−2λ}) / λ
    glm::dvec3 f = 4.0 * kPi * constant;
    for (const auto& g : lobes) f += g.amplitude * (2.0 * kPi * -std::expm1(-2.0 * g.sharpness) / g.sharpness);
    return f;
}

AnalyticEnvironment AnalyticEnvironment::random(uint32_t seed, int count, double minSharp, double maxSharp) {
    std::mt19937 rng(seed);
    AnalyticEnvironment env;
    env.constant = glm::dvec3(0.05 + 0.1 * uniform(rng), 0.05 + 0.1 * uniform(rng), 0.05 + 0.1 * uniform(rng));
    for (int i = 0; i < count; ++i) {
        const double z = 2.0 * uniform(rng) - 1.0, phi = 2.0 * kPi * uniform(rng);
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        SphericalGaussian g;
        g.axis = Vec3(r * std::cos(phi), r * std::sin(phi), z);
        g.sharpness = minSharp * std::pow(maxSharp / minSharp, uniform(rng));
        g.amplitude = glm::dvec3(0.2 + uniform(rng), 0.2 + uniform(rng), 0.2 + uniform(rng)) * 2.0;
        env.lobes.push_back(g);
    }
    return env;
}

Image renderAnalytic(const AnalyticEnvironment& env, const Projection& proj, int samplesPerAxis, double kappa, int threads) {
    const int W = proj.width(), H = proj.height(), n = std::max(1, samplesPerAxis);
    // Sub-samples per axis: at least n, and enough that neighbouring samples are no further apart
    // than half the width of the narrowest lobe that reaches the texel (texels stretched along one axis, like the sphere map's
    // rim, get more samples along it).
    double maxSharp = kappa;
    for (const auto& g : env.lobes) maxSharp = std::max(maxSharp, g.sharpness);
    const double globalStep = maxSharp > 0 ? 0.5 / std::sqrt(maxSharp) : 1.0;
    Image img(W, H, 3, 0.0f);
    parallelFor(H, 4, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < W; ++x) {
                Vec2 e = texelAngularExtent(proj, x, y, 1);
                // The step that matters here: from the sharpest lobe that reaches this texel (a
                // lobe is negligible, e^{−32}, beyond 8/sqrt(λ) from its axis).
                const Vec3 dc = proj.pixelToDirExtended({x + 0.5, y + 0.5});
                double localSharp = kappa;
                for (const auto& g : env.lobes) {
                    const double a = std::atan2(glm::length(glm::cross(dc, g.axis)), glm::dot(dc, g.axis));
                    if (a < 8.0 / std::sqrt(g.sharpness) + 2.0 * std::max(e.x, e.y)) localSharp = std::max(localSharp, g.sharpness);
                }
                double step = localSharp > 0 ? 0.5 / std::sqrt(localSharp) : 1.0;
                if (e.x > step || e.y > step || !proj.texelValid(x, y)) {
                    // Stretched texels (a disc's rim, where θ grows like sqrt(1 − ρ)) get a finer
                    // lattice, at the global step: the integrand varies fastest at their outer edge.
                    e = 3.0 * texelAngularExtent(proj, x, y, 4);
                    step = std::min(step, globalStep);
                }
                // Composite 2-point Gauss–Legendre per axis (exact for cubics in each cell):
                // m cells, nodes at (k + 1/2 ± 1/(2√3)) / m, equal weights.
                const int mx = std::clamp(int(std::ceil(std::max(double(n), e.x / step) / 2)), 1, 128);
                const int my = std::clamp(int(std::ceil(std::max(double(n), e.y / step) / 2)), 1, 128);
                const auto node = [](int i, int m) { return ((i / 2) + 0.5 + ((i & 1) ? 0.28867513459481287 : -0.28867513459481287)) / m; };
                glm::dvec3 acc(0.0);
                double wsum = 0;
                for (int j = 0; j < 2 * my; ++j)
                    for (int i = 0; i < 2 * mx; ++i) {
                        const Vec2 q(x + node(i, mx), y + node(j, my));
                        const auto d = proj.pixelToDir(q);
                        if (!d) continue;
                        const double w = proj.solidAngleDensity(q);
                        if (w <= 0) continue;
                        acc += w * (kappa > 0 ? env.evalBlurred(*d, kappa) : env.eval(*d));
                        wsum += w;
                    }
                if (wsum <= 0) continue;
                float* o = img.at(x, y);
                for (int c = 0; c < 3; ++c) o[c] = float(acc[c] / wsum);
            }
    });
    return img;
}

} // namespace sphmap
