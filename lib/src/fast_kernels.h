#pragma once
// The vectorised direction ↔ position kernels behind the layouts' batch methods
// (Projection::rowToDirs / dirsToPixels). Each runs on n structure-of-arrays elements; the AVX2 +
// FMA build is chosen at run time (fast_kernels_avx2.cpp), the portable one otherwise.
//
// Accuracy against the exact scalar methods (tests/test_fast_path.cpp checks it): the only
// approximations are atan (|error| ≤ 3e-13 rad) and sin/cos (≤ 1e-13); positions agree with the
// exact path to about 1e-12 of the image size (4e-9 texel at 16384 px), far below the 1e-3 texel
// budget of a projection (docs/design.md, "Error budgets"). The exception is
// latlongDirsToPixelsFloat (float atan2, for callers that accept a stated position error:
// Projection::dirsToPixelsWithin).
// The AVX2 + FMA build exists on x86 with GCC or Clang, unless SPHMAP_NO_SIMD compiles it out.
#if !defined(SPHMAP_NO_SIMD) && (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
#define SPHMAP_AVX2_KERNELS 1
#else
#define SPHMAP_AVX2_KERNELS 0
#endif

#include <algorithm>
#include <cstdint>

namespace sphmap::fast {

/// Flags written per element by the dirsToPixels kernels.
enum : std::uint8_t {
    kNoTexel = 0,   ///< the direction has no texel in the map
    kOnMap = 1,     ///< a position on the map
    kInterior = 2,  ///< on the map, and the 2×2 bilinear neighbourhood floor(p − 0.5) + {0,1}² is valid and in one chart
    kRedo = 3,      ///< the input was not a finite direction of ordinary length: use the exact scalar method
};

struct DirsIn {
    const double *x, *y, *z;
};
struct PixelsOut {
    double *x, *y;
    std::uint8_t* flags;
};

/// Sphere map of n×n texels.
void sphereDirsToPixels(int count, DirsIn d, PixelsOut p, int n);
/// Latlong of w×h texels.
void latlongDirsToPixels(int count, DirsIn d, PixelsOut p, int w, int h);
/// The same with the two atan2 in float: angle error ≤ kLatlongFloatAngleError, so positions
/// within latlongFloatErrorPx(w, h) of the exact ones (flags exact for the positions written).
void latlongDirsToPixelsFloat(int count, DirsIn d, PixelsOut p, int w, int h);
/// Bound on the float kernel's longitude and latitude error (rad), from the float input rounding
/// (2⁻²⁴ relative per component), the polynomial (1.9e-7 relative on ≤ 0.41) and the float
/// rounding of the quadrant offsets (≤ π: 1.2e-7 each), 3.8e-7 in all; tests/test_fast_path.cpp
/// measures the worst over 10⁵ random and adversarial directions (2.7e-7) and checks it is below.
constexpr double kLatlongFloatAngleError = 4e-7;
/// The float kernel's position bound in px for a w×h latlong (u spans 2π, v spans π), plus a
/// double rounding margin: ≤ 1e-3 px up to 15708 px wide (2:1).
inline double latlongFloatErrorPx(int w, int h) {
    constexpr double kPi = 3.14159265358979323846;
    const double pxPerRad = std::max(w / (2 * kPi), h / kPi);
    return kLatlongFloatAngleError * pxPerRad + 1e-9;
}
/// Angular map of n×n texels.
void angularDirsToPixels(int count, DirsIn d, PixelsOut p, int n);
/// Cube face (0..5, OpenEXR order) and face-local position (lx, ly) ∈ [0, n]² (before the
/// layout's placement and 180° turns); flags kOnMap or kRedo.
void cubeDirsToFaces(int count, DirsIn d, double* lx, double* ly, std::uint8_t* face, std::uint8_t* flags, int n);

/// Sphere map of n×n texels: unit directions at image positions (x0 + i·step, y), i < count;
/// valid[i] = 0 off the disc (the direction is then +z).
void sphereRowToDirs(int count, double x0, double step, double y, int n, double* dx, double* dy, double* dz,
                     std::uint8_t* valid);
/// Angular map, the same way.
void angularRowToDirs(int count, double x0, double step, double y, int n, double* dx, double* dy, double* dz,
                      std::uint8_t* valid);
/// Latlong w texels wide, a row whose latitude has cosine c and sine s: directions at
/// x = x0 + i·step (every position is on the map).
void latlongRowToDirs(int count, double x0, double step, int w, double c, double s, double* dx, double* dy, double* dz);

/// Does this machine run the AVX2 + FMA kernels? (SPHMAP_NO_AVX2=1 in the environment turns them off.)
bool usingAvx2();
/// For tests: run the AVX2 kernels (when the CPU has them) or the portable ones; returns what is
/// now used. Not thread-safe: call it while no kernel runs.
bool useAvx2(bool on);

} // namespace sphmap::fast
