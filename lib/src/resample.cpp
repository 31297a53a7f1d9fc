// One resampler from any projection to any other: for every destination texel, the direction(s)
// it covers, turned into the source frame, looked up in the source with a seam-aware filter.
#include "sphmap/resample.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdlib>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "area_quad.h"
#include "projection_impl.h"
#include "sampling.h"
#include "simd4.h"
#include "sphmap/parallel.h"

namespace sphmap {

namespace {

constexpr int kMaxChannels = 4;
constexpr int kMaxAreaSamplesPerTexel = 1024;

struct FilterEntry {
    Filter filter;
    std::string_view name;
};
constexpr std::array<FilterEntry, 4> kFilters = {{
    {Filter::Nearest, "nearest"},
    {Filter::Bilinear, "bilinear"},
    {Filter::Bicubic, "bicubic"},
    {Filter::Area, "area"},
}};

// Bicubic read (float) of the 4×4 texels around p when they are all inside one chart and valid
// (sampleBicubic's direct case), NC = 3 or 4 channels; false (nothing written) otherwise or when
// a four-float read could pass the image's end. clampedOut: the undershoot clamp applied.
// oneChart: the source is one chart, `whole` (else chartAt is asked); full: proj.chartsAreFull().
template <int NC>
inline bool bicubicDirect(const Image& src, const Projection& proj, bool oneChart, const Chart& whole, bool full, double px,
                          double py, simd::F4& r, bool& clampedOut) {
    const double fx = px - 0.5, fy = py - 0.5;
    const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    if (x0 < 1 || y0 < 1 || x0 + 2 >= src.width || y0 + 2 >= src.height) return false;
    const Chart chart = oneChart ? whole : proj.chartAt(Vec2(px, py));
    if (!(x0 - 1 >= chart.x0 && y0 - 1 >= chart.y0 && x0 + 2 < chart.x1 && y0 + 2 < chart.y1 &&
          (full || (proj.texelValid(x0 - 1, y0 - 1) && proj.texelValid(x0 + 2, y0 - 1) && proj.texelValid(x0 - 1, y0 + 2) &&
                    proj.texelValid(x0 + 2, y0 + 2)))))
        return false;
    const size_t rowStride = size_t(src.width) * NC;
    const float* base = src.pixels.data() + size_t(y0 - 1) * rowStride + size_t(x0 - 1) * NC;
    if (base + 3 * rowStride + 3 * NC + 4 > src.pixels.data() + src.pixels.size()) return false;
    double wx[4], wy[4];
    cubicWeights(fx - x0, wx);
    cubicWeights(fy - y0, wy);
    using simd::F4;
    F4 acc = simd::splat(0.0f), mn = simd::splat(3.4e38f);
    for (int j = 0; j < 4; ++j) {
        const float* row = base + j * rowStride;
        const F4 t0 = simd::load4(row), t1 = simd::load4(row + NC), t2 = simd::load4(row + 2 * NC),
                 t3 = simd::load4(row + 3 * NC);
        F4 h = simd::splat(float(wx[0])) * t0;
        h = h + simd::splat(float(wx[1])) * t1;
        h = h + simd::splat(float(wx[2])) * t2;
        h = h + simd::splat(float(wx[3])) * t3;
        acc = acc + simd::splat(float(wy[j])) * h;
        mn = simd::min4(mn, simd::min4(simd::min4(t0, t1), simd::min4(t2, t3)));
    }
    // sampleBicubic's undershoot rule: never below the smallest tap where below 0.
    acc = simd::raiseNegativeUndershoot(acc, mn, NC, clampedOut);
    // Finite in, finite out: a sum of huge taps may overflow float; clamp as sampleBicubic does.
    r = simd::max4(simd::min4(acc, simd::splat(3.4e38f)), simd::splat(-3.4e38f));
    return true;
}

// bilinearInterior (a flag-2 position: the 2×2 texels interior) in four float lanes, NC = 3 or 4,
// the same operations per channel; false when a four-float read could pass the image's end.
template <int NC>
inline bool bilinearDirect(const Image& src, double px, double py, simd::F4& r) {
    const double fx = px - 0.5, fy = py - 0.5;
    const int x0 = int(fx), y0 = int(fy);
    const size_t rowStride = size_t(src.width) * NC;
    const float* v00 = src.pixels.data() + size_t(y0) * rowStride + size_t(x0) * NC;
    if (v00 + rowStride + NC + 4 > src.pixels.data() + src.pixels.size()) return false;
    r = simd::bilinear4(v00, rowStride, NC, float(fx - x0), float(fy - y0));
    return true;
}

// ---- The fast path for the point filters: the destination in tiles of kPointTileW × kPointTileH texels (a
// tile's source footprint stays in cache), per tile row one batch of directions from the
// destination (rowToDirs), rotated, one batch of positions from the source (dirsToPixelsWithin,
// kPointTolerancePx), then a direct bilinear/nearest read where the source says the 2×2
// neighbourhood is interior, and the seam-aware sampler elsewhere. The next row's positions are
// computed, and its source texels prefetched, before this row is read.
constexpr int kTile = 64;
// The point path's tiles (kPointTileW wide, kPointTileH high).
constexpr int kPointTileW = 64, kPointTileH = 64;

struct SpanBuffers {
    double dx[kPointTileW], dy[kPointTileW], dz[kPointTileW], px[kPointTileW], py[kPointTileW];
    std::uint8_t valid[kPointTileW], flags[kPointTileW];
};

constexpr std::uint8_t kOffMap = 4;  // span flag: the destination texel is not on the destination map

// The point filters' position tolerance (Projection::dirsToPixelsWithin): 1e-3 px moves a bilinear
// value by < 1e-3 of the step between neighbouring texels, and a nearest pick only where the
// exact position lies within 1e-3 px of a texel edge.
constexpr double kPointTolerancePx = 1e-3;

// Directions of `count` positions of one destination row (x0 + i·step, y), turned into the source
// frame, and their source positions. flags: 0 no source data (dirsToPixels gives 0 for positions
// outside the source image too), 1 on the source map, 2 interior, kOffMap off the destination map.
inline void mapSpan(const Projection& dstProj, const Projection& srcProj, const Mat3* R, double x0, double step, double y,
                    int count, SpanBuffers& b) {
    dstProj.rowToDirs(x0, step, y, count, b.dx, b.dy, b.dz, b.valid);
    // Only the texels from the first to the last one on the destination map go to the source
    // (a sphere map's corners are 21 % of its texels); the others are kOffMap.
    int first = 0, last = count;
    while (first < count && !b.valid[first]) ++first;
    while (last > first && !b.valid[last - 1]) --last;
    for (int i = 0; i < first; ++i) {
        b.flags[i] = kOffMap;
        b.px[i] = b.py[i] = 0.5;  // defined values for the gather's per-span pass
    }
    for (int i = last; i < count; ++i) {
        b.flags[i] = kOffMap;
        b.px[i] = b.py[i] = 0.5;
    }
    if (first == last) return;
    if (R) {
        const Mat3& m = *R;
        for (int i = first; i < last; ++i) {
            const double x = b.dx[i], yy = b.dy[i], z = b.dz[i];
            b.dx[i] = m[0][0] * x + m[1][0] * yy + m[2][0] * z;
            b.dy[i] = m[0][1] * x + m[1][1] * yy + m[2][1] * z;
            b.dz[i] = m[0][2] * x + m[1][2] * yy + m[2][2] * z;
        }
    }
    srcProj.dirsToPixelsWithin(kPointTolerancePx, last - first, b.dx + first, b.dy + first, b.dz + first, b.px + first,
                               b.py + first, b.flags + first);
    for (int i = first; i < last; ++i) b.flags[i] = b.valid[i] ? b.flags[i] : kOffMap;
}

// Bilinear read of the 2×2 texels at floor(p − 0.5), all inside one chart (flag 2), for any
// channel count; out gets nc values.
inline void bilinearInterior(const Image& src, double px, double py, float* out) {
    const double fx = px - 0.5, fy = py - 0.5;
    const int x0 = int(fx), y0 = int(fy);  // fx, fy ≥ 0 for interior positions
    const float ax = float(fx - x0), ay = float(fy - y0);
    const int c = src.channels;
    const float* v00 = src.at(x0, y0);
    const float* v01 = v00 + size_t(src.width) * c;
    for (int k = 0; k < c; ++k) {
        const float top = v00[k] + ax * (v00[c + k] - v00[k]);
        const float bot = v01[k] + ax * (v01[c + k] - v01[k]);
        out[k] = top + ay * (bot - top);
    }
}

// One destination tile with a point filter. NC: the source's channel count when 3 or 4 (SSE
// reads of four floats per texel), 0 for any. Every destination texel of the tile is written.
template <int NC, Filter F>
void fastPointTile(Image& dst, const Image& src, const Projection& srcProj, const Projection& dstProj, const Mat3* R,
                   bool addAlpha, int tx0, int tx1, int ty0, int ty1, size_t& clamped, size_t& empty) {
    SpanBuffers buf[2];
    const int nc = src.channels, outNc = dst.channels;
    const int count = tx1 - tx0;
    const size_t rowStride = size_t(src.width) * nc;
    const bool oneChart = !area::isCubeLayout(srcProj.layout()), full = srcProj.chartsAreFull();
    const Chart whole = srcProj.chartAt(Vec2(0.5, 0.5));
    // Software pipeline: the next row's positions are computed before this row is read (the
    // gather's loads then overlap the next batch's arithmetic).
    mapSpan(dstProj, srcProj, R, tx0 + 0.5, 1.0, ty0 + 0.5, count, buf[0]);
    // A four-float read at p is safe while p + 4 ≤ end (the 3-channel reads take one float more).
    const float* const srcEnd = src.pixels.data() + src.pixels.size();
    float v[kMaxChannels];
    for (int y = ty0; y < ty1; ++y) {
        const SpanBuffers& b = buf[(y - ty0) & 1];
        if (y + 1 < ty1) {
            SpanBuffers& next = buf[(y + 1 - ty0) & 1];
            mapSpan(dstProj, srcProj, R, tx0 + 0.5, 1.0, y + 1.5, count, next);
            if constexpr ((NC == 3 || NC == 4) && F != Filter::Bicubic) {
                // Prefetch the next row's 2×2 neighbourhoods while this row is read: cache misses
                // on those reads dominate the gather. The first and last float read in each of the
                // two source rows (7 or 8 floats may straddle a cache line); interior positions
                // only (≥ 0.5: the truncations are floors, the addresses inside the image).
                const float* const base = src.pixels.data();
                for (int i = 0; i < count; ++i) {
                    if (next.flags[i] != 2) continue;
                    const float* p = base + size_t(int(next.py[i] - 0.5)) * rowStride + size_t(int(next.px[i] - 0.5)) * NC;
                    simd::prefetch(p);
                    simd::prefetch(p + NC + 3);
                    simd::prefetch(p + rowStride);
                    simd::prefetch(p + rowStride + NC + 3);
                }
            }
        }
        float* out = dst.at(tx0, y);
        if constexpr ((NC == 3 || NC == 4) && F == Filter::Bilinear) {
            // Bilinear, 3 or 4 channels: first the span's base offsets and weights (no loads),
            // then the reads; a span whose texels are all direct reads runs without per-texel
            // tests.
            alignas(32) std::ptrdiff_t off[kPointTileW];
            alignas(32) float wx[kPointTileW], wy[kPointTileW];
            std::uint8_t direct[kPointTileW];
            alignas(16) std::int32_t ix[kPointTileW], iy[kPointTileW];
            bool allDirect = true;
            // fx, fy ≥ −0.5 (positions are in the image): truncation is safe. Two texels per
            // SSE2 step, the odd last one alone (all of them alone without SSE2).
            int i = 0;
#if SPHMAP_SIMD_SSE2
            const __m128d half = _mm_set1_pd(0.5);
            for (; i + 2 <= count; i += 2) {
                const __m128d fx = _mm_sub_pd(_mm_loadu_pd(b.px + i), half), fy = _mm_sub_pd(_mm_loadu_pd(b.py + i), half);
                const __m128i x0 = _mm_cvttpd_epi32(fx), y0 = _mm_cvttpd_epi32(fy);
                _mm_storel_epi64(reinterpret_cast<__m128i*>(ix + i), x0);
                _mm_storel_epi64(reinterpret_cast<__m128i*>(iy + i), y0);
                _mm_storel_pi(reinterpret_cast<__m64*>(wx + i), _mm_cvtpd_ps(_mm_sub_pd(fx, _mm_cvtepi32_pd(x0))));
                _mm_storel_pi(reinterpret_cast<__m64*>(wy + i), _mm_cvtpd_ps(_mm_sub_pd(fy, _mm_cvtepi32_pd(y0))));
            }
#endif
            for (; i < count; ++i) {
                const double fx = b.px[i] - 0.5, fy = b.py[i] - 0.5;
                ix[i] = int(fx);
                iy[i] = int(fy);
                wx[i] = float(fx - ix[i]);
                wy[i] = float(fy - iy[i]);
            }
            const std::ptrdiff_t lastOff = (srcEnd - src.pixels.data()) - std::ptrdiff_t(rowStride) - NC - 4;
            for (i = 0; i < count; ++i) {
                off[i] = std::ptrdiff_t(iy[i]) * std::ptrdiff_t(rowStride) + std::ptrdiff_t(ix[i]) * NC;
                // Interior (fx, fy ≥ 0) and the four-float reads of row y0 + 1 end inside the image.
                direct[i] = b.flags[i] == 2 && off[i] <= lastOff;
                allDirect &= direct[i] != 0;
            }
            const float* const base = src.pixels.data();
            const auto read = [&](int i) {
                return simd::bilinear4(base + off[i], rowStride, NC, wx[i], wy[i]);
            };
            // The last texel of the span with three output channels: three floats only.
            const auto storeLast = [&](float* o, simd::F4 r) {
                float t4[4];
                simd::store4(t4, r);
                for (int c = 0; c < NC; ++c) o[c] = t4[c];
                if (addAlpha) o[3] = 1.0f;
            };
            if (allDirect) {
                const int n4 = outNc == 4 ? count : count - 1;
                int i = 0;
                for (; i < n4; ++i, out += outNc) {
                    simd::store4(out, read(i));
                    if (addAlpha) out[3] = 1.0f;
                }
                if (i < count) storeLast(out, read(i));
                continue;
            }
            for (int i = 0; i < count; ++i, out += outNc) {
                if (direct[i]) {
                    if (outNc == 4 || i + 1 < count) {
                        simd::store4(out, read(i));
                        if (addAlpha) out[3] = 1.0f;
                    } else {
                        storeLast(out, read(i));
                    }
                    continue;
                }
                const std::uint8_t flag = b.flags[i];
                if (flag == 0 || flag == kOffMap) {
                    for (int c = 0; c < outNc; ++c) out[c] = 0.0f;
                    empty += flag == 0;
                    continue;
                }
                sampleBilinear(src, srcProj, Vec2(b.px[i], b.py[i]), v);
                for (int c = 0; c < nc; ++c) out[c] = v[c];
                if (addAlpha) out[3] = 1.0f;
            }
            continue;
        }
        // A direct read's lanes into out: four floats, or NC where the fourth would pass the span.
        const auto putLanes = [&](float* o, simd::F4 r, bool four) {
            if (four) simd::store4(o, r);
            else {
                float t4[4];
                simd::store4(t4, r);
                for (int c = 0; c < NC; ++c) o[c] = t4[c];
            }
            if (addAlpha) o[3] = 1.0f;
        };
        for (int i = 0; i < count; ++i, out += outNc) {
            const std::uint8_t flag = b.flags[i];
            // Four lanes may be stored when out has four channels or is not the span's last
            // texel (its fourth lane lands on the next texel, written right after).
            const bool store4 = outNc == 4 || i + 1 < count;
            if (flag == 2 && (NC == 3 || NC == 4) && F != Filter::Bicubic) {
                const double fx = b.px[i] - 0.5, fy = b.py[i] - 0.5;
                const int x0 = int(fx), y0 = int(fy);  // fx, fy ≥ 0 for interior positions
                const float* v00 = src.pixels.data() + size_t(y0) * rowStride + size_t(x0) * NC;
                simd::F4 r;
                if (F == Filter::Nearest) {
                    const float* t = v00 + (fx - x0 >= 0.5 ? NC : 0) + (fy - y0 >= 0.5 ? rowStride : 0);
                    if (t + 4 > srcEnd) goto slow;
                    r = simd::load4(t);
                } else {
                    if (v00 + rowStride + NC + 4 > srcEnd) goto slow;
                    r = simd::bilinear4(v00, rowStride, NC, float(fx - x0), float(fy - y0));
                }
                putLanes(out, r, store4);
                continue;
            }
            if constexpr ((NC == 3 || NC == 4) && F == Filter::Bicubic) {
                simd::F4 r;
                bool cl = false;
                if (flag != 0 && flag != kOffMap && bicubicDirect<NC>(src, srcProj, oneChart, whole, full, b.px[i], b.py[i], r, cl)) {
                    clamped += cl;
                    putLanes(out, r, store4);
                    continue;
                }
            }
        slow:
            if (flag == 0 || flag == kOffMap) {
                for (int c = 0; c < outNc; ++c) out[c] = 0.0f;
                empty += flag == 0;
                continue;
            }
            const Vec2 p(b.px[i], b.py[i]);
            if (F == Filter::Bilinear) {
                if (flag == 2) bilinearInterior(src, p.x, p.y, v);
                else sampleBilinear(src, srcProj, p, v);
            } else if (F == Filter::Nearest) {
                sampleNearest(src, srcProj, p, v);
            } else {
                clamped += sampleBicubic(src, srcProj, p, v);
            }
            for (int c = 0; c < nc; ++c) out[c] = v[c];
            if (addAlpha) out[3] = 1.0f;
        }
    }
}

template <Filter F>
void fastPointTileAnyNc(Image& dst, const Image& src, const Projection& srcProj, const Projection& dstProj, const Mat3* R,
                        bool addAlpha, int tx0, int tx1, int ty0, int ty1, size_t& clamped, size_t& empty) {
    switch (src.channels) {
    case 3: return fastPointTile<3, F>(dst, src, srcProj, dstProj, R, addAlpha, tx0, tx1, ty0, ty1, clamped, empty);
    case 4: return fastPointTile<4, F>(dst, src, srcProj, dstProj, R, addAlpha, tx0, tx1, ty0, ty1, clamped, empty);
    default: return fastPointTile<0, F>(dst, src, srcProj, dstProj, R, addAlpha, tx0, tx1, ty0, ty1, clamped, empty);
    }
}


// ---- The area filter (fastAreaTile, per tile of destination texels): footprint quads and
// traced polylines where they are fair stand-ins, else sub-samples, whose counts come from corner
// directions shared by neighbours (areaCounts where a texel is cut by the map's edge or a seam),
// integrated in runs of texels with equal counts in one batch of positions.
struct AreaContext {
    const Image& src;
    const Projection& srcProj;
    const Projection& dstProj;
    const Mat3& R;
    bool identity;
    int maxSub;
    bool addAlpha;
    // The exact box integral over footprint quads (area_quad.h): the source's texel solid
    // angles, and the width by which its x wraps (a latlong's; 0 for the others).
    const area::SourceOmega& omega;
    double wrapW;
    bool oneChart;  // the source is one chart (not a cube): every position's chart is `whole`
    Chart whole;
    // The source's texel sizes (sourceTexelSize) where they are tabulated: a latlong's per row
    // in closed form (latlongLongerSides), the other layouts' per texel of one chart's cell
    // (longerSidesTable: a cube's one face).
    const std::vector<double>* rowSides;
    const LongerSides* cellSides;
    std::optional<Vec2> lookup(const Vec3& d) const { return inSource(identity ? d : R * d); }
    // The source position of a direction already in the source's frame. A position outside the
    // source image has no data (a mirror ball partly out of the photo): never read the clamped
    // border instead.
    std::optional<Vec2> inSource(const Vec3& s) const {
        const auto p = srcProj.dirToPixel(s);
        if (!p || !(p->x >= 0 && p->y >= 0 && p->x <= src.width && p->y <= src.height)) return std::nullopt;
        return p;
    }
};

// The source texel's longer angular side (texelLongerSide), tabulated where it can be.
inline double sourceTexelSize(const AreaContext& a, int x, int y) {
    if (a.rowSides) {
        const glm::ivec2 t = inwardTexel(a.srcProj, x, y);
        if (t.y >= 0 && t.y < int(a.rowSides->size())) return (*a.rowSides)[size_t(t.y)];
    }
    if (a.cellSides && x >= 0 && y >= 0) return a.cellSides->at(x, y);
    return texelLongerSide(a.srcProj, x, y);
}

// Sub-samples per destination axis from the destination texel's angular extent e and the source
// texel's longer side: the footprint's extent along that axis in source texels.
inline void countsFromExtents(const Vec2& e, double srcTexel, int maxSub, int& nx, int& ny) {
    nx = srcTexel > 0 ? std::clamp(int(std::ceil(e.x / srcTexel - 1e-6)), 1, maxSub) : maxSub;
    ny = srcTexel > 0 ? std::clamp(int(std::ceil(e.y / srcTexel - 1e-6)), 1, maxSub) : maxSub;
}

inline bool sameChart(const Chart& a, const Chart& b) { return a.x0 == b.x0 && a.y0 == b.y0 && a.x1 == b.x1 && a.y1 == b.y1; }

// The footprint's extent in source pixels along the destination's x and y axes, from its four
// corners' source positions (00, 10, 01, 11): the longer of the two edges along each axis. False
// when the corners lie in different charts (a cube's faces: pixel distances mean nothing there).
// A latlong's seam is crossed the short way round.
inline bool pixelExtents(const Projection& srcProj, const double px[4], const double py[4], const Chart ch[4], double& ex,
                         double& ey) {
    for (int k = 1; k < 4; ++k)
        if (!sameChart(ch[k], ch[0])) return false;
    const double wrap = srcProj.layout() == Layout::LatLong ? double(srcProj.width()) : 0.0;
    const auto dist = [&](int a, int b) {
        double dx = std::abs(px[a] - px[b]);
        if (wrap > 0 && dx > 0.5 * wrap) dx = wrap - dx;
        const double dy = py[a] - py[b];
        return std::sqrt(dx * dx + dy * dy);
    };
    ex = std::max(dist(0, 1), dist(2, 3));
    ey = std::max(dist(0, 2), dist(1, 3));
    return std::isfinite(ex) && std::isfinite(ey);
}

// Raises the counts to at least the footprint's extent in source pixels along each axis (its
// corners mapped into the source): every source texel under the footprint then gets about one
// sub-sample per pixel, so that its bilinear or bicubic weights sum to about one. The angular
// rule alone measures the source by its texel's longer side and undercounts where a latlong's
// texels near a pole are 1/sin(colatitude) times narrower in longitude than they are tall.
inline void raiseToPixelCounts(double ex, double ey, int maxSub, int& nx, int& ny) {
    nx = std::max(nx, std::clamp(int(std::ceil(ex - 1e-6)), 1, maxSub));
    ny = std::max(ny, std::clamp(int(std::ceil(ey - 1e-6)), 1, maxSub));
}

// A footprint whose corners lie in different charts of the source (across a cube's edge): its
// angular extent e over the source texel's shorter side stands for its extent in source pixels.
inline void raiseAcrossCharts(const Vec2& e, const Projection& srcProj, int sx, int sy, int maxSub, int& nx, int& ny) {
    const glm::ivec2 t = inwardTexel(srcProj, sx, sy);
    const Vec2 s = texelAngularExtent(srcProj, t.x, t.y, 1);
    const double shorter = std::min(s.x, s.y);
    if (shorter > 0) raiseToPixelCounts(e.x / shorter, e.y / shorter, maxSub, nx, ny);
}

// At most kMaxAreaSamplesPerTexel in all (the sphere map's outermost ring, where a texel
// stretched diagonally asks for maxSub² otherwise).
inline void capCounts(int& nx, int& ny) {
    if (nx * ny > kMaxAreaSamplesPerTexel) {
        const double scale = std::sqrt(double(kMaxAreaSamplesPerTexel) / (nx * ny));
        nx = std::max(1, int(nx * scale));
        ny = std::max(1, int(ny * scale));
    }
}

// Sub-samples per destination axis = the footprint's extent along that axis in source texels (1
// where the destination is finer than the source; more along the long side of stretched texels
// such as the sphere map's rim).
void areaCounts(const AreaContext& a, int x, int y, int& nx, int& ny) {
    nx = ny = 1;
    const Projection& dstProj = a.dstProj;
    const Vec2 centre(x + 0.5, y + 0.5);
    if (const auto p = a.lookup(dstProj.pixelToDirExtended(centre))) {
        // The source's resolution there: its texel's longer angular side (a latlong near a pole
        // is finer in longitude than it holds information for).
        const int sx = std::clamp(int(p->x), 0, a.src.width - 1), sy = std::clamp(int(p->y), 0, a.src.height - 1);
        const double srcTexel = sourceTexelSize(a, sx, sy);
        Vec2 e = texelAngularExtent(dstProj, x, y, 1);
        // Stretched (sides differ by more than 2:1) or cut by the map's edge: look inside the
        // texel too.
        if (e.x > 2 * e.y || e.y > 2 * e.x || !dstProj.texelValid(x, y)) e = texelAngularExtent(dstProj, x, y, 4);
        countsFromExtents(e, srcTexel, a.maxSub, nx, ny);
        // The corners in the source, where all four are on both maps.
        double px[4], py[4];
        Chart ch[4];
        bool all = true, on[4];
        for (int k = 0; k < 4; ++k) {
            const auto d = dstProj.pixelToDir(Vec2(x + (k & 1), y + (k >> 1)));
            const auto q = d ? a.lookup(*d) : std::nullopt;
            on[k] = q.has_value();
            all &= on[k];
            if (!q) continue;
            px[k] = q->x;
            py[k] = q->y;
            ch[k] = a.srcProj.chartAt(*q);
        }
        double ex, ey;
        if (all) {
            if (pixelExtents(a.srcProj, px, py, ch, ex, ey)) raiseToPixelCounts(ex, ey, a.maxSub, nx, ny);
            else raiseAcrossCharts(e, a.srcProj, sx, sy, a.maxSub, nx, ny);
        } else {
            // Cut by the map's edge (a disc's rim): twice the farthest corner on the map from the
            // centre, in source pixels of the centre's chart, stands for the extent (the angular
            // rule measures a sphere map source by its rim texels' long radial side and would
            // undersample the footprint).
            const Chart cc = a.srcProj.chartAt(*p);
            double far = 0;
            for (int k = 0; k < 4; ++k)
                if (on[k] && sameChart(ch[k], cc)) far = std::max(far, std::hypot(px[k] - p->x, py[k] - p->y));
            if (far > 0 && std::isfinite(far)) raiseToPixelCounts(2 * far, 2 * far, a.maxSub, nx, ny);
        }
    }
    if (!dstProj.texelValid(x, y)) {
        // A texel whose centre is off the map may still overlap it (the disc's rim).
        nx = std::max(nx, 4);
        ny = std::max(ny, 4);
    }
    capCounts(nx, ny);
}

// ---- The footprint quad (area_quad.h): where the destination texel covers at least 3 source
// texels and the map is close to linear across it, the box integral over the quad of its corners'
// source positions replaces the sub-samples: exact for the source's texels as constant squares,
// its cost set by the quad's perimeter, and the quads of neighbouring texels tile the source.
constexpr double kQuadMaxExtent = 1024;  // source pixels: longer sides go to the sub-samples
// A side of a footprint is straight when the source position of its midpoint is within
// sideTolerance of its chord's midpoint: 0.1 source pixels, or 2 % of the chord where that is
// more. A quad's four sides must be, and a traced side (polyTexel) is halved until its pieces
// are; the test depends on the side alone, so the texels on either side of it agree on its shape
// (a straight side's bow moves flux between them, never loses it). A tighter tolerance traces
// many more texels, at a real cost in time, for no gain in accuracy.
constexpr double kPolyTolPx = 0.1, kPolyTolRel = 0.02;
inline double sideTolerance2(double chord2) { return std::max(kPolyTolPx * kPolyTolPx, kPolyTolRel * kPolyTolRel * chord2); }
constexpr int kQuadBlock = 16;           // texels per side of the blocks that share a table (a tile has 16)
// The area filter maps every point (corners, centres, sides' midpoints, sub-samples) with the
// exact dirsToPixels, not the point filters' dirsToPixelsWithin: the latlong's float kernel could
// tip a texel near one of the method choices (quad or sub-samples, the counts) one way or the
// other with the last bits of a position, and the exact kernels cost no more here.

// The quad of a texel's corners (positions and charts in the grid's order 00, 10, 01, 11) and
// centre, as quadIntegral takes it (00, 10, 11, 01, a latlong's seam unwrapped near corner 00):
// its signed area when it is a fair stand-in for the footprint (area::fairQuadArea), else 0.
inline double footprintQuad(const AreaContext& a, const double px[4], const double py[4], const Chart ch[4], double cx,
                            double cy, const Chart& cc, double qx[4], double qy[4], area::QuadVerdict* verdict = nullptr) {
    if (verdict) *verdict = area::QuadVerdict::Small;
    for (int k = 0; k < 4; ++k)
        if (!sameChart(ch[k], cc)) return 0;
    qx[0] = px[0], qx[1] = px[1], qx[2] = px[3], qx[3] = px[2];
    qy[0] = py[0], qy[1] = py[1], qy[2] = py[3], qy[3] = py[2];
    double maxExtent = std::min(kQuadMaxExtent, double(std::min(cc.x1 - cc.x0, cc.y1 - cc.y0)));
    if (a.wrapW > 0) {
        // Corners unwrapped one after the other round the texel: a texel holding a latlong's
        // pole winds once round it and comes back a whole width away (the polyline's case).
        double x = qx[0];
        for (int k = 1; k <= 4; ++k) x = area::unwrapNear(qx[k & 3], x, a.wrapW);
        if (std::abs(x - qx[0]) > 0.5 * a.wrapW) {
            if (verdict) *verdict = area::QuadVerdict::Bent;
            return 0;
        }
        for (int k = 1; k < 4; ++k) qx[k] = area::unwrapNear(qx[k], qx[0], a.wrapW);
        cx = area::unwrapNear(cx, qx[0], a.wrapW);
        maxExtent = std::min(maxExtent, 0.25 * a.wrapW);
    }
    return area::fairQuadArea(qx, qy, cx, cy, maxExtent, verdict);
}

// Whether the quad's sides (corners 00, 10, 11, 01 as footprintQuad leaves them) are straight:
// mx, my the source positions of the sides' midpoints (00→10, 10→11, 11→01, 01→00). A side that
// bends is traced instead (polyTexel), and so must be by the texel on its other side: the test
// is the tracer's own, on the same points, so both texels see the same side.
inline bool sidesStraight(const AreaContext& a, const double qx[4], const double qy[4], const double mx[4], const double my[4]) {
    for (int k = 0; k < 4; ++k) {
        const int j = (k + 1) & 3;
        const double cx = 0.5 * (qx[k] + qx[j]), cy = 0.5 * (qy[k] + qy[j]);
        const double dx = (a.wrapW > 0 ? area::unwrapNear(mx[k], cx, a.wrapW) : mx[k]) - cx, dy = my[k] - cy;
        const double chord2 = (qx[j] - qx[k]) * (qx[j] - qx[k]) + (qy[j] - qy[k]) * (qy[j] - qy[k]);
        if (!(dx * dx + dy * dy <= sideTolerance2(chord2))) return false;
    }
    return true;
}

// The footprint's mean from its quad's integrals acc (quadIntegral's, over table t): false when
// its solid angle is not positive (no source texel with data under it).
inline bool quadMean(const AreaContext& a, const area::QuadTable& t, const double* acc, double areaSign, float* out) {
    const int nc = a.src.channels;
    const double om = acc[nc] * areaSign;
    if (!(om > 0)) return false;
    for (int c = 0; c < nc; ++c) out[c] = std::clamp(float(acc[c] * areaSign / om), t.lo[c], t.hi[c]);
    if (a.addAlpha) out[3] = 1.0f;
    return true;
}

// A window of source pixels over the quads with x from lo to hi and y from bo to to.
inline void quadWindow(const AreaContext& a, double lo, double hi, double bo, double to, int& x0, int& x1, int& y0, int& y1) {
    x0 = int(std::floor(lo));
    x1 = std::max(x0 + 1, int(std::ceil(hi)));
    if (a.wrapW <= 0) {
        x0 = std::clamp(x0, 0, a.src.width - 1);
        x1 = std::clamp(x1, x0 + 1, a.src.width);
    }
    y0 = std::clamp(int(std::floor(bo)), 0, a.src.height - 1);
    y1 = std::clamp(int(std::ceil(to)), y0 + 1, a.src.height);
}

// One quad's integrals (corners 00, 10, 11, 01) into acc, over a table t of its own window.
inline void integrateQuad(const AreaContext& a, area::QuadTable& t, const double qx[4], const double qy[4], double* acc) {
    int x0, x1, y0, y1;
    quadWindow(a, std::min({qx[0], qx[1], qx[2], qx[3]}), std::max({qx[0], qx[1], qx[2], qx[3]}),
               std::min({qy[0], qy[1], qy[2], qy[3]}), std::max({qy[0], qy[1], qy[2], qy[3]}), x0, x1, y0, y1);
    area::buildTable(t, a.src, a.omega, x0, x1, y0, y1, a.wrapW > 0);
    area::quadIntegral(t, qx, qy, acc);
}

// ---- Bent footprints as polylines. Where the quad of a texel's corners is large enough but not
// a fair stand-in (the map bends across it, or the texel holds a latlong's pole and its corners
// wind round it), its sides are traced through the map instead: each side split in halves until
// the source position of a half's midpoint is within sideTolerance of its chord's midpoint, and the
// source integrated over the closed polyline as over a quad (Green's theorem, area_quad.h). A
// side's points depend only on its two ends (the split is symmetric), so the two texels on either
// side of it trace the same polyline, and a lone texel's flux is handed out once. A texel that
// winds round a latlong's pole is closed along the pole's row edge: from its last point, which is
// its first moved by a whole width, straight to the pole, along it (no term: dy = 0) and back.
constexpr int kPolyMaxDepth = 10;     // halvings per side (1024 pieces)
constexpr int kPolyMaxPoints = 2048;  // the whole polyline's

struct PolyScratch {
    std::vector<double> x, y, tx, ty;
    std::vector<Vec3> dirs;  // facesTexel's polyline
    area::QuadTable table;
};

// The direction of destination position q on the side of a texel in chart dstChart (a cube
// face's side read in its own face), in the source's frame.
inline std::optional<Vec3> sourceDir(const AreaContext& a, const Vec2& q, const Chart& dstChart) {
    auto d = a.dstProj.pixelToDir(q);
    if (d && area::isCubeLayout(a.dstProj.layout())) d = pixelToDirExtendedInChart(a.dstProj, q, dstChart);
    if (!d) return std::nullopt;
    return a.identity ? *d : a.R * *d;
}

// The source position of destination position q on the side of a texel in chart dstChart (a
// cube face's side is read in its own face, not the next one's), a latlong's x unwrapped near
// nearX (not when nearX is NaN).
inline std::optional<Vec2> polyPoint(const AreaContext& a, const Vec2& q, const Chart& dstChart, double nearX) {
    const auto d = sourceDir(a, q, dstChart);
    auto p = d ? a.inSource(*d) : std::nullopt;
    if (p && a.wrapW > 0 && !std::isnan(nearX)) p->x = area::unwrapNear(p->x, nearX, a.wrapW);
    return p;
}

// A closed polygon's twice signed area (the shoelace formula) and its bounding box.
struct PolygonBox {
    double area2 = 0, lo = 1e300, hi = -1e300, bo = 1e300, to = -1e300;
};
inline PolygonBox polygonBox(const std::vector<double>& x, const std::vector<double>& y) {
    PolygonBox g;
    for (size_t k = 0, m = x.size(); k < m; ++k) {
        const size_t j = (k + 1) % m;
        g.area2 += x[k] * y[j] - x[j] * y[k];
        g.lo = std::min(g.lo, x[k]), g.hi = std::max(g.hi, x[k]);
        g.bo = std::min(g.bo, y[k]), g.to = std::max(g.to, y[k]);
    }
    return g;
}
// The source's integrals round the closed polygon (x, y) over table t (quadIntegral's, on
// more sides), added to acc.
inline void polygonIntegral(const area::QuadTable& t, const std::vector<double>& x, const std::vector<double>& y, double* acc) {
    for (size_t k = 0, m = x.size(); k < m; ++k) area::edgeIntegral(t, x[k], y[k], x[(k + 1) % m], y[(k + 1) % m], acc);
}

// Appends side A → B's points (A included, B not) to s; false when a point is off the maps, in
// another chart, or the polyline grows past kPolyMaxPoints.
bool traceSide(const AreaContext& a, const Vec2& A, const Vec2& pA, const Vec2& B, const Vec2& pB, const Chart& dstChart,
               const Chart& chart, int depth, PolyScratch& s) {
    const Vec2 M = 0.5 * (A + B), chordMid = 0.5 * (pA + pB);
    const auto pM = polyPoint(a, M, dstChart, chordMid.x);
    if (!pM || (!a.oneChart && !sameChart(a.srcProj.chartAt(*pM), chart))) return false;
    const Vec2 dev = *pM - chordMid, chord = pB - pA;
    if (depth < kPolyMaxDepth && !(dev.x * dev.x + dev.y * dev.y <= sideTolerance2(chord.x * chord.x + chord.y * chord.y))) {
        return traceSide(a, A, pA, M, *pM, dstChart, chart, depth + 1, s) &&
               traceSide(a, M, *pM, B, pB, dstChart, chart, depth + 1, s);
    }
    // Straight: A → B, as a quad's side that passes the test is.
    if (int(s.x.size()) + 1 > kPolyMaxPoints) return false;
    s.x.push_back(pA.x);
    s.y.push_back(pA.y);
    return true;
}

// Whether a texel whose quad got `verdict`, its centre at source row position cy, is traced: a
// bent one, and a thin one (under 1 source pixel across) within kPolyPoleRows of a latlong's pole.
// Elsewhere a thin footprint keeps the interpolated sub-samples (the box over constant texels is
// first-order across a thin slice, as in a sphere map's outermost rings). Near the pole the
// sub-samples are what fails: its rows' solid angles differ 3:1 and the reconstruction reads
// across it. Four rows cover the texels that need it; more change nothing.
constexpr double kPolyPoleRows = 4;
inline bool polyCandidate(const AreaContext& a, area::QuadVerdict verdict, double cy) {
    if (verdict == area::QuadVerdict::Bent) return true;
    return verdict == area::QuadVerdict::Thin && a.wrapW > 0 && (cy < kPolyPoleRows || cy > a.src.height - kPolyPoleRows);
}

// Texel (x, y) over its traced footprint: true when written. The caller has chosen it
// (polyCandidate, or a quad with a side that is not straight: sidesStraight).
bool polyTexel(const AreaContext& a, int x, int y, PolyScratch& s, float* out) {
    if (!a.dstProj.texelValid(x, y)) return false;
    const Vec2 corner[4] = {Vec2(x, y), Vec2(x + 1, y), Vec2(x + 1, y + 1), Vec2(x, y + 1)};  // round the texel
    const Chart dstChart = a.dstProj.chartAt(Vec2(x + 0.5, y + 0.5));
    Vec2 p[5];
    for (int k = 0; k < 4; ++k) {
        const auto q = polyPoint(a, corner[k], dstChart, k == 0 ? std::nan("") : p[k - 1].x);
        if (!q) return false;
        p[k] = *q;
    }
    p[4] = p[0];
    if (a.wrapW > 0) p[4].x = area::unwrapNear(p[0].x, p[3].x, a.wrapW);
    const Chart chart = a.oneChart ? a.whole : a.srcProj.chartAt(p[0]);
    if (!a.oneChart)
        for (int k = 1; k < 4; ++k)
            if (!sameChart(a.srcProj.chartAt(p[k]), chart)) return false;
    s.x.clear();
    s.y.clear();
    for (int k = 0; k < 4; ++k)
        if (!traceSide(a, corner[k], p[k], corner[(k + 1) & 3], k == 3 ? p[4] : p[k + 1], dstChart, chart, 0, s))
            return false;
    // Winding round a pole: closed along the pole's row edge (0 or the height, whichever the
    // polyline is nearer).
    const double turn = p[4].x - p[0].x;
    const int n = int(s.x.size());
    if (std::abs(turn) > 0.5 * a.wrapW && a.wrapW > 0) {
        double meanY = 0;
        for (int k = 0; k < n; ++k) meanY += s.y[size_t(k)];
        const double pole = meanY / n < 0.5 * a.src.height ? 0.0 : double(a.src.height);
        s.x.push_back(p[4].x);
        s.y.push_back(p[4].y);
        s.x.push_back(p[4].x);
        s.y.push_back(pole);
        s.x.push_back(p[0].x);
        s.y.push_back(pole);
    } else if (turn != 0) {
        return false;
    }
    const PolygonBox g = polygonBox(s.x, s.y);
    // At least one source pixel of area (a degenerate or folded trace has about none).
    if (!(std::abs(g.area2) >= 2.0)) return false;
    int x0, x1, y0, y1;
    quadWindow(a, g.lo, g.hi, g.bo, g.to, x0, x1, y0, y1);
    if (double(x1 - x0) * (y1 - y0) > 64.0 * std::abs(g.area2) + 65536.0) return false;  // a runaway trace
    area::buildTable(s.table, a.src, a.omega, x0, x1, y0, y1, a.wrapW > 0);
    double acc[kMaxChannels + 1] = {0, 0, 0, 0, 0};
    polygonIntegral(s.table, s.x, s.y, acc);
    return quadMean(a, s.table, acc, g.area2 > 0 ? 1.0 : -1.0, out);
}

// ---- Footprints across a cube's edges. A texel whose corners lie on different faces of a cube
// source is cut by the faces: its outline is carried into the plane of each face it reaches
// (dirToPixelInChart, past the face's square), clipped there to the square and integrated in
// that face's table; the pieces add up to the footprint. A face maps great circles to straight
// lines, so a side straight in one face's plane is straight in the next one's, and a quad in one
// face beside it shares the side: a lone texel's flux is handed out once here too.

// The polygon (x, y) clipped to the box [x0, x1] × [y0, y1] (Sutherland–Hodgman), in place.
void clipToBox(std::vector<double>& x, std::vector<double>& y, const double box[4], std::vector<double>& tx,
               std::vector<double>& ty) {
    for (int side = 0; side < 4 && !x.empty(); ++side) {
        const bool alongX = side < 2;  // the side x = box[side] (0, 1) or y = box[side] (2, 3)
        const double at = box[side], keep = side % 2 == 0 ? 1.0 : -1.0;
        const auto in = [&](size_t k) { return keep * ((alongX ? x[k] : y[k]) - at) >= 0; };
        tx.clear();
        ty.clear();
        for (size_t k = 0, n = x.size(); k < n; ++k) {
            const size_t j = (k + 1) % n;
            if (in(k)) tx.push_back(x[k]), ty.push_back(y[k]);
            if (in(k) != in(j)) {
                const double t = ((alongX ? x[k] : y[k]) - at) / ((alongX ? x[k] - x[j] : y[k] - y[j]));
                tx.push_back(alongX ? at : x[k] + t * (x[j] - x[k]));
                ty.push_back(alongX ? y[k] + t * (y[j] - y[k]) : at);
            }
        }
        x.swap(tx);
        y.swap(ty);
    }
    // The crossings are interpolated: keep their rounding inside the box.
    for (size_t k = 0; k < x.size(); ++k) x[k] = std::clamp(x[k], box[0], box[1]), y[k] = std::clamp(y[k], box[2], box[3]);
}

// Appends the directions of side A → B (A included, B not), halved until each piece is straight
// in the plane of chart `ref` as traceSide's are in the source (sideTolerance2): false when a
// point is off the maps or out of that plane, or past kPolyMaxPoints.
// pA, pB: dA, dB in that plane.
bool traceSideInPlane(const AreaContext& a, const Vec2& A, const Vec3& dA, const Vec2& pA, const Vec2& B, const Vec3& dB,
                      const Vec2& pB, const Chart& dstChart, const Chart& ref, int depth, std::vector<Vec3>& out) {
    const Vec2 M = 0.5 * (A + B);
    const auto dM = sourceDir(a, M, dstChart);
    const auto pM = dM ? dirToPixelInChart(a.srcProj, *dM, ref) : std::nullopt;
    if (!pM) return false;
    const Vec2 dev = *pM - 0.5 * (pA + pB), chord = pB - pA;
    if (depth < kPolyMaxDepth && !(dev.x * dev.x + dev.y * dev.y <= sideTolerance2(chord.x * chord.x + chord.y * chord.y)))
        return traceSideInPlane(a, A, dA, pA, M, *dM, *pM, dstChart, ref, depth + 1, out) &&
               traceSideInPlane(a, M, *dM, *pM, B, dB, pB, dstChart, ref, depth + 1, out);
    if (int(out.size()) + 1 > kPolyMaxPoints) return false;
    out.push_back(dA);
    return true;
}

// Texel (x, y) over its footprint across a cube source's faces: true when written. Its sides are
// traced in the plane of its centre's face; the polyline is carried into the plane of every face
// it reaches, clipped to the face's square and integrated in that face's table. False where a
// point is off the maps or the footprint is under 3 source texels or under 1 across
// (fairQuadArea's Small and Thin, in the centre's face): the sub-samples take it.
bool facesTexel(const AreaContext& a, int x, int y, PolyScratch& s, float* out) {
    const Chart dstChart = a.dstProj.chartAt(Vec2(x + 0.5, y + 0.5));
    const Vec2 corner[4] = {Vec2(x, y), Vec2(x + 1, y), Vec2(x + 1, y + 1), Vec2(x, y + 1)};  // round the texel
    Vec3 d[4];
    for (int k = 0; k < 4; ++k) {
        const auto v = sourceDir(a, corner[k], dstChart);
        if (!v) return false;
        d[k] = *v;
    }
    const auto dc = sourceDir(a, Vec2(x + 0.5, y + 0.5), dstChart);
    const auto pc = dc ? a.srcProj.dirToPixel(*dc) : std::nullopt;
    if (!pc) return false;
    const Chart ref = a.srcProj.chartAt(*pc);
    Vec2 p[4];
    double qx[4], qy[4];
    for (int k = 0; k < 4; ++k) {
        const auto v = dirToPixelInChart(a.srcProj, d[k], ref);
        if (!v) return false;
        p[k] = *v;
        qx[k] = v->x, qy[k] = v->y;
    }
    area::QuadVerdict verdict;
    area::fairQuadArea(qx, qy, pc->x, pc->y, std::min(kQuadMaxExtent, double(ref.x1 - ref.x0)), &verdict);
    if (verdict == area::QuadVerdict::Small || verdict == area::QuadVerdict::Thin) return false;
    std::vector<Vec3>& line = s.dirs;
    line.clear();
    for (int k = 0; k < 4; ++k) {
        const int j = (k + 1) & 3;
        if (!traceSideInPlane(a, corner[k], d[k], p[k], corner[j], d[j], p[j], dstChart, ref, 0, line)) return false;
    }
    const int nc = a.src.channels;
    double acc[kMaxChannels + 1] = {0, 0, 0, 0, 0};
    float lo[kMaxChannels], hi[kMaxChannels];
    std::fill_n(lo, kMaxChannels, 3.4e38f);
    std::fill_n(hi, kMaxChannels, -3.4e38f);
    // Every face whose plane the whole polyline reaches (round a cube's corner a footprint may
    // cut a face that holds none of its corners; one that some point does not reach is 90° away
    // from it, and the footprint is not on that face's square).
    for (const Vec3& axis : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)}) {
        const Chart ch = a.srcProj.chartAt(*a.srcProj.dirToPixel(axis));
        s.x.clear();
        s.y.clear();
        for (const Vec3& v : line) {
            const auto p = dirToPixelInChart(a.srcProj, v, ch);
            if (!p) break;
            s.x.push_back(p->x);
            s.y.push_back(p->y);
        }
        if (s.x.size() < line.size()) continue;
        const double box[4] = {double(ch.x0), double(ch.x1), double(ch.y0), double(ch.y1)};
        clipToBox(s.x, s.y, box, s.tx, s.ty);
        if (s.x.size() < 3) continue;
        const PolygonBox g = polygonBox(s.x, s.y);
        int x0, x1, y0, y1;
        quadWindow(a, g.lo, g.hi, g.bo, g.to, x0, x1, y0, y1);
        x0 = std::max(x0, ch.x0), x1 = std::min(x1, ch.x1), y0 = std::max(y0, ch.y0), y1 = std::min(y1, ch.y1);
        if (!(g.area2 != 0) || x1 <= x0 || y1 <= y0) continue;  // a piece of no area on the square's side
        area::buildTable(s.table, a.src, a.omega, x0, x1, y0, y1, false);
        double part[kMaxChannels + 1] = {0, 0, 0, 0, 0};
        polygonIntegral(s.table, s.x, s.y, part);
        const double sign = g.area2 > 0 ? 1.0 : -1.0;
        for (int c = 0; c <= nc; ++c) acc[c] += sign * part[c];
        for (int c = 0; c < nc; ++c) lo[c] = std::min(lo[c], s.table.lo[c]), hi[c] = std::max(hi[c], s.table.hi[c]);
    }
    const double om = acc[nc];
    if (!(om > 0)) return false;
    for (int c = 0; c < nc; ++c) out[c] = std::clamp(float(acc[c] / om), lo[c], hi[c]);
    if (a.addAlpha) out[3] = 1.0f;
    return true;
}

constexpr int kAreaBatch = kMaxAreaSamplesPerTexel;  // sub-samples mapped in one batch: every texel's fit

// How fastAreaTile integrates a texel: by sub-samples (None), over its corners' quad with the
// block's shared table (Quad, its signed area positive or negative) or a table of its own
// (OwnQuad: its corners unwrapped apart across the tile frame's cut), or along a traced
// polyline (Poly), or across a cube source's faces (Faces). A quad, polyline or faces' integral
// that fails falls back to None; a texel whose polyline or faces were integrated is Done.
enum class Way : std::uint8_t { None, QuadPos, QuadNeg, OwnQuadPos, OwnQuadNeg, Poly, Faces, Done };
inline bool ownTable(Way w) { return w == Way::OwnQuadPos || w == Way::OwnQuadNeg; }
inline double areaSign(Way w) { return w == Way::QuadPos || w == Way::OwnQuadPos ? 1.0 : -1.0; }

struct AreaBuffers {
    double dx[kAreaBatch], dy[kAreaBatch], dz[kAreaBatch], px[kAreaBatch], py[kAreaBatch];
    double w[kAreaBatch];  // the sub-samples' solid-angle densities (a destination not equal-area)
    std::uint8_t valid[kAreaBatch], flags[kAreaBatch];
    // Corner directions of the tile's current row (top, bottom: count + 1 each) and the centres.
    double cx[kTile + 1][kTile + 1], cy[kTile + 1][kTile + 1], cz[kTile + 1][kTile + 1];
    std::uint8_t cv[kTile + 1][kTile + 1];
    // The corners' source positions, flags (dirsToPixels's) and charts, every row of the tile.
    double cpx[kTile + 1][kTile + 1], cpy[kTile + 1][kTile + 1];
    std::uint8_t cfl[kTile + 1][kTile + 1];
    Chart cch[kTile + 1][kTile + 1];
    // The centres' destination validity and source positions and flags, every row of the tile.
    double gpx[kTile][kTile], gpy[kTile][kTile];
    std::uint8_t gvl[kTile][kTile], gfl[kTile][kTile];
    // Texels integrated over their footprint quad (area_quad.h), their values, and the table.
    Way way[kTile][kTile];  // how each texel of the tile is integrated
    double qarea[kTile][kTile];
    float qval[kTile][kTile][kMaxChannels];
    double ux[kTile + 1][kTile + 1];  // the corners' x in the tile's frame (a latlong's seam unwrapped)
    // The sides' midpoints in the source: along the corner rows (r, i)–(r, i + 1), and down the
    // columns (r, i)–(r + 1, i); their destination validity and dirsToPixels flags.
    double hmx[kTile + 1][kTile], hmy[kTile + 1][kTile], vmx[kTile][kTile + 1], vmy[kTile][kTile + 1];
    std::uint8_t hmv[kTile + 1][kTile], hmf[kTile + 1][kTile], vmv[kTile][kTile + 1], vmf[kTile][kTile + 1];
    // The edges' integrals: along corner rows (r, i) → (r, i + 1) and columns (r, i) → (r + 1, i).
    double eh[kTile + 1][kTile][kMaxChannels + 1], ev[kTile][kTile + 1][kMaxChannels + 1];
    std::uint8_t ehDone[kTile + 1][kTile], evDone[kTile + 1][kTile + 1];
    area::QuadTable table, own;  // a block's, a lone quad's
    PolyScratch poly;            // a polyline's
    int nx[kTile], ny[kTile];
    // The 5 × (4·count + 1) lattice at quarter-texel steps over one tile row, for texels
    // stretched more than 2:1 (texelAngularExtent with grid 4).
    double lx[5][4 * kTile + 1], ly[5][4 * kTile + 1], lz[5][4 * kTile + 1];
    std::uint8_t lv[5][4 * kTile + 1];
    std::uint8_t stretched[kTile];
    double sxp[kAreaBatch], syp[kAreaBatch];  // sub-samples' destination positions (ownAxisPoints)
    double pex[kTile], pey[kTile];  // the footprint's extent in source pixels (0: not known, −1: across charts)
    double ex[kTile], ey[kTile];    // its angular extent along the destination's x and y
    int sx[kTile], sy[kTile];       // the source texel under the centre
    double stex[kTile];             // and that texel's size (sourceTexelSize)
};

// Sub-samples along the footprint's own axes. J (columns: the source-pixel steps of one
// destination texel along x and y, from its corners) takes the texel's square to a
// parallelogram of sides σ1 ≥ σ2 along its singular directions. The square is cut into m1
// slices across V1 (the direction J stretches most), one per source pixel along it, and each
// slice into m2 pieces, one per source pixel across: a point at each piece's middle, weighted by
// the piece's length. A footprint 40 px long and diagonal on the destination's grid then takes
// 40 points where the grid takes 29² = 841. Returns the count, or 0 where that is more than
// half the grid's gridCount (each of these points is mapped on its own, where the grid's rows go
// in one batch); the points (destination pixels) in px, py, their weights in w.
int ownAxisPoints(double x, double y, double a, double b, double c, double d, int maxSub, double* px, double* py,
                  double* w, int gridCount) {
    const double A = a * a + b * b + c * c + d * d, D = a * d - b * c;
    const double s1 = std::sqrt(0.5 * (A + std::sqrt(std::max(0.0, A * A - 4 * D * D))));
    if (!(s1 > 0)) return 0;
    const double s2 = std::abs(D) / s1;
    const double phi = 0.5 * std::atan2(2 * (a * b + c * d), (a * a + c * c) - (b * b + d * d));
    const double cs = std::cos(phi), sn = std::sin(phi), len = std::abs(cs) + std::abs(sn);
    int m1 = std::clamp(int(std::ceil(s1 * len - 1e-6)), 1, maxSub), m2 = std::clamp(int(std::ceil(s2 * len - 1e-6)), 1, maxSub);
    capCounts(m1, m2);
    if (2 * m1 * m2 > gridCount) return 0;
    const double cx = x + 0.5, cy = y + 0.5;
    int n = 0;
    for (int k = 0; k < m1; ++k) {
        const double t1 = len * ((k + 0.5) / m1 - 0.5);
        // The slice {c + t1 V1 + t2 V2} inside the square: |t1 cs − t2 sn| ≤ ½, |t1 sn + t2 cs| ≤ ½.
        double lo = -1e300, hi = 1e300;
        const auto clip = [&](double p, double q) {  // |p + q t2| ≤ ½
            if (std::abs(q) < 1e-12) {
                if (std::abs(p) > 0.5) hi = lo - 1;
                return;
            }
            double u = (-0.5 - p) / q, v = (0.5 - p) / q;
            if (u > v) std::swap(u, v);
            lo = std::max(lo, u), hi = std::min(hi, v);
        };
        clip(t1 * cs, -sn);
        clip(t1 * sn, cs);
        if (!(hi > lo)) continue;
        for (int q = 0; q < m2; ++q) {
            const double t2 = lo + (q + 0.5) * (hi - lo) / m2;
            px[n] = cx + t1 * cs - t2 * sn;
            py[n] = cy + t1 * sn + t2 * cs;
            w[n] = (hi - lo) / m2;
            ++n;
        }
    }
    return n;
}

inline double sq3(double ax, double ay, double az, double bx, double by, double bz) {
    return (ax - bx) * (ax - bx) + (ay - by) * (ay - by) + (az - bz) * (az - bz);
}
// texelAngularExtent's chord → angle, applied to the largest squared chord (it is monotonic).
inline double angleOfSquaredChord(double c2) { return chordToAngle(std::sqrt(c2)); }

// The tile fastAreaTile works on: its first texel, its texels per row and its rows.
struct Tile {
    int x0, y0, count, rows;
};

// The n directions in b.dx, b.dy, b.dz rotated into the source's frame and mapped to its pixels.
inline void toSource(const AreaContext& a, AreaBuffers& b, int n, double* px, double* py, std::uint8_t* flags) {
    if (!a.identity) {
        const Mat3& m = a.R;
        for (int i = 0; i < n; ++i) {
            const double x = b.dx[i], y = b.dy[i], z = b.dz[i];
            b.dx[i] = m[0][0] * x + m[1][0] * y + m[2][0] * z;
            b.dy[i] = m[0][1] * x + m[1][1] * y + m[2][1] * z;
            b.dz[i] = m[0][2] * x + m[1][2] * y + m[2][2] * z;
        }
    }
    a.srcProj.dirsToPixels(n, b.dx, b.dy, b.dz, px, py, flags);
}
// n destination positions (x0 + k·step, y) into the source: their validity on the destination in
// valid, their source positions and dirsToPixels flags.
inline void mapRow(const AreaContext& a, AreaBuffers& b, double x0, double step, double y, int n, double* px, double* py,
                   std::uint8_t* flags, std::uint8_t* valid) {
    a.dstProj.rowToDirs(x0, step, y, n, b.dx, b.dy, b.dz, valid);
    toSource(a, b, n, px, py, flags);
}

// The tile's corners (directions, source positions, charts, and x in one frame: a latlong's
// corners moved by whole widths near the first) and its texels' centres (source positions: the
// source's resolution there, the quads' bend).
void tileCorners(const AreaContext& a, AreaBuffers& b, const Tile& t) {
    for (int r = 0; r <= t.rows; ++r) {
        a.dstProj.rowToDirs(t.x0, 1.0, t.y0 + r, t.count + 1, b.cx[r], b.cy[r], b.cz[r], b.cv[r]);
        std::copy_n(b.cx[r], t.count + 1, b.dx);
        std::copy_n(b.cy[r], t.count + 1, b.dy);
        std::copy_n(b.cz[r], t.count + 1, b.dz);
        toSource(a, b, t.count + 1, b.cpx[r], b.cpy[r], b.cfl[r]);
        for (int i = 0; i <= t.count; ++i)
            if (b.cv[r][i] && b.cfl[r][i]) b.cch[r][i] = a.oneChart ? a.whole : a.srcProj.chartAt(Vec2(b.cpx[r][i], b.cpy[r][i]));
    }
    for (int r = 0; r < t.rows; ++r) mapRow(a, b, t.x0 + 0.5, 1.0, t.y0 + r + 0.5, t.count, b.gpx[r], b.gpy[r], b.gfl[r], b.gvl[r]);
    double ref = 0;
    bool haveRef = false;
    for (int r = 0; r <= t.rows; ++r)
        for (int i = 0; i <= t.count; ++i) {
            double x = b.cpx[r][i];
            if (a.wrapW > 0 && b.cv[r][i] && b.cfl[r][i]) {
                if (!haveRef) ref = x, haveRef = true;
                x = area::unwrapNear(x, ref, a.wrapW);
            }
            b.ux[r][i] = x;
        }
}

// Texel (r, i)'s corner quad (footprintQuad: qx, qy unwrapped; px its corners in the grid's order).
inline double texelQuad(const AreaContext& a, const AreaBuffers& b, int r, int i, double px[4], double qx[4], double qy[4],
                        area::QuadVerdict* verdict) {
    px[0] = b.ux[r][i], px[1] = b.ux[r][i + 1], px[2] = b.ux[r + 1][i], px[3] = b.ux[r + 1][i + 1];
    const double py[4] = {b.cpy[r][i], b.cpy[r][i + 1], b.cpy[r + 1][i], b.cpy[r + 1][i + 1]};
    const Chart ch[4] = {b.cch[r][i], b.cch[r][i + 1], b.cch[r + 1][i], b.cch[r + 1][i + 1]};
    const Vec2 c(b.gpx[r][i], b.gpy[r][i]);
    return footprintQuad(a, px, py, ch, c.x, c.y, a.oneChart ? a.whole : a.srcProj.chartAt(c), qx, qy, verdict);
}

// Each texel's way (b.way): its corners' quad where that is a fair stand-in and its sides are
// straight, else a traced polyline or the faces' pieces where those apply, else sub-samples.
// The sides' midpoints are mapped only for the rows that hold a quad: a tile of footprints under
// 3 source texels (most of a sphere map 2048² from a latlong 4096) needs none.
void chooseWays(const AreaContext& a, AreaBuffers& b, const Tile& t) {
    bool midRow[kTile + 1] = {};
    for (int r = 0; r < t.rows; ++r)
        for (int i = 0; i < t.count; ++i) {
            b.way[r][i] = Way::None;
            b.qarea[r][i] = 0;
            if (!(b.gvl[r][i] && b.gfl[r][i] && b.cv[r][i] && b.cv[r][i + 1] && b.cv[r + 1][i] && b.cv[r + 1][i + 1] &&
                  b.cfl[r][i] && b.cfl[r][i + 1] && b.cfl[r + 1][i] && b.cfl[r + 1][i + 1]))
                continue;
            double px[4], qx[4], qy[4];
            area::QuadVerdict verdict;
            const double ar = texelQuad(a, b, r, i, px, qx, qy, &verdict);
            if (ar != 0) {
                b.qarea[r][i] = ar;
                midRow[r] = midRow[r + 1] = true;
            } else if (polyCandidate(a, verdict, b.gpy[r][i])) {
                b.way[r][i] = Way::Poly;
            } else if (!a.oneChart && !(sameChart(b.cch[r][i], b.cch[r][i + 1]) && sameChart(b.cch[r][i], b.cch[r + 1][i]) &&
                                        sameChart(b.cch[r][i], b.cch[r + 1][i + 1]))) {
                b.way[r][i] = Way::Faces;  // across a cube source's edge (facesTexel)
            }
        }
    // The sides' midpoints' source positions: along the corner rows, and down the columns.
    for (int r = 0; r <= t.rows; ++r)
        if (midRow[r]) mapRow(a, b, t.x0 + 0.5, 1.0, t.y0 + r, t.count, b.hmx[r], b.hmy[r], b.hmf[r], b.hmv[r]);
    for (int r = 0; r < t.rows; ++r)
        if (midRow[r] && midRow[r + 1])
            mapRow(a, b, t.x0, 1.0, t.y0 + r + 0.5, t.count + 1, b.vmx[r], b.vmy[r], b.vmf[r], b.vmv[r]);
    for (int r = 0; r < t.rows; ++r)
        for (int i = 0; i < t.count; ++i) {
            const double ar = b.qarea[r][i];
            if (ar == 0) continue;
            double px[4], qx[4], qy[4];
            texelQuad(a, b, r, i, px, qx, qy, nullptr);
            // Its sides straight (00→10, 10→11, 11→01, 01→00), or it is traced.
            const bool on = b.hmv[r][i] && b.hmf[r][i] && b.vmv[r][i + 1] && b.vmf[r][i + 1] && b.hmv[r + 1][i] &&
                            b.hmf[r + 1][i] && b.vmv[r][i] && b.vmf[r][i];
            if (!on) continue;
            const double mx[4] = {b.hmx[r][i], b.vmx[r][i + 1], b.hmx[r + 1][i], b.vmx[r][i]};
            const double my[4] = {b.hmy[r][i], b.vmy[r][i + 1], b.hmy[r + 1][i], b.vmy[r][i]};
            if (!sidesStraight(a, qx, qy, mx, my)) {
                b.way[r][i] = Way::Poly;
                continue;
            }
            // A quad across the tile frame's cut (its corners unwrapped apart) is integrated on
            // its own: its edges are not its neighbours'.
            const bool own = qx[1] != px[1] || qx[2] != px[3] || qx[3] != px[2];
            b.way[r][i] = own ? (ar > 0 ? Way::OwnQuadPos : Way::OwnQuadNeg) : (ar > 0 ? Way::QuadPos : Way::QuadNeg);
            b.qarea[r][i] = own ? 0 : std::abs(ar);
        }
}

// The texels chosen for quads, polylines and faces, integrated into b.qval (a failure falls back
// to sub-samples, Way::None). Per block of kQuadBlock² texels: one table over its quads, unless
// their window is much larger than they are (quads spread over a wide region near a latlong's
// pole): then one per quad. The edges' integrals are each shared by the two texels on either
// side; those on a block's border are integrated again with the next block's table (an open
// edge's integral depends on the table's origin; a closed quad's does not).
void integrateWays(const AreaContext& a, AreaBuffers& b, const Tile& t) {
    const int S = a.src.channels + 1;
    for (int br = 0; br < t.rows; br += kQuadBlock)
        for (int bi = 0; bi < t.count; bi += kQuadBlock) {
            const int r1 = std::min(t.rows, br + kQuadBlock), i1 = std::min(t.count, bi + kQuadBlock);
            double lo = 1e300, hi = -1e300, bo = 1e300, to = -1e300, sumArea = 0;
            for (int r = br; r < r1; ++r)
                for (int i = bi; i < i1; ++i) {
                    if (b.way[r][i] != Way::QuadPos && b.way[r][i] != Way::QuadNeg) continue;
                    sumArea += b.qarea[r][i];
                    for (int dr = 0; dr < 2; ++dr)
                        for (int di = 0; di < 2; ++di) {
                            lo = std::min(lo, b.ux[r + dr][i + di]);
                            hi = std::max(hi, b.ux[r + dr][i + di]);
                            bo = std::min(bo, b.cpy[r + dr][i + di]);
                            to = std::max(to, b.cpy[r + dr][i + di]);
                        }
                }
            int x0 = 0, x1 = 1, y0 = 0, y1 = 1;
            if (sumArea > 0) quadWindow(a, lo, hi, bo, to, x0, x1, y0, y1);
            const bool shared = sumArea > 0 && double(x1 - x0) * (y1 - y0) <= 8.0 * sumArea + 1024.0;
            if (shared) {
                area::buildTable(b.table, a.src, a.omega, x0, x1, y0, y1, a.wrapW > 0);
                for (int r = br; r <= r1; ++r) std::fill_n(b.ehDone[r] + bi, i1 - bi + 1, 0), std::fill_n(b.evDone[r] + bi, i1 - bi + 1, 0);
            }
            // Edge from corner (r, i) to (r2, i2), integrated once into `store` (`done` set).
            const auto edge = [&](std::uint8_t& done, double* store, int r, int i, int r2, int i2) -> const double* {
                if (!done) {
                    std::fill_n(store, S, 0.0);
                    area::edgeIntegral(b.table, b.ux[r][i], b.cpy[r][i], b.ux[r2][i2], b.cpy[r2][i2], store);
                    done = 1;
                }
                return store;
            };
            const auto hEdge = [&](int r, int i) { return edge(b.ehDone[r][i], b.eh[r][i], r, i, r, i + 1); };
            const auto vEdge = [&](int r, int i) { return edge(b.evDone[r][i], b.ev[r][i], r, i, r + 1, i); };
            for (int r = br; r < r1; ++r)
                for (int i = bi; i < i1; ++i) {
                    const Way way = b.way[r][i];
                    if (way == Way::None) continue;
                    if (way == Way::Poly || way == Way::Faces) {  // traced through the map, or across faces
                        // A cube source's bent footprint is traced in its faces' planes too: its
                        // sides may bend into the next face though its corners do not.
                        const bool ok = a.oneChart ? polyTexel(a, t.x0 + i, t.y0 + r, b.poly, b.qval[r][i])
                                                   : facesTexel(a, t.x0 + i, t.y0 + r, b.poly, b.qval[r][i]);
                        b.way[r][i] = ok ? Way::Done : Way::None;
                        continue;
                    }
                    double acc[kMaxChannels + 1];
                    const double sign = areaSign(way);
                    if (ownTable(way)) {
                        const double px[4] = {b.cpx[r][i], b.cpx[r][i + 1], b.cpx[r + 1][i], b.cpx[r + 1][i + 1]};
                        const double py[4] = {b.cpy[r][i], b.cpy[r][i + 1], b.cpy[r + 1][i], b.cpy[r + 1][i + 1]};
                        const Chart ch[4] = {b.cch[r][i], b.cch[r][i + 1], b.cch[r + 1][i], b.cch[r + 1][i + 1]};
                        double qx[4], qy[4];
                        footprintQuad(a, px, py, ch, b.gpx[r][i], b.gpy[r][i], ch[0], qx, qy);
                        integrateQuad(a, b.own, qx, qy, acc);
                        if (!quadMean(a, b.own, acc, sign, b.qval[r][i])) b.way[r][i] = Way::None;
                        continue;
                    } else if (shared) {
                        // 00 → 10 → 11 → 01 → 00.
                        const double *h0 = hEdge(r, i), *v1 = vEdge(r, i + 1), *h1 = hEdge(r + 1, i), *v0 = vEdge(r, i);
                        for (int c = 0; c < S; ++c) acc[c] = h0[c] + v1[c] - h1[c] - v0[c];
                    } else {
                        const double qx[4] = {b.ux[r][i], b.ux[r][i + 1], b.ux[r + 1][i + 1], b.ux[r + 1][i]};
                        const double qy[4] = {b.cpy[r][i], b.cpy[r][i + 1], b.cpy[r + 1][i + 1], b.cpy[r + 1][i]};
                        integrateQuad(a, b.table, qx, qy, acc);
                    }
                    if (!quadMean(a, b.table, acc, sign, b.qval[r][i])) b.way[r][i] = Way::None;
                }
        }
}

// The sub-sample counts (b.nx, b.ny) of row y's texels left to sub-samples: −2 where the texel
// was integrated above, −1 where it is off the map. From the corners' angular extents over the
// source texel's size, raised to the footprint's extent in source pixels; a stretched texel's
// extents from the quarter-texel lattice; a texel cut by the map's edge or a seam by areaCounts.
void subSampleCounts(const AreaContext& a, AreaBuffers& b, const Tile& t, int y) {
    const int top = y - t.y0, bot = top + 1;
    const bool offMapSkip = std::min(a.dstProj.width(), a.dstProj.height()) >= 64 && a.maxSub <= 64;
    // The angle between corners (r, i) and (r2, i2), as texelAngularExtent computes it.
    const auto side = [&](int r, int i, int r2, int i2) {
        return chordToAngle(std::sqrt(sq3(b.cx[r][i], b.cy[r][i], b.cz[r][i], b.cx[r2][i2], b.cy[r2][i2], b.cz[r2][i2])));
    };
    bool anyStretched = false;
    for (int i = 0; i < t.count; ++i) {
        b.pex[i] = 0;  // known only for ordinary texels (below)
        b.stretched[i] = 0;
        if (b.way[top][i] != Way::None) {
            b.nx[i] = b.ny[i] = -2;  // integrated over its quad, polyline or faces
            continue;
        }
        const bool ordinary = b.gvl[top][i] && b.gfl[top][i] != 0 && b.cv[top][i] && b.cv[top][i + 1] && b.cv[bot][i] &&
                              b.cv[bot][i + 1];
        if (!ordinary) {
            if (!b.gvl[top][i] && !b.cv[top][i] && !b.cv[top][i + 1] && !b.cv[bot][i] && !b.cv[bot][i + 1] && offMapSkip) {
                // Off the map at its centre and its four corners: the map's edge may cut into the
                // texel by its sagitta only (≤ 1/(8r) texel for a disc of radius r ≥ 32 texels; the
                // cross layouts' unused squares are whole texels), less than the 1/128 texel by
                // which the sub-samples (≤ 64 per axis) keep off the texel's sides: every
                // sub-sample would be off the map, and the texel stays 0.
                b.nx[i] = b.ny[i] = -1;
                continue;
            }
            areaCounts(a, t.x0 + i, y, b.nx[i], b.ny[i]);  // the map's edge, a seam: the scalar counts
            continue;
        }
        b.nx[i] = b.ny[i] = 0;  // counts below
        const double ex = std::max(side(top, i, top, i + 1), side(bot, i, bot, i + 1));
        const double ey = std::max(side(top, i, bot, i), side(top, i + 1, bot, i + 1));
        b.sx[i] = std::clamp(int(b.gpx[top][i]), 0, a.src.width - 1);
        b.sy[i] = std::clamp(int(b.gpy[top][i]), 0, a.src.height - 1);
        b.stex[i] = sourceTexelSize(a, b.sx[i], b.sy[i]);
        // The footprint's extent in source pixels (0 where its corners are not all on the
        // source, −1 where they are in different charts).
        if (b.cfl[top][i] && b.cfl[top][i + 1] && b.cfl[bot][i] && b.cfl[bot][i + 1]) {
            const double qx[4] = {b.cpx[top][i], b.cpx[top][i + 1], b.cpx[bot][i], b.cpx[bot][i + 1]};
            const double qy[4] = {b.cpy[top][i], b.cpy[top][i + 1], b.cpy[bot][i], b.cpy[bot][i + 1]};
            const Chart ch[4] = {b.cch[top][i], b.cch[top][i + 1], b.cch[bot][i], b.cch[bot][i + 1]};
            double pex, pey;
            if (pixelExtents(a.srcProj, qx, qy, ch, pex, pey)) b.pex[i] = pex, b.pey[i] = pey;
            else b.pex[i] = -1;
        }
        if (ex > 2 * ey || ey > 2 * ex) {
            b.stretched[i] = 1;  // extents from the lattice below
            anyStretched = true;
            continue;
        }
        b.ex[i] = ex, b.ey[i] = ey;
    }
    if (anyStretched) {
        // Stretched texels: extents from the quarter-texel lattice, as texelAngularExtent with
        // grid 4 (the lattice's positions are the same numbers).
        const int m = 4 * t.count + 1;
        for (int k = 0; k <= 4; ++k) a.dstProj.rowToDirs(t.x0, 0.25, y + 0.25 * k, m, b.lx[k], b.ly[k], b.lz[k], b.lv[k]);
        for (int i = 0; i < t.count; ++i) {
            if (!b.stretched[i]) continue;
            bool allValid = true;
            double hx = 0, hy = 0;
            for (int k = 0; k <= 4; ++k)
                for (int q = 4 * i; q <= 4 * i + 4; ++q) {
                    allValid &= b.lv[k][q] != 0;
                    if (q < 4 * i + 4)
                        hx = std::max(hx, sq3(b.lx[k][q], b.ly[k][q], b.lz[k][q], b.lx[k][q + 1], b.ly[k][q + 1], b.lz[k][q + 1]));
                    if (k < 4)
                        hy = std::max(hy, sq3(b.lx[k][q], b.ly[k][q], b.lz[k][q], b.lx[k + 1][q], b.ly[k + 1][q], b.lz[k + 1][q]));
                }
            if (!allValid) {
                areaCounts(a, t.x0 + i, y, b.nx[i], b.ny[i]);
                continue;
            }
            b.ex[i] = 4.0 * angleOfSquaredChord(hx), b.ey[i] = 4.0 * angleOfSquaredChord(hy);
        }
    }
    // The ordinary texels' counts (nx 0 above).
    for (int i = 0; i < t.count; ++i) {
        if (b.nx[i] != 0) continue;
        const Vec2 e(b.ex[i], b.ey[i]);
        countsFromExtents(e, b.stex[i], a.maxSub, b.nx[i], b.ny[i]);
        if (b.pex[i] > 0) raiseToPixelCounts(b.pex[i], b.pey[i], a.maxSub, b.nx[i], b.ny[i]);
        else if (b.pex[i] < 0) raiseAcrossCharts(e, a.srcProj, b.sx[i], b.sy[i], a.maxSub, b.nx[i], b.ny[i]);
        capCounts(b.nx[i], b.ny[i]);
    }
}

// Row y's texels: the integrated ones' values, and the rest from sub-samples in runs of texels
// with equal counts, each run one batch of positions.
template <int NC>
void subSampleRow(Image& dst, const AreaContext& a, AreaBuffers& b, const Tile& t, int y, size_t& clamped, size_t& empty) {
    const Image& src = a.src;
    const int top = y - t.y0, bot = top + 1, nc = src.channels, outNc = dst.channels;
    const double uniform = uniformDensity(a.dstProj);
    const bool full = a.srcProj.chartsAreFull(), wrap = a.wrapW > 0;
    const auto zero = [outNc](float* out) {
        for (int c = 0; c < outNc; ++c) out[c] = 0.0f;
    };
    for (int i = 0; i < t.count;) {
        const int nx = b.nx[i], ny = b.ny[i];  // nx·ny ≤ kAreaBatch (capCounts)
        if (nx == -2) {  // integrated above
            float* out = dst.at(t.x0 + i, y);
            for (int c = 0; c < outNc; ++c) out[c] = b.qval[top][i][c];
            ++i;
            continue;
        }
        if (nx < 0) {  // off the map
            zero(dst.at(t.x0 + i, y));
            ++i;
            continue;
        }
        // An equal-area destination's stretched footprint, its corners on the source in one
        // chart (pex known): sub-samples along its own axes. Grids of up to 2 × 2 already read
        // bicubic and stay.
        int own = 0;
        if (b.pex[i] > 0 && uniform > 0 && nx * ny > 4) {
            // Corners unwrapped near the first (a latlong's seam may cut the tile's frame here).
            const auto near = [&](double v) { return wrap ? area::unwrapNear(v, b.ux[top][i], a.wrapW) : v; };
            const double a00x = b.ux[top][i], a10x = near(b.ux[top][i + 1]), a01x = near(b.ux[bot][i]),
                         a11x = near(b.ux[bot][i + 1]);
            const double a00y = b.cpy[top][i], a10y = b.cpy[top][i + 1], a01y = b.cpy[bot][i], a11y = b.cpy[bot][i + 1];
            own = ownAxisPoints(t.x0 + i, y, 0.5 * (a10x - a00x + a11x - a01x), 0.5 * (a01x - a00x + a11x - a10x),
                                0.5 * (a10y - a00y + a11y - a01y), 0.5 * (a01y - a00y + a11y - a10y), a.maxSub, b.sxp,
                                b.syp, b.w, nx * ny);
        }
        int run = 1;
        if (!own)
            while (i + run < t.count && b.nx[i + run] == nx && b.ny[i + run] == ny && (run + 1) * nx * ny <= kAreaBatch) ++run;
        const int perRow = own ? own : run * nx, n = own ? own : perRow * ny;
        const bool densities = nx * ny > 1 && !(uniform > 0);
        if (own) {
            for (int k = 0; k < own; ++k) {
                const auto d = a.dstProj.pixelToDir(Vec2(b.sxp[k], b.syp[k]));
                b.valid[k] = d.has_value();
                const Vec3 v = d ? *d : Vec3(0, 0, 1);
                b.dx[k] = v.x, b.dy[k] = v.y, b.dz[k] = v.z;
            }
        } else {
            for (int j = 0; j < ny; ++j) {
                a.dstProj.rowToDirs(t.x0 + i + 0.5 / nx, 1.0 / nx, y + (j + 0.5) / ny, perRow, b.dx + j * perRow,
                                    b.dy + j * perRow, b.dz + j * perRow, b.valid + j * perRow);
                if (densities)
                    a.dstProj.rowDensities(t.x0 + i + 0.5 / nx, 1.0 / nx, y + (j + 0.5) / ny, perRow, b.w + j * perRow);
            }
        }
        toSource(a, b, n, b.px, b.py, b.flags);
        const bool cubic = own || (nx <= 2 && ny <= 2);
        const int nxL = own ? own : nx, nyL = own ? 1 : ny;
        for (int k = 0; k < run; ++k) {
            double acc[kMaxChannels] = {0, 0, 0, 0};
            simd::D4 acc4;  // the reads in four lanes (NC 3, 4)
            double wSum = 0, wCovered = 0;
            float v[kMaxChannels];
            for (int j = 0; j < nyL; ++j) {
                for (int s = 0; s < nxL; ++s) {
                    const int idx = j * perRow + k * nxL + s;
                    if (!b.valid[idx]) continue;
                    // On the map (valid), an equal-area destination's density is its constant
                    // (times the piece's length along its own axes).
                    const double w = own ? b.w[idx] : nx * ny == 1 ? 1.0 : uniform > 0 ? uniform : b.w[idx];
                    if (w <= 0) continue;
                    wSum += w;
                    const std::uint8_t flag = b.flags[idx];
                    if (flag == 0) continue;
                    const Vec2 p(b.px[idx], b.py[idx]);
                    if constexpr (NC == 3 || NC == 4) {
                        simd::F4 r;
                        bool cl = false;
                        if (flag == 2 && (cubic ? bicubicDirect<NC>(src, a.srcProj, a.oneChart, a.whole, full, p.x, p.y, r, cl)
                                                : bilinearDirect<NC>(src, p.x, p.y, r))) {
                            simd::addScaled(acc4, w, r);
                            clamped += cl;
                            wCovered += w;
                            continue;
                        }
                    }
                    if (cubic) {
                        clamped += sampleBicubic(src, a.srcProj, p, v);
                    } else if (flag == 2) {
                        bilinearInterior(src, p.x, p.y, v);
                    } else {
                        sampleBilinear(src, a.srcProj, p, v);
                    }
                    for (int c = 0; c < nc; ++c) acc[c] += w * v[c];
                    wCovered += w;
                }
            }
            if constexpr (NC == 3 || NC == 4) {
                double l4[4];
                simd::store4(l4, acc4);
                for (int c = 0; c < NC; ++c) acc[c] += l4[c];
            }
            float* out = dst.at(t.x0 + i + k, y);
            if (wSum <= 0) {
                zero(out);
                continue;
            }
            if (wCovered <= 0) {
                zero(out);
                ++empty;
                continue;
            }
            for (int c = 0; c < nc; ++c) out[c] = float(acc[c] / wCovered);
            if (a.addAlpha) out[3] = float(wCovered / wSum);
        }
        i += run;
    }
}

// One destination tile with the area filter; every texel of the tile is written (0 off the map).
template <int NC>
void fastAreaTile(Image& dst, const AreaContext& a, AreaBuffers& b, int tx0, int tx1, int ty0, int ty1, size_t& clamped,
                  size_t& empty) {
    const Tile t{tx0, ty0, tx1 - tx0, ty1 - ty0};
    tileCorners(a, b, t);
    chooseWays(a, b, t);
    integrateWays(a, b, t);
    for (int y = ty0; y < ty1; ++y) {
        subSampleCounts(a, b, t, y);
        subSampleRow<NC>(dst, a, b, t, y, clamped, empty);
    }
}

} // namespace

std::optional<Filter> parseFilter(std::string_view name) {
    for (const auto& e : kFilters)
        if (e.name == name) return e.filter;
    if (name == "linear") return Filter::Bilinear;
    if (name == "cubic") return Filter::Bicubic;
    if (name == "box") return Filter::Area;
    return std::nullopt;
}

std::string_view filterName(Filter filter) {
    for (const auto& e : kFilters)
        if (e.filter == filter) return e.name;
    return "unknown";
}

std::string filterNameList() {
    std::string s;
    for (const auto& e : kFilters) s += (s.empty() ? "" : ", ") + std::string(e.name);
    return s;
}

void sampleAt(const Image& src, const Projection& srcProj, const Vec2& pixel, Filter filter, float* out) {
    switch (filter) {
    case Filter::Nearest: sampleNearest(src, srcProj, pixel, out); break;
    case Filter::Bicubic: sampleBicubic(src, srcProj, pixel, out); break;
    default: sampleBilinear(src, srcProj, pixel, out); break;
    }
}

Result<Image> resample(const Image& src, const Projection& srcProj, const Projection& dstProj,
                       const ResampleOptions& options, ResampleStats* stats) {
    Image dst;
    if (Status s = resampleInto(dst, src, srcProj, dstProj, options, stats); !s) return s;
    return dst;
}

Status resampleInto(Image& dst, const Image& src, const Projection& srcProj, const Projection& dstProj,
                    const ResampleOptions& options, ResampleStats* stats) {
    if (src.empty() || src.channels < 1 || src.channels > kMaxChannels)
        return Status::error("resample: the source image is empty or has an unsupported channel count");
    if (&dst == &src) return Status::error("resample: the destination cannot be the source");
    if (src.width != srcProj.width() || src.height != srcProj.height())
        return Status::error("resample: the source image is " + std::to_string(src.width) + "×" +
                             std::to_string(src.height) + " but its projection is " +
                             std::to_string(srcProj.width()) + "×" + std::to_string(srcProj.height()));
    const int W = dstProj.width(), H = dstProj.height();
    const bool addAlpha = options.addAlpha && !src.hasAlpha() && src.channels == 3;
    const int nc = src.channels, outNc = addAlpha ? 4 : nc;
    const Mat3 R = options.sourceFromDest;
    const bool identity = R == Mat3(1.0);
    const Filter filter = options.filter;
    const int maxSub = std::clamp(options.maxAreaSamples, 1, 256);
    // Reuse the destination's storage when it has the right size (no allocation, no page
    // faults on repeated calls). Both paths write every texel, zeros included.
    if (dst.width != W || dst.height != H || dst.channels != outNc || dst.pixels.size() != size_t(W) * H * outNc)
        dst = Image(W, H, outNc, 0.0f);

    std::atomic<size_t> clampedTotal{0}, emptyTotal{0};
    std::atomic<int> rowsDone{0};
    // The batch paths: tileW × tileH tiles, rows of tiles in parallel, each chunk of rows with its
    // own scratch state (made by makeState), progress per tile row, the counts added up at the end.
    const auto forEachTile = [&](int tileW, int tileH, auto makeState, auto tile) {
        const int tilesY = (H + tileH - 1) / tileH;
        parallelFor(tilesY, 1, options.threads, [&](int t0, int t1) {
            size_t clamped = 0, empty = 0;
            auto state = makeState();
            for (int t = t0; t < t1; ++t) {
                const int ty0 = t * tileH, ty1 = std::min(H, ty0 + tileH);
                for (int tx0 = 0; tx0 < W; tx0 += tileW) tile(*state, tx0, std::min(W, tx0 + tileW), ty0, ty1, clamped, empty);
                const int done = rowsDone += ty1 - ty0;
                options.reporter.step("resample", double(done) / H);
            }
            clampedTotal += clamped;
            emptyTotal += empty;
        });
        if (stats) {
            stats->negativeClamped = clampedTotal;
            stats->emptyTexels = emptyTotal;
        }
    };
    if (filter != Filter::Area) {
        const Mat3* Rp = identity ? nullptr : &R;
        forEachTile(kPointTileW, kPointTileH, [] { return std::make_unique<int>(0); },
                    [&](int&, int tx0, int tx1, int ty0, int ty1, size_t& clamped, size_t& empty) {
            switch (filter) {
            case Filter::Nearest: fastPointTileAnyNc<Filter::Nearest>(dst, src, srcProj, dstProj, Rp, addAlpha, tx0, tx1, ty0, ty1, clamped, empty); break;
            case Filter::Bicubic: fastPointTileAnyNc<Filter::Bicubic>(dst, src, srcProj, dstProj, Rp, addAlpha, tx0, tx1, ty0, ty1, clamped, empty); break;
            default: fastPointTileAnyNc<Filter::Bilinear>(dst, src, srcProj, dstProj, Rp, addAlpha, tx0, tx1, ty0, ty1, clamped, empty); break;
            }
        });
        return {};
    }
    const area::SourceOmega omega(srcProj, options.threads);
    const Layout sl = srcProj.layout();
    const bool oneChart = !area::isCubeLayout(sl);
    const std::vector<double> rowSides = sl == Layout::LatLong ? latlongLongerSides(srcProj) : std::vector<double>();
    const Chart first = srcProj.chartAt(Vec2(0.5, 0.5));
    // The other layouts' table where the destination has at least as many texels as its cell:
    // below that, the texels are looked up fewer times than the table would compute.
    const size_t cell = size_t(first.x1 - first.x0) * size_t(first.y1 - first.y0);
    const LongerSides cellSides = sl != Layout::LatLong && cell <= size_t(dst.width) * size_t(dst.height)
                                      ? longerSidesTable(srcProj, options.threads)
                                      : LongerSides();
    const AreaContext area{src, srcProj, dstProj, R, identity, maxSub, addAlpha, omega,
                           sl == Layout::LatLong ? double(srcProj.width()) : 0.0, oneChart, first,
                           rowSides.empty() ? nullptr : &rowSides, cellSides.sides.empty() ? nullptr : &cellSides};
    forEachTile(kTile, kTile, [] {
                    // ~1.7 MB of scratch per thread, kept (fresh pages cost more than the tiles).
                    thread_local std::unique_ptr<AreaBuffers> kept;
                    if (!kept) kept.reset(new AreaBuffers);
                    return kept.get();
                },
                [&](AreaBuffers& buffers, int tx0, int tx1, int ty0, int ty1, size_t& clamped, size_t& empty) {
        switch (nc) {
        case 3: fastAreaTile<3>(dst, area, buffers, tx0, tx1, ty0, ty1, clamped, empty); break;
        case 4: fastAreaTile<4>(dst, area, buffers, tx0, tx1, ty0, ty1, clamped, empty); break;
        default: fastAreaTile<0>(dst, area, buffers, tx0, tx1, ty0, ty1, clamped, empty); break;
        }
    });
    return {};
}

} // namespace sphmap
