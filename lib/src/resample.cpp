// One resampler from any projection to any other: for every destination texel, the direction(s)
// it covers, turned into the source frame, looked up in the source with a seam-aware filter.
#include "sphmap/resample.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <immintrin.h>
#include <cstdlib>
#include <cmath>
#include <vector>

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

// Texel index → data pointer, reading across the seam when (x, y) leaves the chart.
inline const float* fetch(const Image& src, const Projection& proj, const Chart& chart, int x, int y) {
    if (chart.contains(x, y) && proj.texelValid(x, y)) return src.at(x, y);
    const glm::ivec2 t = proj.resolveTexel(x, y, chart);
    return src.at(t.x, t.y);
}

void sampleNearest(const Image& src, const Projection& proj, const Vec2& p, float* out) {
    const int x = std::clamp(int(std::floor(p.x)), 0, src.width - 1);
    const int y = std::clamp(int(std::floor(p.y)), 0, src.height - 1);
    const float* v = fetch(src, proj, proj.chartAt(p), x, y);
    for (int c = 0; c < src.channels; ++c) out[c] = v[c];
}

void sampleBilinear(const Image& src, const Projection& proj, const Vec2& p, float* out) {
    const double fx = p.x - 0.5, fy = p.y - 0.5;
    const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    const float ax = float(fx - x0), ay = float(fy - y0);
    const Chart chart = proj.chartAt(p);
    const int nc = src.channels;
    const float *v00, *v10, *v01, *v11;
    if (x0 >= chart.x0 && y0 >= chart.y0 && x0 + 1 < chart.x1 && y0 + 1 < chart.y1 &&
        (proj.chartsAreFull() || (proj.texelValid(x0, y0) && proj.texelValid(x0 + 1, y0) && proj.texelValid(x0, y0 + 1) &&
                                  proj.texelValid(x0 + 1, y0 + 1)))) {
        v00 = src.at(x0, y0);
        v10 = v00 + nc;
        v01 = src.at(x0, y0 + 1);
        v11 = v01 + nc;
    } else {
        v00 = fetch(src, proj, chart, x0, y0);
        v10 = fetch(src, proj, chart, x0 + 1, y0);
        v01 = fetch(src, proj, chart, x0, y0 + 1);
        v11 = fetch(src, proj, chart, x0 + 1, y0 + 1);
    }
    for (int c = 0; c < nc; ++c) {
        const float top = v00[c] + ax * (v10[c] - v00[c]);
        const float bot = v01[c] + ax * (v11[c] - v01[c]);
        out[c] = top + ay * (bot - top);
    }
}

// Catmull–Rom (Keys, a = −0.5) weights for offsets −1, 0, 1, 2 at fraction t.
inline void cubicWeights(double t, double w[4]) {
    const double t2 = t * t, t3 = t2 * t;
    w[0] = -0.5 * t3 + t2 - 0.5 * t;
    w[1] = 1.5 * t3 - 2.5 * t2 + 1.0;
    w[2] = -1.5 * t3 + 2.0 * t2 + 0.5 * t;
    w[3] = 0.5 * t3 - 0.5 * t2;
}

// Returns true when the result was clamped at 0 (an undershoot of non-negative data).
bool sampleBicubic(const Image& src, const Projection& proj, const Vec2& p, float* out) {
    const double fx = p.x - 0.5, fy = p.y - 0.5;
    const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    double wx[4], wy[4];
    cubicWeights(fx - x0, wx);
    cubicWeights(fy - y0, wy);
    const Chart chart = proj.chartAt(p);
    const int nc = src.channels;
    double acc[kMaxChannels] = {0, 0, 0, 0};
    double minIn[kMaxChannels] = {1e300, 1e300, 1e300, 1e300};
    // Inside one chart with the four corner texels valid, all 16 are (every valid region is
    // convex: a face, the whole image, a disc): read them directly.
    const bool direct = x0 - 1 >= chart.x0 && y0 - 1 >= chart.y0 && x0 + 2 < chart.x1 && y0 + 2 < chart.y1 &&
                        (proj.chartsAreFull() || (proj.texelValid(x0 - 1, y0 - 1) && proj.texelValid(x0 + 2, y0 - 1) &&
                                                  proj.texelValid(x0 - 1, y0 + 2) && proj.texelValid(x0 + 2, y0 + 2)));
    for (int j = 0; j < 4; ++j) {
        const float* row = direct ? src.at(x0 - 1, y0 - 1 + j) : nullptr;
        for (int i = 0; i < 4; ++i) {
            const float* v = direct ? row + i * nc : fetch(src, proj, chart, x0 - 1 + i, y0 - 1 + j);
            const double w = wx[i] * wy[j];
            for (int c = 0; c < nc; ++c) {
                acc[c] += w * v[c];
                minIn[c] = std::min(minIn[c], double(v[c]));
            }
        }
    }
    // Undershoot (the ringing of a sun on a dark sky) never goes below the smallest of the 16
    // texels: non-negative data stays non-negative, and slightly negative data (sensor noise)
    // does not turn into large negative values.
    bool clamped = false;
    for (int c = 0; c < nc; ++c) {
        double v = acc[c];
        if (v < minIn[c] && v < 0) {
            v = minIn[c];
            clamped = true;
        }
        out[c] = float(std::clamp(v, -3.4e38, 3.4e38));
    }
    return clamped;
}

// ---- The fast path for the point filters: the destination in tiles of kTile × kTile texels (a
// tile's source footprint stays in cache), per tile row one batch of directions from the
// destination (rowToDirs), rotated, one batch of positions from the source (dirsToPixels), then a
// direct bilinear/nearest read where the source says the 2×2 neighbourhood is interior, and the
// seam-aware sampler elsewhere.
constexpr int kTile = 64;

struct SpanBuffers {
    double dx[kTile], dy[kTile], dz[kTile], px[kTile], py[kTile];
    std::uint8_t valid[kTile], flags[kTile];
};

constexpr std::uint8_t kOffMap = 4;  // span flag: the destination texel is not on the destination map

// Directions of `count` positions of one destination row (x0 + i·step, y), turned into the source
// frame, and their source positions. flags: 0 no source data (dirsToPixels gives 0 for positions
// outside the source image too), 1 on the source map, 2 interior, kOffMap off the destination map.
inline void mapSpan(const Projection& dstProj, const Projection& srcProj, const Mat3* R, double x0, double step, double y,
                    int count, SpanBuffers& b) {
    dstProj.rowToDirs(x0, step, y, count, b.dx, b.dy, b.dz, b.valid);
    if (R) {
        const Mat3& m = *R;
        for (int i = 0; i < count; ++i) {
            const double x = b.dx[i], yy = b.dy[i], z = b.dz[i];
            b.dx[i] = m[0][0] * x + m[1][0] * yy + m[2][0] * z;
            b.dy[i] = m[0][1] * x + m[1][1] * yy + m[2][1] * z;
            b.dz[i] = m[0][2] * x + m[1][2] * yy + m[2][2] * z;
        }
    }
    srcProj.dirsToPixels(count, b.dx, b.dy, b.dz, b.px, b.py, b.flags);
    for (int i = 0; i < count; ++i) b.flags[i] = b.valid[i] ? b.flags[i] : kOffMap;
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
        }
        float* out = dst.at(tx0, y);
        for (int i = 0; i < count; ++i, out += outNc) {
            const std::uint8_t flag = b.flags[i];
            // Four lanes may be stored when out has four channels or is not the span's last
            // texel (its fourth lane lands on the next texel, written right after).
            const bool store4 = outNc == 4 || i + 1 < count;
            if (flag == 2 && (NC == 3 || NC == 4) && F != Filter::Bicubic) {
                const double fx = b.px[i] - 0.5, fy = b.py[i] - 0.5;
                const int x0 = int(fx), y0 = int(fy);  // fx, fy ≥ 0 for interior positions
                const float* v00 = src.pixels.data() + size_t(y0) * rowStride + size_t(x0) * NC;
                __m128 r;
                if (F == Filter::Nearest) {
                    const float* t = v00 + (fx - x0 >= 0.5 ? NC : 0) + (fy - y0 >= 0.5 ? rowStride : 0);
                    if (t + 4 > srcEnd) goto slow;
                    r = _mm_loadu_ps(t);
                } else {
                    const float* v01 = v00 + rowStride;
                    if (v01 + NC + 4 > srcEnd) goto slow;
                    const __m128 ax = _mm_set1_ps(float(fx - x0)), ay = _mm_set1_ps(float(fy - y0));
                    const __m128 a = _mm_loadu_ps(v00), c = _mm_loadu_ps(v00 + NC);
                    const __m128 d = _mm_loadu_ps(v01), e = _mm_loadu_ps(v01 + NC);
                    const __m128 top = _mm_add_ps(a, _mm_mul_ps(ax, _mm_sub_ps(c, a)));
                    const __m128 bot = _mm_add_ps(d, _mm_mul_ps(ax, _mm_sub_ps(e, d)));
                    r = _mm_add_ps(top, _mm_mul_ps(ay, _mm_sub_ps(bot, top)));
                }
                if (store4) _mm_storeu_ps(out, r);
                else {
                    alignas(16) float t4[4];
                    _mm_store_ps(t4, r);
                    for (int c = 0; c < NC; ++c) out[c] = t4[c];
                }
                if (addAlpha) out[3] = 1.0f;
                continue;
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
    const bool fastPoint = !options.exact && filter != Filter::Area;
    // Reuse the destination's storage when it has the right size (no allocation, no page
    // faults on repeated calls). The fast path writes every texel, zeros included.
    if (dst.width != W || dst.height != H || dst.channels != outNc || dst.pixels.size() != size_t(W) * H * outNc)
        dst = Image(W, H, outNc, 0.0f);
    else if (!fastPoint)
        std::fill(dst.pixels.begin(), dst.pixels.end(), 0.0f);

    std::atomic<size_t> clampedTotal{0}, emptyTotal{0};
    std::atomic<int> rowsDone{0};
    if (fastPoint) {
        const int tilesY = (H + kTile - 1) / kTile;
        const Mat3* Rp = identity ? nullptr : &R;
        parallelFor(tilesY, 1, options.threads, [&](int t0, int t1) {
            size_t clamped = 0, empty = 0;
            for (int t = t0; t < t1; ++t) {
                const int ty0 = t * kTile, ty1 = std::min(H, ty0 + kTile);
                for (int tx0 = 0; tx0 < W; tx0 += kTile) {
                    const int tx1 = std::min(W, tx0 + kTile);
                    switch (filter) {
                    case Filter::Nearest: fastPointTileAnyNc<Filter::Nearest>(dst, src, srcProj, dstProj, Rp, addAlpha, tx0, tx1, ty0, ty1, clamped, empty); break;
                    case Filter::Bicubic: fastPointTileAnyNc<Filter::Bicubic>(dst, src, srcProj, dstProj, Rp, addAlpha, tx0, tx1, ty0, ty1, clamped, empty); break;
                    default: fastPointTileAnyNc<Filter::Bilinear>(dst, src, srcProj, dstProj, Rp, addAlpha, tx0, tx1, ty0, ty1, clamped, empty); break;
                    }
                }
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
        return {};
    }
    const auto toSource = [&](const Vec3& d) { return identity ? d : R * d; };
    // A position outside the source image has no data (a mirror ball partly out of the photo):
    // never read the clamped border instead.
    const double srcW = src.width, srcH = src.height;
    const auto lookup = [&](const Vec3& d) -> std::optional<Vec2> {
        const auto p = srcProj.dirToPixel(toSource(d));
        if (!p || !(p->x >= 0 && p->y >= 0 && p->x <= srcW && p->y <= srcH)) return std::nullopt;
        return p;
    };

    parallelFor(H, 8, options.threads, [&](int y0, int y1) {
        size_t clamped = 0, empty = 0;
        float v[kMaxChannels];
        for (int y = y0; y < y1; ++y) {
            for (int x = 0; x < W; ++x) {
                float* out = dst.at(x, y);
                const Vec2 centre(x + 0.5, y + 0.5);
                if (filter != Filter::Area) {
                    const auto d = dstProj.pixelToDir(centre);
                    if (!d) continue;
                    const auto p = lookup(*d);
                    if (!p) {
                        ++empty;
                        continue;
                    }
                    if (filter == Filter::Bicubic) clamped += sampleBicubic(src, srcProj, *p, v);
                    else sampleAt(src, srcProj, *p, filter, v);
                    for (int c = 0; c < nc; ++c) out[c] = v[c];
                    if (addAlpha) out[3] = 1.0f;
                    continue;
                }
                // Area: integrate the source over the destination texel's footprint with the
                // destination's solid-angle weights. Sub-samples per destination axis = the
                // footprint's extent along that axis in source texels (1 where the destination is
                // finer than the source; more along the long side of stretched texels such as the
                // sphere map's rim).
                int nx = 1, ny = 1;
                const Vec3 dc = dstProj.pixelToDirExtended(centre);
                if (const auto p = lookup(dc)) {
                    // The source's resolution there: its texel's longer angular side (a latlong
                    // near a pole is finer in longitude than it holds information for).
                    const int sx = std::clamp(int(p->x), 0, src.width - 1), sy = std::clamp(int(p->y), 0, src.height - 1);
                    const Vec2 se = texelAngularExtent(srcProj, sx, sy, 1);
                    const double srcTexel = std::max(se.x, se.y);
                    Vec2 e = texelAngularExtent(dstProj, x, y, 1);
                    // Stretched (sides differ by more than 2:1) or cut by the map's edge: look
                    // inside the texel too.
                    if (e.x > 2 * e.y || e.y > 2 * e.x || !dstProj.texelValid(x, y)) e = texelAngularExtent(dstProj, x, y, 4);
                    nx = srcTexel > 0 ? std::clamp(int(std::ceil(e.x / srcTexel - 1e-6)), 1, maxSub) : maxSub;
                    ny = srcTexel > 0 ? std::clamp(int(std::ceil(e.y / srcTexel - 1e-6)), 1, maxSub) : maxSub;
                }
                if (!dstProj.texelValid(x, y)) {
                    // A texel whose centre is off the map may still overlap it (the disc's rim).
                    nx = std::max(nx, 4);
                    ny = std::max(ny, 4);
                }
                // At most kMaxAreaSamplesPerTexel in all (the sphere map's outermost ring, where
                // a texel stretched diagonally asks for maxSub² otherwise).
                if (nx * ny > kMaxAreaSamplesPerTexel) {
                    const double scale = std::sqrt(double(kMaxAreaSamplesPerTexel) / (nx * ny));
                    nx = std::max(1, int(nx * scale));
                    ny = std::max(1, int(ny * scale));
                }
                double acc[kMaxChannels] = {0, 0, 0, 0};
                double wSum = 0, wCovered = 0;
                for (int j = 0; j < ny; ++j) {
                    for (int i = 0; i < nx; ++i) {
                        const Vec2 q(x + (i + 0.5) / nx, y + (j + 0.5) / ny);
                        const auto d = dstProj.pixelToDir(q);
                        if (!d) continue;
                        const double w = nx * ny == 1 ? 1.0 : dstProj.solidAngleDensity(q);
                        if (w <= 0) continue;
                        wSum += w;
                        const auto p = lookup(*d);
                        if (!p) continue;
                        // Few samples per axis: bicubic reconstructs the source between them;
                        // with three or more, the box they span dominates and bilinear is enough.
                        if (nx <= 2 && ny <= 2) clamped += sampleBicubic(src, srcProj, *p, v);
                        else sampleBilinear(src, srcProj, *p, v);
                        for (int c = 0; c < nc; ++c) acc[c] += w * v[c];
                        wCovered += w;
                    }
                }
                if (wSum <= 0) continue;
                if (wCovered <= 0) {
                    ++empty;
                    continue;
                }
                for (int c = 0; c < nc; ++c) out[c] = float(acc[c] / wCovered);
                if (addAlpha) out[3] = float(wCovered / wSum);
            }
            const int done = ++rowsDone;
            if ((done & 63) == 0) options.reporter.step("resample", double(done) / H);
        }
        clampedTotal += clamped;
        emptyTotal += empty;
    });
    options.reporter.step("resample", 1.0);
    if (stats) {
        stats->negativeClamped = clampedTotal;
        stats->emptyTexels = emptyTotal;
    }
    return {};
}

} // namespace sphmap
