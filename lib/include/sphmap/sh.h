#pragma once
// Spherical harmonics of an environment: the solid-angle-weighted projection of any layout, the
// clamped-cosine (irradiance) convolution of Ramamoorthi and Hanrahan, windows against ringing,
// reconstruction to a map, and the closed forms the tests check against.
//
// Basis (docs/engine.md, "Spherical harmonics"): real, orthonormal over the sphere
// (∫ Y_i Y_j dω = δ_ij), without the Condon–Shortley phase, the polar axis +z of the world frame
// (docs/design.md, "Conventions": right-handed, +y up), φ measured from +x toward +y. Coefficient
// i = l(l + 1) + m for band l and −l ≤ m ≤ l; m < 0 goes with sin(|m|φ), m > 0 with cos(mφ). For
// l ≤ 2 this is Ramamoorthi–Hanrahan's table and three.js's SphericalHarmonics3:
//   Y0 = 0.282095, Y1..3 = 0.488603·(y, z, x), Y4 = 1.092548·xy, Y5 = 1.092548·yz,
//   Y6 = 0.315392·(3z² − 1), Y7 = 1.092548·xz, Y8 = 0.546274·(x² − y²).
// Filament's cmgen uses the same functions with the Condon–Shortley phase: every coefficient of
// odd m has the opposite sign there (toConvention).
#include <glm/glm.hpp>

#include <vector>

#include "sphmap/analytic.h"
#include "sphmap/image.h"
#include "sphmap/projection.h"
#include "sphmap/status.h"

namespace sphmap {

/// The most bands the library computes (l ≤ 7, 64 coefficients).
constexpr int kMaxShBands = 8;

/// Coefficients of `bands` bands (bands² of them), one RGB triple each.
struct ShCoefficients {
    int bands = 0;
    std::vector<glm::dvec3> c;
    /// The function Σ c_i Y_i at a unit direction.
    glm::dvec3 eval(const Vec3& dir) const;
};

inline int shIndex(int l, int m) { return l * (l + 1) + m; }

/// The basis functions Y_0 … Y_{bands²−1} at a direction (normalised here), into out[bands²].
void shBasis(int bands, const Vec3& dir, double* out);

/// Â_l: the clamped cosine max(cos θ, 0) as a zonal function, 2π ∫₀¹ t P_l(t) dt (π, 2π/3, π/4,
/// 0, −π/24, 0, π/64, 0, …). Convolving radiance L with it gives irradiance E: E_lm = Â_l·L_lm.
double clampedCosineBand(int l);

/// The solid-angle-weighted projection of a map: c_i = Σ_texels L·Y_i(d)·Ω, with d the texel
/// centre's direction (turned by `rotation`: what the map shows in d counts at rotation·d) and Ω
/// the projection's texel solid angle. Colour channels 0–2 (a gray image counts as gray RGB;
/// alpha is ignored). bands in 1..kMaxShBands.
Result<ShCoefficients> projectSH(const Image& image, const Projection& proj, int bands, const Mat3& rotation = Mat3(1.0),
                                 int threads = 0);

/// The irradiance coefficients E_lm = Â_l·L_lm (Ramamoorthi and Hanrahan 2001): Σ E_i Y_i(n)
/// is the irradiance ∫ L(ω) max(n·ω, 0) dω of a surface with normal n.
ShCoefficients irradianceSH(const ShCoefficients& radiance);

/// Windows that damp the higher bands against ringing (Sloan, "Stupid spherical harmonics
/// tricks"): Hanning w_l = (1 + cos(πl/W))/2 and Lanczos σ w_l = sin(πl/W)/(πl/W) for l < W,
/// 0 from l = W on.
enum class ShWindow { None, Hanning, Lanczos };
double shWindowWeight(ShWindow window, int l, double width);
ShCoefficients applyWindow(const ShCoefficients& sh, ShWindow window, double width);

/// A map of Σ c_i Y_i · scale at every texel centre of `proj` (0 on texels outside the map).
Image renderSH(const ShCoefficients& sh, const Projection& proj, double scale = 1.0, int threads = 0);

/// Coefficient sets as other engines expect them. ThreeJs: this library's own basis (radiance
/// for LightProbe.sh, which applies Â_l itself). Filament: the Condon–Shortley sign on odd m,
/// and for irradiance coefficients the 1/π that cmgen's --sh-irradiance folds in (its SH then
/// reconstruct E/π). FilamentShader: cmgen's --sh-shader form, what Filament's
/// IndirectLight::Builder::irradiance(3, sh) takes: the first 3 bands of irradiance coefficients
/// times 1/π and the basis constants, so that Σ sh_i·p_i(n) = E(n)/π with the bare polynomials
/// p = (1, y, z, x, xy, yz, 3z² − 1, xz, x² − y²); the result has 3 bands.
enum class ShConvention { ThreeJs, Filament, FilamentShader };
ShCoefficients toConvention(const ShCoefficients& sh, ShConvention convention, bool irradiance);

/// Closed forms. A spherical Gaussian μ·e^{λ(ω·p − 1)} is zonal about p: by Funk–Hecke its
/// coefficients are μ·g_l(λ)·Y_lm(p) with g_l(λ) = 2π ∫ e^{λ(t−1)} P_l(t) dt = 4π·e^{−λ}·i_l(λ)
/// (i_l the modified spherical Bessel function of the first kind).
double sphericalGaussianBand(double sharpness, int l);
/// The SH of an analytic environment (constant + spherical Gaussians), in closed form.
ShCoefficients shOfAnalytic(const AnalyticEnvironment& env, int bands);

} // namespace sphmap
