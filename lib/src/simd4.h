#pragma once
// Four float lanes (one RGB or RGBA texel) for the resampler's reads: SSE2 where the compiler
// targets it, plain loops otherwise (any other CPU, or SPHMAP_NO_SIMD). Both forms do the same
// IEEE operations lane by lane (add, sub, mul, min, max, float→double; no fused multiply-add:
// the library is built in ISO mode, where GCC does not contract), so they give the same results.
#include <cstddef>

#if !defined(SPHMAP_NO_SIMD) && defined(__SSE2__)
#define SPHMAP_SIMD_SSE2 1
#include <emmintrin.h>
#else
#define SPHMAP_SIMD_SSE2 0
#endif

namespace sphmap::simd {

#if SPHMAP_SIMD_SSE2

struct F4 {
    __m128 v;
};
inline F4 load4(const float* p) { return {_mm_loadu_ps(p)}; }
inline void store4(float* p, F4 a) { _mm_storeu_ps(p, a.v); }
inline F4 splat(float x) { return {_mm_set1_ps(x)}; }
inline F4 operator+(F4 a, F4 b) { return {_mm_add_ps(a.v, b.v)}; }
inline F4 operator-(F4 a, F4 b) { return {_mm_sub_ps(a.v, b.v)}; }
inline F4 operator*(F4 a, F4 b) { return {_mm_mul_ps(a.v, b.v)}; }
/// minps/maxps: the second operand where either is NaN, as `a < b ? a : b` is.
inline F4 min4(F4 a, F4 b) { return {_mm_min_ps(a.v, b.v)}; }
inline F4 max4(F4 a, F4 b) { return {_mm_max_ps(a.v, b.v)}; }
/// Lanes where acc < floor and acc < 0 take floor; true when any of the first n lanes did.
inline F4 raiseNegativeUndershoot(F4 acc, F4 floor, int n, bool& raised) {
    const __m128 under = _mm_and_ps(_mm_cmplt_ps(acc.v, floor.v), _mm_cmplt_ps(acc.v, _mm_setzero_ps()));
    raised = (_mm_movemask_ps(under) & ((1 << n) - 1)) != 0;
    return {_mm_or_ps(_mm_and_ps(under, floor.v), _mm_andnot_ps(under, acc.v))};
}

/// Four double accumulators.
struct D4 {
    __m128d lo = _mm_setzero_pd(), hi = _mm_setzero_pd();
};
/// acc += w · double(r), lane by lane.
inline void addScaled(D4& acc, double w, F4 r) {
    const __m128d wv = _mm_set1_pd(w);
    acc.lo = _mm_add_pd(acc.lo, _mm_mul_pd(wv, _mm_cvtps_pd(r.v)));
    acc.hi = _mm_add_pd(acc.hi, _mm_mul_pd(wv, _mm_cvtps_pd(_mm_movehl_ps(r.v, r.v))));
}
inline void store4(double* p, const D4& a) {
    _mm_storeu_pd(p, a.lo);
    _mm_storeu_pd(p + 2, a.hi);
}

#else

struct F4 {
    float v[4];
};
inline F4 load4(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
inline void store4(float* p, F4 a) {
    for (int i = 0; i < 4; ++i) p[i] = a.v[i];
}
inline F4 splat(float x) { return {{x, x, x, x}}; }
#define SPHMAP_F4_LANES(expr) \
    F4 r;                     \
    for (int i = 0; i < 4; ++i) r.v[i] = (expr); \
    return r
inline F4 operator+(F4 a, F4 b) { SPHMAP_F4_LANES(a.v[i] + b.v[i]); }
inline F4 operator-(F4 a, F4 b) { SPHMAP_F4_LANES(a.v[i] - b.v[i]); }
inline F4 operator*(F4 a, F4 b) { SPHMAP_F4_LANES(a.v[i] * b.v[i]); }
inline F4 min4(F4 a, F4 b) { SPHMAP_F4_LANES(a.v[i] < b.v[i] ? a.v[i] : b.v[i]); }
inline F4 max4(F4 a, F4 b) { SPHMAP_F4_LANES(a.v[i] > b.v[i] ? a.v[i] : b.v[i]); }
#undef SPHMAP_F4_LANES
inline F4 raiseNegativeUndershoot(F4 acc, F4 floor, int n, bool& raised) {
    raised = false;
    for (int i = 0; i < 4; ++i) {
        const bool under = acc.v[i] < floor.v[i] && acc.v[i] < 0.0f;
        if (under && i < n) raised = true;
        if (under) acc.v[i] = floor.v[i];
    }
    return acc;
}

struct D4 {
    double v[4] = {0, 0, 0, 0};
};
inline void addScaled(D4& acc, double w, F4 r) {
    for (int i = 0; i < 4; ++i) acc.v[i] += w * double(r.v[i]);
}
inline void store4(double* p, const D4& a) {
    for (int i = 0; i < 4; ++i) p[i] = a.v[i];
}

#endif

/// The bilinear read of four floats: v00 and the texel nc floats after it, and the same two in
/// the row rowStride floats below, weighted wx across and wy down (lerps in the order the scalar
/// bilinear uses).
inline F4 bilinear4(const float* v00, std::size_t rowStride, int nc, float wx, float wy) {
    const F4 ax = splat(wx), ay = splat(wy);
    const F4 a = load4(v00), b = load4(v00 + nc), c = load4(v00 + rowStride), d = load4(v00 + rowStride + nc);
    const F4 top = a + ax * (b - a), bot = c + ax * (d - c);
    return top + ay * (bot - top);
}

/// A hint that p will be read soon (nothing where the compiler has no such builtin).
inline void prefetch(const void* p) {
#if defined(__GNUC__) || defined(__clang__)
    __builtin_prefetch(p, 0, 3);
#else
    (void)p;
#endif
}

} // namespace sphmap::simd
