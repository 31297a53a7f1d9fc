#pragma once
// The kernels of fast_kernels.h written once over a SIMD "lane set" S (a double, or four in an
// AVX2 register): S::V the values, S::M the masks, S::N lanes. Included by fast_kernels.cpp
// (portable) and fast_kernels_avx2.cpp (compiled for AVX2 + FMA); everything here has internal
// linkage, so the two builds never mix.
// The latlong, angular and cube kernels work on the directions as given (their formulas are
// ratios and angles); the sphere map normalises first.
//
// Polynomials: Chebyshev interpolation at 8 (atan) and 6 (sin, cos) nodes, fitted in long double
// and checked on 2·10⁵ points: atan(x) = x·P(x²) on |x| ≤ tan(π/8), |error| ≤ 2.7e-13;
// sin(x) = x·S(x²), cos(x) = C(x²) on |x| ≤ π/4, |error| ≤ 3.5e-15 and 5.6e-14.
#include <cstdint>

#include "fast_kernels.h"

namespace sphmap::fast {
namespace {

constexpr double kPiK = 3.14159265358979323846;
constexpr double kTanPi8 = 0.41421356237309503;
constexpr double kAtanP[8] = {0.99999999999924472,  -0.33333333276922494, 0.19999993053555895,  -0.14285386553754961,
                              0.11103456908992876,  -0.089925529065166404, 0.069741976880293585, -0.037655106034684326};
constexpr double kSinP[6] = {0.99999999999999567,    -0.16666666666616686,    0.0083333333238781952,
                             -0.00019841263298409209, 2.7555271896617008e-06, -2.47565589709239e-08};
constexpr double kCosP[6] = {0.99999999999994438,    -0.49999999999351113,    0.041666666543911192,
                             -0.0013888880393776383, 2.4798928755335455e-05, -2.717342984283879e-07};

// Float atan(x) = x·P(x²) on |x| ≤ tan(π/8): Cephes' atanf polynomial (peak relative error
// 1.9e-7 in its documentation); the float kernel's whole angle error is measured by
// tests/test_fast_path.cpp against kLatlongFloatAngleError.
constexpr double kAtanPF[5] = {1.0, -3.33329491539e-1, 1.99777106478e-1, -1.38776856032e-1, 8.05374449538e-2};

template <class S, int K>
inline typename S::V poly(typename S::V z, const double (&c)[K]) {
    typename S::V p = S::set(c[K - 1]);
    for (int k = K - 2; k >= 0; --k) p = S::fma(p, z, S::set(c[k]));
    return p;
}

// atan2(y, x) with std::atan2's quadrants and signed zeros, |error| ≤ 3e-13 rad with the double
// polynomial kAtanP (the default); with a float lane set and kAtanPF, the float kernel's.
template <class S, int K = 8>
inline typename S::V atan2Fast(typename S::V y, typename S::V x, const double (&coef)[K] = kAtanP) {
    using V = typename S::V;
    const V ax = S::abs(x), ay = S::abs(y);
    const V mx = S::max(ax, ay), mn = S::min(ax, ay);
    const auto big = S::gt(mn, S::set(kTanPi8) * mx);
    const V num = S::sel(big, mn - mx, mn);
    V den = S::sel(big, mn + mx, mx);
    den = S::sel(S::le(den, S::set(0.0)), S::set(1.0), den);  // 0/0 (both zero): angle 0
    const V t = num / den;
    V r = t * poly<S>(t * t, coef);
    r = r + S::sel(big, S::set(kPiK / 4), S::set(0.0));
    r = S::sel(S::gt(ay, ax), S::set(kPiK / 2) - r, r);
    r = S::sel(S::signbit(x), S::set(kPiK) - r, r);
    return S::sel(S::signbit(y), S::set(0.0) - r, r);
}

// sin θ and cos θ for |θ| ≤ 2π (quadrant reduction to |x| ≤ π/4), |error| ≤ 1e-13.
template <class S>
inline void sinCosFast(typename S::V theta, typename S::V& s, typename S::V& c) {
    using V = typename S::V;
    const V k = S::floor(theta * S::set(2.0 / kPiK) + S::set(0.5));
    const V x = (theta - k * S::set(1.5707963267948966)) - k * S::set(6.123233995736766e-17);
    const V q = k - S::set(4.0) * S::floor(k * S::set(0.25));  // k mod 4, in 0..3
    const V z = x * x;
    const V sx = x * poly<S>(z, kSinP), cx = poly<S>(z, kCosP);
    const V nsx = S::set(0.0) - sx, ncx = S::set(0.0) - cx;
    const auto q1 = S::eq(q, S::set(1.0)), q2 = S::eq(q, S::set(2.0)), q3 = S::eq(q, S::set(3.0));
    s = S::sel(q1, cx, S::sel(q2, nsx, S::sel(q3, ncx, sx)));
    c = S::sel(q1, nsx, S::sel(q2, ncx, S::sel(q3, sx, cx)));
}

// Loads three direction components; `redo` marks lanes that are not finite directions of
// ordinary length (safeNormalize's slow path): their result is replaced later by the exact
// method. With `normalise` the lanes come back unit length; the latlong, angular and cube
// formulas are ratios and angles of components, which need no normalising.
template <class S, bool normalise>
inline void loadDir(DirsIn d, int i, int k, typename S::V& x, typename S::V& y, typename S::V& z, typename S::M& redo) {
    using V = typename S::V;
    x = S::loadn(d.x + i, k, 0.0);
    y = S::loadn(d.y + i, k, 0.0);
    z = S::loadn(d.z + i, k, 1.0);
    const V l2 = x * x + y * y + z * z;
    const auto ok = S::mand(S::gt(l2, S::set(1e-280)), S::lt(l2, S::set(1e280)));
    redo = S::mnot(ok);
    if (normalise) {
        const V inv = S::set(1.0) / S::sqrt(S::sel(ok, l2, S::set(1.0)));
        x = x * inv;
        y = y * inv;
        z = z * inv;
    }
    x = S::sel(ok, x, S::set(0.0));
    y = S::sel(ok, y, S::set(0.0));
    z = S::sel(ok, z, S::set(1.0));
}

template <class S>
inline void writeFlags(std::uint8_t* flags, int k, typename S::M interior, typename S::M redo) {
    S::storeBytes(flags, S::sel(redo, S::set(kRedo), S::sel(interior, S::set(kInterior), S::set(kOnMap))), k);
}

// Are the 2×2 texels floor(p − 0.5) + {0,1}² all inside the disc of an n×n disc map? The same
// arithmetic as texelValid (half-integers: exact), at the farthest of the four centres.
template <class S>
inline typename S::M discInterior(typename S::V px, typename S::V py, double half) {
    using V = typename S::V;
    const V cx0 = S::floor(px - S::set(0.5)) + S::set(0.5 - half), cy0 = S::floor(py - S::set(0.5)) + S::set(0.5 - half);
    const V cx1 = cx0 + S::set(1.0), cy1 = cy0 + S::set(1.0);
    const V d2 = S::max(cx0 * cx0, cx1 * cx1) + S::max(cy0 * cy0, cy1 * cy1);
    return S::le(d2, S::set(half * half));
}

template <class S>
void sphereDirsToPixelsT(int count, DirsIn d, PixelsOut p, int n) {
    using V = typename S::V;
    const double half = 0.5 * n;
    for (int i = 0; i < count; i += S::N) {
        const int k = count - i < S::N ? count - i : S::N;
        V x, y, z;
        typename S::M redo;
        loadDir<S, true>(d, i, k, x, y, z, redo);
        // q = 1 + z, or (x² + y²)/(1 − z) below the equator (no cancellation near the rim).
        const V q = S::sel(S::ge(z, S::set(0.0)), S::set(1.0) + z, (x * x + y * y) / S::max(S::set(1.0) - z, S::set(1e-300)));
        const V m = S::set(2.0) * S::sqrt(S::set(2.0) * q);
        const auto zero = S::le(m, S::set(0.0));  // −z exactly: the right-hand rim point
        const V im = S::set(1.0) / S::sel(zero, S::set(1.0), m);
        const V s = S::sel(zero, S::set(1.0), x * im + S::set(0.5));
        const V t = S::sel(zero, S::set(0.5), y * im + S::set(0.5));
        // Inside [0, n]² (the formula's rounding could leave it by an ulp).
        const V px = S::min(S::max(s * S::set(double(n)), S::set(0.0)), S::set(double(n)));
        const V py = S::min(S::max((S::set(1.0) - t) * S::set(double(n)), S::set(0.0)), S::set(double(n)));
        S::storen(p.x + i, px, k);
        S::storen(p.y + i, py, k);
        writeFlags<S>(p.flags + i, k, discInterior<S>(px, py, half), redo);
    }
}

template <class S>
void latlongDirsToPixelsT(int count, DirsIn d, PixelsOut p, int w, int h) {
    using V = typename S::V;
    for (int i = 0; i < count; i += S::N) {
        const int k = count - i < S::N ? count - i : S::N;
        V x, y, z;
        typename S::M redo;
        loadDir<S, false>(d, i, k, x, y, z, redo);
        const V lon = atan2Fast<S>(x, z);
        const V lat = atan2Fast<S>(y, S::sqrt(x * x + z * z));
        V px = (S::set(0.5) - lon * S::set(1.0 / (2 * kPiK))) * S::set(double(w));
        px = S::sel(S::ge(px, S::set(double(w))), px - S::set(double(w)), px);
        px = S::sel(S::lt(px, S::set(0.0)), px + S::set(double(w)), px);
        const V py = S::min(S::max((S::set(0.5) - lat * S::set(1.0 / kPiK)) * S::set(double(h)), S::set(0.0)), S::set(double(h)));
        S::storen(p.x + i, px, k);
        S::storen(p.y + i, py, k);
        const V fx = px - S::set(0.5), fy = py - S::set(0.5);
        const auto in = S::mand(S::mand(S::ge(fx, S::set(0.0)), S::lt(fx, S::set(w - 1.0))),
                                S::mand(S::ge(fy, S::set(0.0)), S::lt(fy, S::set(h - 1.0))));
        writeFlags<S>(p.flags + i, k, in, redo);
    }
}

// The latlong with the two atan2 in float (SF: SF::N floats, SF::N / SD::N double registers):
// directions → float (lanes whose squared length in float is not within [1e-30, 1e30] are
// kRedo: tiny, huge or not finite, for the exact method), longitude and latitude in float, then
// converted to double for the positions (a float position would round to 2.4e-4 px at 4096).
// Angle error ≤ kLatlongFloatAngleError (fast_kernels.h).
template <class SF, class SD>
void latlongDirsToPixelsFloatT(int count, DirsIn d, PixelsOut p, int w, int h) {
    using V = typename SF::V;
    using VD = typename SD::V;
    constexpr int H = SF::N / SD::N;
    for (int i = 0; i < count; i += SF::N) {
        const int k = count - i < SF::N ? count - i : SF::N;
        V x = SF::loadDoubles(d.x + i, k, 0.0), y = SF::loadDoubles(d.y + i, k, 0.0), z = SF::loadDoubles(d.z + i, k, 1.0);
        const V l2 = x * x + y * y + z * z;
        const auto ok = SF::mand(SF::gt(l2, SF::set(1e-30)), SF::lt(l2, SF::set(1e30)));
        x = SF::sel(ok, x, SF::set(0.0));
        y = SF::sel(ok, y, SF::set(0.0));
        z = SF::sel(ok, z, SF::set(1.0));
        const V lon = atan2Fast<SF>(x, z, kAtanPF);
        const V lat = atan2Fast<SF>(y, SF::sqrt(x * x + z * z), kAtanPF);
        for (int hh = 0; hh < H; ++hh) {
            const int j = i + hh * SD::N;
            const int kk = k - hh * SD::N < SD::N ? k - hh * SD::N : SD::N;
            if (kk <= 0) break;
            const auto redo = SD::mnot(SF::maskHalf(ok, hh));
            VD px = (SD::set(0.5) - SF::half(lon, hh) * SD::set(1.0 / (2 * kPiK))) * SD::set(double(w));
            px = SD::sel(SD::ge(px, SD::set(double(w))), px - SD::set(double(w)), px);
            px = SD::sel(SD::lt(px, SD::set(0.0)), px + SD::set(double(w)), px);
            const VD py = SD::min(SD::max((SD::set(0.5) - SF::half(lat, hh) * SD::set(1.0 / kPiK)) * SD::set(double(h)), SD::set(0.0)),
                                  SD::set(double(h)));
            SD::storen(p.x + j, px, kk);
            SD::storen(p.y + j, py, kk);
            const VD fx = px - SD::set(0.5), fy = py - SD::set(0.5);
            const auto in = SD::mand(SD::mand(SD::ge(fx, SD::set(0.0)), SD::lt(fx, SD::set(w - 1.0))),
                                     SD::mand(SD::ge(fy, SD::set(0.0)), SD::lt(fy, SD::set(h - 1.0))));
            writeFlags<SD>(p.flags + j, kk, in, redo);
        }
    }
}

template <class S>
void angularDirsToPixelsT(int count, DirsIn d, PixelsOut p, int n) {
    using V = typename S::V;
    const double half = 0.5 * n;
    for (int i = 0; i < count; i += S::N) {
        const int k = count - i < S::N ? count - i : S::N;
        V x, y, z;
        typename S::M redo;
        loadDir<S, false>(d, i, k, x, y, z, redo);
        const V hh = S::sqrt(x * x + y * y);
        const V theta = atan2Fast<S>(hh, z);
        const auto axis = S::le(hh, S::set(0.0));
        const V f = theta * S::set(1.0 / kPiK) / S::sel(axis, S::set(1.0), hh);
        const V u = S::sel(axis, S::sel(S::gt(z, S::set(0.0)), S::set(0.0), S::set(1.0)), x * f);
        const V v = S::sel(axis, S::set(0.0), y * f);
        const V px = S::min(S::max((u + S::set(1.0)) * S::set(half), S::set(0.0)), S::set(double(n)));
        const V py = S::min(S::max((S::set(1.0) - v) * S::set(half), S::set(0.0)), S::set(double(n)));
        S::storen(p.x + i, px, k);
        S::storen(p.y + i, py, k);
        writeFlags<S>(p.flags + i, k, discInterior<S>(px, py, half), redo);
    }
}

template <class S>
void cubeDirsToFacesT(int count, DirsIn d, double* lxOut, double* lyOut, std::uint8_t* face, std::uint8_t* flags, int n) {
    using V = typename S::V;
    for (int i = 0; i < count; i += S::N) {
        const int k = count - i < S::N ? count - i : S::N;
        V x, y, z;
        typename S::M redo;
        loadDir<S, false>(d, i, k, x, y, z, redo);
        const V ax = S::abs(x), ay = S::abs(y), az = S::abs(z);
        // The face of the largest component, ties as in CubeProjection::dirToPixel (x, then y).
        const auto isX = S::mand(S::ge(ax, ay), S::ge(ax, az));
        const auto isY = S::mand(S::mnot(isX), S::ge(ay, az));
        const auto isZ = S::mnot(S::mor(isX, isY));
        const auto negX = S::lt(x, S::set(0.0)), negY = S::lt(y, S::set(0.0)), negZ = S::lt(z, S::set(0.0));
        // Face f = 2·axis + (negative); (a, b) = (d·u, d·v)/depth with kFaces' axes:
        // +X (z, −y), −X (−z, −y), +Y (x, −z), −Y (x, z), +Z (−x, −y), −Z (x, −y).
        const V fX = S::sel(negX, S::set(1.0), S::set(0.0));
        const V fY = S::sel(negY, S::set(3.0), S::set(2.0));
        const V fZ = S::sel(negZ, S::set(5.0), S::set(4.0));
        const V f = S::sel(isX, fX, S::sel(isY, fY, fZ));
        const V depth = S::sel(isX, ax, S::sel(isY, ay, az));
        const V an = S::sel(isX, S::sel(negX, S::set(0.0) - z, z), S::sel(isY, x, S::sel(negZ, x, S::set(0.0) - x)));
        const V bn = S::sel(isY, S::sel(negY, z, S::set(0.0) - z), S::set(0.0) - y);
        const V id = S::set(1.0) / depth;
        const V a = S::min(S::max(an * id, S::set(-1.0)), S::set(1.0));
        const V b = S::min(S::max(bn * id, S::set(-1.0)), S::set(1.0));
        S::storen(lxOut + i, (a + S::set(1.0)) * S::set(0.5 * n), k);
        S::storen(lyOut + i, (b + S::set(1.0)) * S::set(0.5 * n), k);
        (void)isZ;
        S::storeBytes(face + i, f, k);
        S::storeBytes(flags + i, S::sel(redo, S::set(kRedo), S::set(kOnMap)), k);
    }
}

template <class S>
void sphereRowToDirsT(int count, double x0, double step, double y, int n, double* dx, double* dy, double* dz,
                      std::uint8_t* valid) {
    using V = typename S::V;
    const double half = 0.5 * n;
    const double yy = 1.0 - y / half;
    // x / half as a product where that is exact (half a power of two: every size that is one,
    // 1024, 2048, …), so the valid flags stay pixelToDir's bit for bit; a division otherwise.
    const bool pow2 = (n & (n - 1)) == 0 && n >= 2;
    const double inv = 1.0 / half;
    for (int i = 0; i < count; i += S::N) {
        const int k = count - i < S::N ? count - i : S::N;
        const V q = S::iota(x0 + i * step, step);
        const V xx = (pow2 ? q * S::set(inv) : q / S::set(half)) - S::set(1.0);
        const V rho2 = xx * xx + S::set(yy * yy);
        const auto in = S::le(rho2, S::set(1.0));
        // (2x·w, 2y·w, 1 − 2ρ²), w = sqrt(1 − ρ²): a unit vector.
        const V w = S::sqrt(S::max(S::set(0.0), S::set(1.0) - rho2));
        S::storen(dx + i, S::sel(in, S::set(2.0) * xx * w, S::set(0.0)), k);
        S::storen(dy + i, S::sel(in, S::set(2.0 * yy) * w, S::set(0.0)), k);
        S::storen(dz + i, S::sel(in, S::set(1.0) - S::set(2.0) * rho2, S::set(1.0)), k);
        S::storeBytes(valid + i, S::sel(in, S::set(1.0), S::set(0.0)), k);
    }
}

template <class S>
void angularRowToDirsT(int count, double x0, double step, double y, int n, double* dx, double* dy, double* dz,
                       std::uint8_t* valid) {
    using V = typename S::V;
    const double half = 0.5 * n;
    const double vv = 1.0 - y / half;
    for (int i = 0; i < count; i += S::N) {
        const int k = count - i < S::N ? count - i : S::N;
        const V uu = S::iota(x0 + i * step, step) / S::set(half) - S::set(1.0);
        const V r2 = uu * uu + S::set(vv * vv);
        const auto in = S::le(r2, S::set(1.0));
        const V r = S::sqrt(S::min(r2, S::set(1.0)));
        V s, c;
        sinCosFast<S>(S::set(kPiK) * r, s, c);
        const auto centre = S::le(r, S::set(0.0));
        const V f = s / S::sel(centre, S::set(1.0), r);
        const auto use = S::mand(in, S::mnot(centre));
        S::storen(dx + i, S::sel(use, uu * f, S::set(0.0)), k);
        S::storen(dy + i, S::sel(use, S::set(vv) * f, S::set(0.0)), k);
        S::storen(dz + i, S::sel(use, c, S::set(1.0)), k);
        S::storeBytes(valid + i, S::sel(in, S::set(1.0), S::set(0.0)), k);
    }
}

template <class S>
void latlongRowToDirsT(int count, double x0, double step, int w, double c, double s, double* dx, double* dy, double* dz) {
    using V = typename S::V;
    for (int i = 0; i < count; i += S::N) {
        const int k = count - i < S::N ? count - i : S::N;
        const V lon = (S::set(0.5) - S::iota(x0 + i * step, step) * S::set(1.0 / w)) * S::set(2 * kPiK);
        V sl, cl;
        sinCosFast<S>(lon, sl, cl);
        S::storen(dx + i, sl * S::set(c), k);
        S::storen(dy + i, S::set(s), k);
        S::storen(dz + i, cl * S::set(c), k);
    }
}

} // namespace
} // namespace sphmap::fast
