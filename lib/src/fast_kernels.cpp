// The portable build of the batch kernels (one double per lane; the compiler may vectorise it
// for the baseline x86-64 SSE2) and the run-time choice of the AVX2 + FMA build.
#include "fast_kernels.h"

#include <cmath>
#include <cstdlib>

#include "fast_kernels_impl.h"

namespace sphmap::fast {

#if SPHMAP_AVX2_KERNELS
#define SPHMAP_TRY_AVX2(call) \
    if (kAvx2) return avx2::call
#else
#define SPHMAP_TRY_AVX2(call) (void)0
#endif

// Entry points of fast_kernels_avx2.cpp (compiled for AVX2 + FMA; call only when usingAvx2()).
namespace avx2 {
void sphereDirsToPixels(int count, DirsIn d, PixelsOut p, int n);
void latlongDirsToPixels(int count, DirsIn d, PixelsOut p, int w, int h);
void latlongDirsToPixelsFloat(int count, DirsIn d, PixelsOut p, int w, int h);
void angularDirsToPixels(int count, DirsIn d, PixelsOut p, int n);
void cubeDirsToFaces(int count, DirsIn d, double* lx, double* ly, std::uint8_t* face, std::uint8_t* flags, int n);
void sphereRowToDirs(int count, double x0, double step, double y, int n, double* dx, double* dy, double* dz,
                     std::uint8_t* valid);
void angularRowToDirs(int count, double x0, double step, double y, int n, double* dx, double* dy, double* dz,
                      std::uint8_t* valid);
void latlongRowToDirs(int count, double x0, double step, int w, double c, double s, double* dx, double* dy, double* dz);
} // namespace avx2

namespace {

struct Scalar {
    using V = double;
    using M = bool;
    static constexpr int N = 1;
    static V set(double v) { return v; }
    static V iota(double base, double) { return base; }
    static V loadn(const double* p, int, double) { return *p; }
    static void storen(double* p, V v, int) { *p = v; }
    static V fma(V a, V b, V c) { return a * b + c; }
    static V sqrt(V a) { return std::sqrt(a); }
    static V abs(V a) { return std::fabs(a); }
    static V min(V a, V b) { return b < a ? b : a; }
    static V max(V a, V b) { return a < b ? b : a; }
    static V floor(V a) { return std::floor(a); }
    static V sel(M m, V a, V b) { return m ? a : b; }
    static M lt(V a, V b) { return a < b; }
    static M le(V a, V b) { return a <= b; }
    static M gt(V a, V b) { return a > b; }
    static M ge(V a, V b) { return a >= b; }
    static M eq(V a, V b) { return a == b; }
    static M signbit(V a) { return std::signbit(a); }
    static M mand(M a, M b) { return a && b; }
    static M mor(M a, M b) { return a || b; }
    static M mnot(M a) { return !a; }
    static int bits(M m) { return m ? 1 : 0; }
    static void storeBytes(std::uint8_t* p, V v, int) { *p = std::uint8_t(v); }
};

// One float per lane (the float latlong kernel's portable build); half() and maskHalf() give
// the double lane of Scalar it corresponds to.
struct ScalarF {
    using V = float;
    using M = bool;
    static constexpr int N = 1;
    static V set(double v) { return float(v); }
    static V loadDoubles(const double* p, int, double) { return float(*p); }
    static double half(V v, int) { return double(v); }
    static bool maskHalf(M m, int) { return m; }
    static V fma(V a, V b, V c) { return a * b + c; }
    static V sqrt(V a) { return std::sqrt(a); }
    static V abs(V a) { return std::fabs(a); }
    static V min(V a, V b) { return b < a ? b : a; }
    static V max(V a, V b) { return a < b ? b : a; }
    static V sel(M m, V a, V b) { return m ? a : b; }
    static M lt(V a, V b) { return a < b; }
    static M le(V a, V b) { return a <= b; }
    static M gt(V a, V b) { return a > b; }
    static M ge(V a, V b) { return a >= b; }
    static M signbit(V a) { return std::signbit(a); }
    static M mand(M a, M b) { return a && b; }
    static M mnot(M a) { return !a; }
};

bool detectAvx2() {
    if (const char* e = std::getenv("SPHMAP_NO_AVX2"); e && *e && *e != '0') return false;
#if SPHMAP_AVX2_KERNELS
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    return false;
#endif
}

const bool kHaveAvx2 = detectAvx2();
bool kAvx2 = kHaveAvx2;  // changed only by useAvx2 (tests), never while kernels run

} // namespace

bool usingAvx2() { return kAvx2; }
bool useAvx2(bool on) {
    kAvx2 = on && kHaveAvx2;
    return kAvx2;
}

void sphereDirsToPixels(int count, DirsIn d, PixelsOut p, int n) {
    SPHMAP_TRY_AVX2(sphereDirsToPixels(count, d, p, n));
    sphereDirsToPixelsT<Scalar>(count, d, p, n);
}
void latlongDirsToPixels(int count, DirsIn d, PixelsOut p, int w, int h) {
    SPHMAP_TRY_AVX2(latlongDirsToPixels(count, d, p, w, h));
    latlongDirsToPixelsT<Scalar>(count, d, p, w, h);
}
void latlongDirsToPixelsFloat(int count, DirsIn d, PixelsOut p, int w, int h) {
    SPHMAP_TRY_AVX2(latlongDirsToPixelsFloat(count, d, p, w, h));
    latlongDirsToPixelsFloatT<ScalarF, Scalar>(count, d, p, w, h);
}
void angularDirsToPixels(int count, DirsIn d, PixelsOut p, int n) {
    SPHMAP_TRY_AVX2(angularDirsToPixels(count, d, p, n));
    angularDirsToPixelsT<Scalar>(count, d, p, n);
}
void cubeDirsToFaces(int count, DirsIn d, double* lx, double* ly, std::uint8_t* face, std::uint8_t* flags, int n) {
    SPHMAP_TRY_AVX2(cubeDirsToFaces(count, d, lx, ly, face, flags, n));
    cubeDirsToFacesT<Scalar>(count, d, lx, ly, face, flags, n);
}
void sphereRowToDirs(int count, double x0, double step, double y, int n, double* dx, double* dy, double* dz,
                     std::uint8_t* valid) {
    SPHMAP_TRY_AVX2(sphereRowToDirs(count, x0, step, y, n, dx, dy, dz, valid));
    sphereRowToDirsT<Scalar>(count, x0, step, y, n, dx, dy, dz, valid);
}
void angularRowToDirs(int count, double x0, double step, double y, int n, double* dx, double* dy, double* dz,
                      std::uint8_t* valid) {
    SPHMAP_TRY_AVX2(angularRowToDirs(count, x0, step, y, n, dx, dy, dz, valid));
    angularRowToDirsT<Scalar>(count, x0, step, y, n, dx, dy, dz, valid);
}
void latlongRowToDirs(int count, double x0, double step, int w, double c, double s, double* dx, double* dy, double* dz) {
    SPHMAP_TRY_AVX2(latlongRowToDirs(count, x0, step, w, c, s, dx, dy, dz));
    latlongRowToDirsT<Scalar>(count, x0, step, w, c, s, dx, dy, dz);
}

} // namespace sphmap::fast
