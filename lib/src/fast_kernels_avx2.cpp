// The AVX2 + FMA build of the batch kernels (four doubles per register). Only this file is
// compiled for AVX2 (the pragma below, after every include, so no inline function of a shared
// header is built for it); fast_kernels.cpp calls it only when the CPU has AVX2 and FMA.
#include <cstdint>

#include "fast_kernels.h"

#if SPHMAP_AVX2_KERNELS
#include <immintrin.h>
#pragma GCC push_options
#pragma GCC target("avx2,fma")

#include "fast_kernels_impl.h"

namespace sphmap::fast::avx2 {
namespace {

struct Avx2 {
    using V = __m256d;
    using M = __m256d;
    static constexpr int N = 4;
    static V set(double v) { return _mm256_set1_pd(v); }
    static V iota(double base, double step) { return _mm256_setr_pd(base, base + step, base + 2 * step, base + 3 * step); }
    static V loadn(const double* p, int k, double fill) {
        if (k == 4) return _mm256_loadu_pd(p);
        alignas(32) double b[4] = {fill, fill, fill, fill};
        for (int j = 0; j < k; ++j) b[j] = p[j];
        return _mm256_load_pd(b);
    }
    static void storen(double* p, V v, int k) {
        if (k == 4) return _mm256_storeu_pd(p, v);
        alignas(32) double b[4];
        _mm256_store_pd(b, v);
        for (int j = 0; j < k; ++j) p[j] = b[j];
    }
    static V fma(V a, V b, V c) { return _mm256_fmadd_pd(a, b, c); }
    static V sqrt(V a) { return _mm256_sqrt_pd(a); }
    static V abs(V a) { return _mm256_andnot_pd(_mm256_set1_pd(-0.0), a); }
    static V min(V a, V b) { return _mm256_min_pd(b, a); }  // a when b is NaN, like Scalar::min
    static V max(V a, V b) { return _mm256_max_pd(b, a); }
    static V floor(V a) { return _mm256_floor_pd(a); }
    static V sel(M m, V a, V b) { return _mm256_blendv_pd(b, a, m); }
    static M lt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
    static M le(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LE_OQ); }
    static M gt(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
    static M ge(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_GE_OQ); }
    static M eq(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_EQ_OQ); }
    static M signbit(V a) {
        // All-ones where the sign bit is set (an arithmetic shift of the 64-bit lanes' sign).
        const __m256i s = _mm256_castpd_si256(a);
        return _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_setzero_si256(), s));
    }
    static M mand(M a, M b) { return _mm256_and_pd(a, b); }
    static M mor(M a, M b) { return _mm256_or_pd(a, b); }
    static M mnot(M a) { return _mm256_xor_pd(a, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))); }
    static int bits(M m) { return _mm256_movemask_pd(m); }
    // Four small non-negative whole numbers → four bytes.
    static void storeBytes(std::uint8_t* p, V v, int k) {
        const __m128i i32 = _mm256_cvttpd_epi32(v);
        const __m128i i8 = _mm_packus_epi16(_mm_packus_epi32(i32, i32), _mm_setzero_si128());
        const int w = _mm_cvtsi128_si32(i8);
        if (k == 4) __builtin_memcpy(p, &w, 4);
        else
            for (int j = 0; j < k; ++j) p[j] = std::uint8_t(w >> (8 * j));
    }
};

// Eight floats per register, for the float latlong kernel: half(v, 0 or 1) converts the low or
// high four to an Avx2 register, maskHalf widens a mask's half to 64-bit lanes.
struct Avx2F {
    using V = __m256;
    using M = __m256;
    static constexpr int N = 8;
    static V set(double v) { return _mm256_set1_ps(float(v)); }
    static V loadDoubles(const double* p, int k, double fill) {
        if (k == 8) return _mm256_set_m128(_mm256_cvtpd_ps(_mm256_loadu_pd(p + 4)), _mm256_cvtpd_ps(_mm256_loadu_pd(p)));
        alignas(32) double b[8] = {fill, fill, fill, fill, fill, fill, fill, fill};
        for (int j = 0; j < k; ++j) b[j] = p[j];
        return _mm256_set_m128(_mm256_cvtpd_ps(_mm256_load_pd(b + 4)), _mm256_cvtpd_ps(_mm256_load_pd(b)));
    }
    static __m256d half(V v, int hh) { return _mm256_cvtps_pd(hh ? _mm256_extractf128_ps(v, 1) : _mm256_castps256_ps128(v)); }
    static __m256d maskHalf(M m, int hh) {
        const __m128 q = hh ? _mm256_extractf128_ps(m, 1) : _mm256_castps256_ps128(m);
        return _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm_castps_si128(q)));
    }
    static V fma(V a, V b, V c) { return _mm256_fmadd_ps(a, b, c); }
    static V sqrt(V a) { return _mm256_sqrt_ps(a); }
    static V abs(V a) { return _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a); }
    static V min(V a, V b) { return _mm256_min_ps(b, a); }
    static V max(V a, V b) { return _mm256_max_ps(b, a); }
    static V sel(M m, V a, V b) { return _mm256_blendv_ps(b, a, m); }
    static M lt(V a, V b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
    static M le(V a, V b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
    static M gt(V a, V b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
    static M ge(V a, V b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
    static M signbit(V a) { return _mm256_castsi256_ps(_mm256_srai_epi32(_mm256_castps_si256(a), 31)); }
    static M mand(M a, M b) { return _mm256_and_ps(a, b); }
    static M mnot(M a) { return _mm256_xor_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(-1))); }
};

} // namespace

void sphereDirsToPixels(int count, DirsIn d, PixelsOut p, int n) { sphereDirsToPixelsT<Avx2>(count, d, p, n); }
void latlongDirsToPixels(int count, DirsIn d, PixelsOut p, int w, int h) { latlongDirsToPixelsT<Avx2>(count, d, p, w, h); }
void latlongDirsToPixelsFloat(int count, DirsIn d, PixelsOut p, int w, int h) {
    latlongDirsToPixelsFloatT<Avx2F, Avx2>(count, d, p, w, h);
}
void angularDirsToPixels(int count, DirsIn d, PixelsOut p, int n) { angularDirsToPixelsT<Avx2>(count, d, p, n); }
void cubeDirsToFaces(int count, DirsIn d, double* lx, double* ly, std::uint8_t* face, std::uint8_t* flags, int n) {
    cubeDirsToFacesT<Avx2>(count, d, lx, ly, face, flags, n);
}
void sphereRowToDirs(int count, double x0, double step, double y, int n, double* dx, double* dy, double* dz,
                     std::uint8_t* valid) {
    sphereRowToDirsT<Avx2>(count, x0, step, y, n, dx, dy, dz, valid);
}
void angularRowToDirs(int count, double x0, double step, double y, int n, double* dx, double* dy, double* dz,
                      std::uint8_t* valid) {
    angularRowToDirsT<Avx2>(count, x0, step, y, n, dx, dy, dz, valid);
}
void latlongRowToDirs(int count, double x0, double step, int w, double c, double s, double* dx, double* dy, double* dz) {
    latlongRowToDirsT<Avx2>(count, x0, step, w, c, s, dx, dy, dz);
}

} // namespace sphmap::fast::avx2

#pragma GCC pop_options
#endif
