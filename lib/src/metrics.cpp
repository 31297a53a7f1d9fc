#include "sphmap/metrics.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "sphmap/parallel.h"
#include "sphmap/resample.h"

namespace sphmap {

namespace {

constexpr double kRimCos = -0.86602540378443865;  // cos 150°

struct Accum {
    double sa = 0, se = 0, sb2 = 0, fa = 0, fb = 0, maxAbs = 0, tmse = 0;
    size_t n = 0;
    std::vector<float> absErr;

    void add(const float* a, const float* b, int nc, double w) {
        double e2 = 0, b2 = 0, m = 0, t2 = 0, sumA = 0, sumB = 0;
        for (int c = 0; c < nc; ++c) {
            const double d = double(a[c]) - double(b[c]);
            e2 += d * d;
            b2 += double(b[c]) * b[c];
            m = std::max(m, std::abs(d));
            sumA += a[c];
            sumB += b[c];
            const auto tone = [](double x) { x = std::max(0.0, x); return std::pow(x / (1.0 + x), 1.0 / 2.2); };
            const double dt = tone(a[c]) - tone(b[c]);
            t2 += dt * dt;
        }
        sa += w;
        se += w * e2;
        sb2 += w * b2;
        fa += w * sumA / nc;
        fb += w * sumB / nc;
        tmse += w * t2 / nc;
        maxAbs = std::max(maxAbs, m);
        absErr.push_back(float(m));
        ++n;
    }
    void merge(Accum& o) {
        sa += o.sa; se += o.se; sb2 += o.sb2; fa += o.fa; fb += o.fb; tmse += o.tmse;
        maxAbs = std::max(maxAbs, o.maxAbs);
        n += o.n;
        absErr.insert(absErr.end(), o.absErr.begin(), o.absErr.end());
    }
    RegionError finish() {
        RegionError r;
        r.solidAngle = sa;
        r.texels = n;
        r.relRmse = sb2 > 0 ? std::sqrt(se / sb2) : (se > 0 ? INFINITY : 0.0);
        r.fluxA = fa;
        r.fluxB = fb;
        r.fluxError = fb != 0 ? (fa - fb) / fb : 0.0;
        r.maxAbs = maxAbs;
        if (!absErr.empty()) {
            const size_t k = std::min(absErr.size() - 1, size_t(0.99 * double(absErr.size())));
            std::nth_element(absErr.begin(), absErr.begin() + long(k), absErr.end());
            r.p99Abs = absErr[k];
        }
        const double mse = sa > 0 ? tmse / sa : 0;
        r.psnr = mse > 0 ? 10.0 * std::log10(1.0 / mse) : 999.0;
        if (!std::isfinite(r.relRmse)) r.relRmse = 1e300;
        return r;
    }
};

struct Accum3 {
    Accum all, front, rim;
    void add(const Vec3& d, const float* a, const float* b, int nc, double w) {
        all.add(a, b, nc, w);
        if (d.z > 0) front.add(a, b, nc, w);
        if (d.z < kRimCos) rim.add(a, b, nc, w);
    }
    void merge(Accum3& o) { all.merge(o.all); front.merge(o.front); rim.merge(o.rim); }
    CompareResult finish() { return CompareResult{all.finish(), front.finish(), rim.finish()}; }
};

int colourChannels(const Image& img) { return img.channels >= 3 ? 3 : 1; }
int alphaIndex(const Image& img) { return img.channels == 4 ? 3 : (img.channels == 2 ? 1 : -1); }

} // namespace

const char* compareGridName(CompareGrid grid) {
    switch (grid) {
    case CompareGrid::TexelByTexel: return "texel by texel";
    case CompareGrid::OnA: return "on a's grid";
    case CompareGrid::OnB: return "on b's grid";
    case CompareGrid::CommonLatLong: return "common latlong grid";
    }
    return "?";
}

namespace {

// Integrates over the texels of `grid`. A map whose own grid it is (`aOnGrid`, `bOnGrid`) is read
// texel by texel; the other is sampled (bilinear, seam-aware) at the texel centre's direction.
CompareResult compareOn(const Projection& grid, const Image& a, const Projection& projA, bool aOnGrid, const Image& b,
                        const Projection& projB, bool bOnGrid, const CompareOptions& options) {
    const int gw = grid.width(), gh = grid.height();
    const int nc = std::min(colourChannels(a), colourChannels(b));
    const int alphaA = alphaIndex(a), alphaB = alphaIndex(b);
    const int chunk = 8, chunks = (gh + chunk - 1) / chunk;
    std::vector<Accum3> parts(static_cast<size_t>(chunks));
    parallelFor(gh, chunk, options.threads, [&](int y0, int y1) {
        Accum3& acc = parts[size_t(y0 / chunk)];
        float va[4], vb[4];
        const auto read = [](const Image& img, const Projection& proj, bool onGrid, int x, int y, const Vec3& d,
                             float* buf) -> const float* {
            if (onGrid) return img.at(x, y);
            const auto p = proj.dirToPixel(d);
            if (!p) return nullptr;
            sampleAt(img, proj, *p, Filter::Bilinear, buf);
            return buf;
        };
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < gw; ++x) {
                const double w = grid.texelSolidAngle(x, y);
                if (!(w > 0)) continue;
                const Vec3 d = grid.pixelToDirExtended(Vec2(x + 0.5, y + 0.5));
                const float* pa = read(a, projA, aOnGrid, x, y, d, va);
                const float* pb = read(b, projB, bOnGrid, x, y, d, vb);
                if (!pa || !pb) continue;
                if (options.useAlpha && ((alphaA >= 0 && pa[alphaA] < 0.5f) || (alphaB >= 0 && pb[alphaB] < 0.5f))) continue;
                float ca[3], cb[3];
                for (int c = 0; c < nc; ++c) {
                    ca[c] = a.channels >= 3 ? pa[c] : pa[0];
                    cb[c] = b.channels >= 3 ? pb[c] : pb[0];
                }
                acc.add(d, ca, cb, nc, w);
            }
    });
    Accum3 total;
    for (auto& p : parts) total.merge(p);
    CompareResult r = total.finish();
    r.gridWidth = gw;
    r.gridHeight = gh;
    return r;
}

} // namespace

CompareResult compareMaps(const Image& a, const Projection& projA, const Image& b, const Projection& projB,
                          const CompareOptions& options) {
    if (options.gridHeight > 0) {
        const int gh = options.gridHeight;
        auto grid = makeProjection(Layout::LatLong, 2 * gh, gh);
        CompareResult r = compareOn(**grid, a, projA, false, b, projB, false, options);
        r.grid = CompareGrid::CommonLatLong;
        return r;
    }
    const bool sameGrid = projA.layout() == projB.layout() && projA.width() == projB.width() &&
                          projA.height() == projB.height() && a.width == b.width && a.height == b.height &&
                          a.width == projA.width() && a.height == projA.height();
    if (sameGrid) {
        CompareResult r = compareOn(projB, a, projA, true, b, projB, true, options);
        r.grid = CompareGrid::TexelByTexel;
        return r;
    }
    // The finer map's grid: the one whose latlong equivalent is taller (the reference on a tie).
    const int ha = matchingSize(projA.layout(), projA.width(), projA.height(), Layout::LatLong).y;
    const int hb = matchingSize(projB.layout(), projB.width(), projB.height(), Layout::LatLong).y;
    if (ha > hb) {
        CompareResult r = compareOn(projA, a, projA, true, b, projB, false, options);
        r.grid = CompareGrid::OnA;
        return r;
    }
    CompareResult r = compareOn(projB, a, projA, false, b, projB, true, options);
    r.grid = CompareGrid::OnB;
    return r;
}

CompareResult compareSameLayout(const Image& a, const Image& b, const Projection& proj) {
    if (a.width != proj.width() || a.height != proj.height() || b.width != proj.width() || b.height != proj.height()) {
        // Not comparable texel by texel: report an infinite error rather than a wrong one.
        CompareResult bad;
        bad.all.relRmse = bad.front.relRmse = bad.rim.relRmse = 1e300;
        return bad;
    }
    CompareOptions all;
    all.useAlpha = false;  // the tests' exact comparison weighs every texel
    CompareResult r = compareOn(proj, a, proj, true, b, proj, true, all);
    r.grid = CompareGrid::TexelByTexel;
    return r;
}

} // namespace sphmap
