// Convolution on the sphere (docs/design.md, "Blur"): area-reduce the source to a latlong
// working map with a few texels per kernel σ, brute-force the convolution there with solid-angle
// weights and energy truncation, and resample the result to the requested layout.
#include "sphmap/blur.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>

#include "sphmap/parallel.h"
#include "sphmap/resample.h"
#include "sampling.h"

namespace sphmap {
namespace {

constexpr int kMinWorkHeight = 32;    // 5.6° texels: the clamped cosine's kink stays resolved
constexpr int kMaxWorkHeight = 4096;  // 8192×4096 working map, 400 MB as RGBA float

struct MethodEntry {
    BlurMethod method;
    std::string_view name;
};
constexpr std::array<MethodEntry, 4> kMethods = {{
    {BlurMethod::Auto, "auto"},
    {BlurMethod::Exact, "exact"},
    {BlurMethod::Fast, "fast"},
    {BlurMethod::Image, "image"},
}};

// Worst relative RMSE over σ = 1°, 2°, 4°, 8°, 16°, 32°, 60° on a 1024² sphere map and a
// 2048×1024 latlong, as bench_blur measured it (seed 7; docs/blur.md has the full table). The
// worst case of every fast tier is σ = 8°, where the working map is coarsest relative to σ
// before the 32-row minimum takes over.
const std::vector<BlurTier> kTiers = {
    {"fast-1.5", 1.5, 2.83e-3},
    {"fast-2", 2.0, 1.30e-3},
    {"fast-3", 3.0, 7.53e-4},
    {"exact", 6.0, 2.38e-4},
};
// Auto keeps a factor 2 between the measured error and --max-error: other environments than
// the benchmark's (sharper lobes, lobes at the rim) do worse.
constexpr double kAutoMargin = 2.0;
constexpr int kFastTier = 0;  // "fast" = fast-1.5, the cheapest

/// Geometry of a 2H × H latlong working map.
struct LatLongGrid {
    int width = 0, height = 0;
    std::vector<double> lat, cosLat, rowSolidAngle;

    explicit LatLongGrid(int h) : width(2 * h), height(h), lat(h), cosLat(h), rowSolidAngle(h) {
        const double dLon = 2.0 * kPi / width;
        for (int j = 0; j < h; ++j) {
            // v = 0.5 − lat/π (OpenEXR's latlong): row j spans lat from (0.5 − j/H)π down.
            const double top = (0.5 - double(j) / h) * kPi, bottom = (0.5 - double(j + 1) / h) * kPi;
            lat[j] = 0.5 * (top + bottom);
            cosLat[j] = std::cos(lat[j]);
            // ∫ cos φ dφ dλ over the texel: Δλ (sin top − sin bottom) = Δλ · 2 cos(mid) sin(h/2)
            rowSolidAngle[j] = dLon * 2.0 * std::cos(lat[j]) * std::sin(0.5 * kPi / h);
        }
    }
};

double texelAngleAtCentre(const Projection& proj) { return 1.0 / pixelsPerRadianAtCentre(proj); }

bool sameGeometry(const Projection& a, const Projection& b) {
    return a.layout() == b.layout() && a.width() == b.width() && a.height() == b.height();
}

/// Brute-force convolution of a latlong map with a kernel truncated at θmax. Every texel of
/// row i sees the same neighbourhood shifted in longitude, so the weights of a pair of rows
/// (i, j) form one symmetric circular filter along the row:
///   1 − cos γ = 2 sin²((φi − φj)/2) + cos φi cos φj · 2 sin²(mΔλ/2)   (no cancellation near γ = 0)
///   w_ij(m) = k(cos γ) · Ω_j.
/// With an alpha channel the colours must arrive premultiplied (premultiplied() before the
/// area reduction), so masked texels carry no weight.
Image convolveLatLong(const Image& src, const Kernel& kernel, double thetaMax, int threads,
                      const Reporter& reporter, const std::string& label, double* tapsOut) {
    const int H = src.height, W = src.width, C = src.channels;
    const LatLongGrid grid(H);
    const bool alpha = src.hasAlpha();
    const int aC = alpha ? C - 1 : -1;
    const double dLon = 2.0 * kPi / W;
    const double xMax = 2.0 * std::pow(std::sin(0.5 * std::min(thetaMax, kPi)), 2.0);  // 1 − cos θmax
    const bool wholeSphere = thetaMax >= kPi;

    // Rows padded by W/2 texels on each side (wrapped), colours premultiplied by alpha.
    const int P = W / 2;
    const size_t padLen = size_t(W + 2 * P) * C;
    std::vector<float> padded(size_t(H) * padLen);
    for (int j = 0; j < H; ++j) {
        float* row = padded.data() + size_t(j) * padLen;
        for (int x = 0; x < W + 2 * P; ++x) {
            const int sx = ((x - P) % W + W) % W;
            const float* s = src.at(sx, j);
            float* d = row + size_t(x) * C;
            for (int c = 0; c < C; ++c) d[c] = s[c];  // colours arrive premultiplied
        }
    }

    Image out(W, H, C, 0.0f);
    std::atomic<int> rowsDone{0};
    std::atomic<long long> tapsTotal{0};
    std::mutex reportMutex;
    parallelFor(H, 1, threads, [&](int i0, int i1) {
        std::vector<float> acc(size_t(W) * C), w(size_t(P) + 1);
        for (int i = i0; i < i1; ++i) {
            std::fill(acc.begin(), acc.end(), 0.0f);
            double wSum = 0.0;
            long long taps = 0;
            for (int j = 0; j < H; ++j) {
                const double sHalf = std::sin(0.5 * (grid.lat[i] - grid.lat[j]));
                const double xLat = 2.0 * sHalf * sHalf;
                if (!wholeSphere && xLat > xMax) continue;
                const double cc = grid.cosLat[i] * grid.cosLat[j];
                // Largest m with cc · 2 sin²(mΔλ/2) ≤ xMax − xLat.
                int M = P;
                if (!wholeSphere && cc > 0) {
                    const double q = (xMax - xLat) / (2.0 * cc);
                    if (q < 1.0) M = std::min(P, int(std::floor(2.0 * std::asin(std::sqrt(q)) / dLon)));
                }
                const double omega = grid.rowSolidAngle[j];
                double rowSum = 0.0;
                for (int m = 0; m <= M; ++m) {
                    const double sm = std::sin(0.5 * m * dLon);
                    const double x = xLat + cc * 2.0 * sm * sm;
                    const float wm = float(kernel.value(1.0 - x) * omega);
                    w[size_t(m)] = wm;
                    // m = W/2 is the antipode in longitude: one texel, not two.
                    rowSum += (m == 0 || m == P) ? wm : 2.0 * double(wm);
                }
                if (rowSum <= 0.0) continue;
                wSum += rowSum;
                const float* base = padded.data() + size_t(j) * padLen + size_t(P) * C;
                const int n = W * C;
                const float w0 = w[0];
                float* a = acc.data();
                for (int t = 0; t < n; ++t) a[t] += w0 * base[t];
                const int mPairs = M == P ? P - 1 : M;
                for (int m = 1; m <= mPairs; ++m) {
                    const float wm = w[size_t(m)];
                    if (wm == 0.0f) continue;
                    const float* lo = base - size_t(m) * C;
                    const float* hi = base + size_t(m) * C;
                    for (int t = 0; t < n; ++t) a[t] += wm * (lo[t] + hi[t]);
                }
                if (M == P && P > 0) {
                    const float wp = w[size_t(P)];
                    const float* hi = base + size_t(P) * C;
                    for (int t = 0; t < n; ++t) a[t] += wp * hi[t];
                }
                taps += (M == P) ? W : 2 * M + 1;
            }
            float* o = out.at(0, i);
            if (wSum > 0.0) {
                const float inv = float(1.0 / wSum);
                for (int x = 0; x < W; ++x) {
                    const float* s = acc.data() + size_t(x) * C;
                    float* d = o + size_t(x) * C;
                    if (alpha) {
                        const float cover = s[aC];
                        for (int c = 0; c < aC; ++c) d[c] = cover > 1e-12f * float(wSum) ? std::max(0.0f, s[c] / cover) : 0.0f;
                        d[aC] = std::clamp(cover * inv, 0.0f, 1.0f);
                    } else {
                        for (int c = 0; c < C; ++c) d[c] = std::max(0.0f, s[c] * inv);
                    }
                }
            }
            tapsTotal += taps * W;
            const int done = ++rowsDone;
            if (reporter.progress && (done % 8 == 0 || done == H)) {
                std::lock_guard<std::mutex> lock(reportMutex);
                reporter.step(label, double(done) / H);
            }
        }
    });
    if (tapsOut) *tapsOut = double(tapsTotal.load());
    return out;
}

/// The corner directions of texel row y's top edge (x = 0..W, continued past the map's edges).
void cornerRow(const Projection& proj, int y, std::vector<Vec3>& row) {
    for (int x = 0; x < int(row.size()); ++x) row[size_t(x)] = proj.pixelToDirExtended(Vec2(x, y));
}

/// Texel x's extents (chords, radians for a texel this small) along the image's x and y axes,
/// from the corner rows above and below it: the longer of its two sides along each.
Vec2 chordExtents(const std::vector<Vec3>& top, const std::vector<Vec3>& bottom, int x) {
    const size_t i = size_t(x);
    return Vec2(std::max(glm::length(top[i + 1] - top[i]), glm::length(bottom[i + 1] - bottom[i])),
                std::max(glm::length(bottom[i] - top[i]), glm::length(bottom[i + 1] - top[i + 1])));
}

/// Resamples the blurred working map to the destination, averaging bicubic samples over each
/// destination texel's footprint (so that a texel holds the mean over its area, as the
/// closed-form reference does, even where a sphere map's rim texels are long and thin).
Image resampleToDestination(const Image& work, const Projection& dstProj, int threads, size_t* negativeClamped) {
    const int W = dstProj.width(), H = dstProj.height(), C = work.channels;
    Image dst(W, H, C, 0.0f);
    const auto workProjection = makeProjection(Layout::LatLong, work.width, work.height);
    const Projection& workProj = **workProjection;  // a working map's size is a valid latlong's
    // The working map's bicubic read at a direction (across the seam and over the poles).
    const auto sampleWork = [&](const Vec3& d, float* out) {
        const auto p = workProj.dirToPixel(d);
        return p ? sampleBicubic(work, workProj, *p, out) : false;
    };
    const double workTexel = kPi / work.height;
    std::atomic<size_t> clampedTotal{0};
    if (dstProj.layout() == Layout::LatLong && H >= work.height) {
        // A latlong at least as fine as the working map: one sample per texel at its centre,
        // and the bicubic is separable with the same column weights on every row.
        const int Ww = work.width, Hw = work.height;
        std::vector<int> cols(size_t(W) * 4);
        std::vector<double> colW(size_t(W) * 4);
        for (int x = 0; x < W; ++x) {
            const double fx = (x + 0.5) / W * Ww - 0.5;
            const int x0 = int(std::floor(fx));
            cubicWeights(fx - x0, &colW[size_t(x) * 4]);
            for (int i = 0; i < 4; ++i) cols[size_t(x) * 4 + size_t(i)] = ((x0 - 1 + i) % Ww + Ww) % Ww;
        }
        parallelFor(H, 8, threads, [&](int y0, int y1) {
            size_t clamped = 0;
            for (int y = y0; y < y1; ++y) {
                const double fy = (y + 0.5) / H * Hw - 0.5;
                const int r0 = int(std::floor(fy));
                double wy[4];
                cubicWeights(fy - r0, wy);
                const float* rows[4];
                int shift[4];
                for (int j = 0; j < 4; ++j) {
                    int row = r0 - 1 + j;
                    shift[j] = 0;
                    // Over the pole: row −1 is row 0 half a turn away.
                    if (row < 0) row = -row - 1, shift[j] = Ww / 2;
                    else if (row >= Hw) row = 2 * Hw - row - 1, shift[j] = Ww / 2;
                    rows[j] = work.at(0, row);
                }
                for (int x = 0; x < W; ++x) {
                    double acc[4] = {0, 0, 0, 0};
                    for (int j = 0; j < 4; ++j)
                        for (int i = 0; i < 4; ++i) {
                            int col = cols[size_t(x) * 4 + size_t(i)] + shift[j];
                            if (col >= Ww) col -= Ww;
                            const float* p = rows[j] + size_t(col) * C;
                            const double w = wy[j] * colW[size_t(x) * 4 + size_t(i)];
                            for (int c = 0; c < C; ++c) acc[c] += w * p[c];
                        }
                    float* o = dst.at(x, y);
                    for (int c = 0; c < C; ++c) {
                        if (acc[c] < 0) acc[c] = 0, ++clamped;
                        o[c] = float(acc[c]);
                    }
                }
            }
            clampedTotal += clamped;
        });
        if (negativeClamped) *negativeClamped = clampedTotal;
        return dst;
    }
    parallelFor(H, 8, threads, [&](int y0, int y1) {
        size_t clamped = 0;
        float v[4];
        // Texel corner directions of the rows above and below (extended past the map's edges).
        std::vector<Vec3> top(size_t(W) + 1), bottom(size_t(W) + 1);
        cornerRow(dstProj, y0, top);
        for (int y = y0; y < y1; ++y) {
            cornerRow(dstProj, y + 1, bottom);
            for (int x = 0; x < W; ++x) {
                // A texel whose centre lies off the map may still overlap it (a sphere map's
                // rim): it holds the mean over its covered part, as texelSolidAngle counts it.
                const bool centreValid = dstProj.texelValid(x, y);
                if (!centreValid && !(dstProj.texelSolidAngle(x, y) > 0)) continue;
                // Texel extent (radians) along each image axis: one sample per working texel.
                const Vec2 e = chordExtents(top, bottom, x);
                const double ex = e.x, ey = e.y;
                const int minN = centreValid ? 1 : 4;
                const int nx = std::clamp(int(std::ceil(ex / workTexel)), minN, 16);
                const int ny = std::clamp(int(std::ceil(ey / workTexel)), minN, 16);
                double acc[4] = {0, 0, 0, 0}, wSum = 0;
                for (int j = 0; j < ny; ++j)
                    for (int i = 0; i < nx; ++i) {
                        const Vec2 q(x + (i + 0.5) / nx, y + (j + 0.5) / ny);
                        const auto d = dstProj.pixelToDir(q);
                        if (!d) continue;
                        const double w = (nx * ny == 1) ? 1.0 : dstProj.solidAngleDensity(q);
                        if (w <= 0) continue;
                        clamped += sampleWork(*d, v);
                        for (int ch = 0; ch < C; ++ch) acc[ch] += w * v[ch];
                        wSum += w;
                    }
                if (wSum <= 0) {
                    // A sliver of a rim texel that no sub-sample hit: its covered part touches the
                    // rim, where the map continues to the centre's extended direction.
                    clamped += sampleWork(dstProj.pixelToDirExtended(Vec2(x + 0.5, y + 0.5)), v);
                    for (int ch = 0; ch < C; ++ch) acc[ch] = v[ch];
                    wSum = 1.0;
                }
                float* o = dst.at(x, y);
                for (int ch = 0; ch < C; ++ch) o[ch] = float(acc[ch] / wSum);
            }
            std::swap(top, bottom);
        }
        clampedTotal += clamped;
    });
    if (negativeClamped) *negativeClamped = clampedTotal;
    return dst;
}

double defaultTail(const Kernel& kernel) { return kernel.type() == KernelType::Ggx ? 1e-3 : 1e-6; }

/// What blur will do for one kernel: copy, image, or a working map of some height.
struct Plan {
    enum Kind { Copy, ImageSpace, Work } kind = Work;
    const BlurTier* tier = nullptr;
    double texelsPerSigma = 0;
    int workHeight = 0;
};

Plan planFor(const Kernel& kernel, const Projection& srcProj, const Projection& dstProj, const BlurOptions& options) {
    Plan plan;
    if (options.method == BlurMethod::Image) {
        plan.kind = Plan::ImageSpace;
        return plan;
    }
    const double sigma = kernel.coreSigma();
    const double coarsest = std::max(texelAngleAtCentre(srcProj), texelAngleAtCentre(dstProj));
    // Narrower than a quarter texel of the coarser map: the response at its Nyquist frequency
    // is e^{−π²σ²/2} ≥ 0.73, i.e. nothing a resample does not do already.
    if (sigma < 0.25 * coarsest) {
        plan.kind = Plan::Copy;
        return plan;
    }
    int tierIndex = int(kTiers.size()) - 1;
    if (options.method == BlurMethod::Fast) tierIndex = kFastTier;
    if (options.method == BlurMethod::Auto) {
        for (size_t t = 0; t < kTiers.size(); ++t)
            if (kAutoMargin * kTiers[t].measuredError <= options.maxError) {
                tierIndex = int(t);
                break;
            }
    }
    plan.tier = &kTiers[size_t(tierIndex)];
    plan.texelsPerSigma = options.texelsPerSigma > 0 ? options.texelsPerSigma : plan.tier->texelsPerSigma;
    // Never finer than the source's own resolution at its best-sampled place: the data hold
    // nothing finer (a finer working map only repeats source texels).
    const double hCap = std::min(double(kMaxWorkHeight), std::ceil(kPi * pixelsPerRadianAtCentre(srcProj)));
    const double h = std::ceil(plan.texelsPerSigma * kPi / sigma);
    // exact also keeps at least 64 rows (2.8° texels) for the widest lobes.
    const double minH = plan.texelsPerSigma >= kTiers.back().texelsPerSigma ? 2.0 * kMinWorkHeight : double(kMinWorkHeight);
    plan.workHeight = int(std::clamp(h, minH, std::max(minH, hCap)));
    return plan;
}

/// The variance per axis (rad²) one splat reduction to a 2H × H working map adds: a tent of
/// half-width h = π/H, variance h²/6.
double splatVariance(int workHeight) {
    const double h = kPi / workHeight;
    return h * h / 6.0;
}

/// The kernel actually applied on the working map. The working texels hold tent-weighted
/// means (prefilterVariance per axis, from splatVariance of each reduction that made them), so
/// a Gaussian is narrowed by that variance to land on the requested one (variances of
/// Gaussian-like filters add): 1/κ' = 1/κ − prefilterVariance, at most halved.
std::unique_ptr<Kernel> workingKernel(const Kernel& kernel, double prefilterVariance) {
    if (kernel.type() != KernelType::Gaussian) return nullptr;
    const double var = 1.0 / kernel.coreKappa();
    const double corrected = std::max(0.5 * var, var - prefilterVariance);
    return makeGaussianKernel(1.0 / corrected);
}

/// The longitude tent's half-width in columns of working row `row` (of H): one row's angle h
/// on the sphere, i.e. 1/cos φ columns (at most H).
double tentColumns(int row, int H) {
    return std::min(double(H), 1.0 / std::max(1e-9, std::cos((0.5 - (row + 0.5) / H) * kPi)));
}

/// reduceTo's splat for a latlong source, with the same sums: every position and weight of a
/// sub-sample follows from its row and column in closed form (a latlong texel's centre, corners
/// and solid angle depend on its row alone, and the working map shares its longitudes), so no
/// direction is computed. Each working row gathers the source rows that reach it, in source
/// order, on its own thread: rows in parallel, and the result does not depend on the thread
/// count. Adds into acc (W·H·C) and wAcc (W·H).
void splatLatLong(const Image& src, int H, int threads, std::vector<double>& acc, std::vector<double>& wAcc) {
    const int W = 2 * H, C = src.channels, SW = src.width, SH = src.height;
    const double h = kPi / H;
    // The source's sub-rows: sub-row j of source row y, its position in working-map rows, the
    // sub-samples per texel along x and the weight of each (Ω · density share).
    struct SubRow {
        int y, nx;
        double uy, w;
    };
    std::vector<SubRow> subRows;
    const double chordX = 2.0 * std::sin(kPi / SW), ey = 2.0 * std::sin(kPi / (2.0 * SH));
    for (int y = 0; y < SH; ++y) {
        const double top = (0.5 - double(y) / SH) * kPi, bottom = (0.5 - double(y + 1) / SH) * kPi;
        const double omega = (2 * kPi / SW) * (std::sin(top) - std::sin(bottom));
        if (!(omega > 0)) continue;
        // The texel's corner chords (as reduceTo measures them): along the parallel nearer the
        // equator, and along a meridian.
        const double ex = chordX * std::max(std::cos(top), std::cos(bottom));
        const int nx = std::clamp(int(std::ceil(ex / h)), 1, 32);
        const int ny = std::clamp(int(std::ceil(ey / h)), 1, 32);
        if (nx * ny == 1) {
            subRows.push_back({y, 1, (y + 0.5) * H / SH, omega});
            continue;
        }
        // Sub-sample weights ∝ the solid-angle density, cos(latitude), normalised over the texel.
        std::vector<double> dens(static_cast<size_t>(ny));
        double sum = 0;
        for (int j = 0; j < ny; ++j) sum += dens[size_t(j)] = std::cos((0.5 - (y + (j + 0.5) / ny) / SH) * kPi);
        for (int j = 0; j < ny; ++j)
            if (dens[size_t(j)] > 0) subRows.push_back({y, nx, (y + (j + 0.5) / ny) * H / SH, omega * dens[size_t(j)] / (nx * sum)});
    }
    // Which sub-rows reach each working row, with the latitude tent's weight and the half-turn
    // shift of rows reflected over a pole; in source order.
    struct Entry {
        int sub;
        double wy;
        int shift;
    };
    std::vector<std::vector<Entry>> entries(static_cast<size_t>(H));
    for (size_t k = 0; k < subRows.size(); ++k) {
        const double fy = subRows[k].uy - 0.5;
        const int y0 = int(std::floor(fy));
        const double ay = fy - y0;
        for (int j = 0; j < 2; ++j) {
            int row = y0 + j, shift = 0;
            if (row < 0) row = -row - 1, shift = H;
            else if (row >= H) row = 2 * H - row - 1, shift = H;
            const double wy = j ? ay : 1.0 - ay;
            if (wy > 0) entries[size_t(row)].push_back({int(k), wy, shift});
        }
    }
    parallelFor(H, 1, threads, [&](int r0, int r1) {
        std::vector<double> tab;
        std::vector<int> first;
        for (int row = r0; row < r1; ++row) {
            const double r = tentColumns(row, H);
            double* rowAcc = acc.data() + size_t(row) * W * C;
            double* rowW = wAcc.data() + size_t(row) * W;
            // Longitude tent of each source column (one sub-sample per texel), normalised:
            // columns first[x] ... first[x] + span − 1.
            const int span = int(std::floor(2 * r)) + 2;
            bool tabled = false;
            const auto splat = [&](double base, int shift, const float* v, const double* weights, int c0, int n) {
                for (int k = 0; k < n; ++k) {
                    const double w = base * weights[k];
                    if (w <= 0) continue;
                    const int col = (((c0 + k + shift) % W) + W) % W;
                    rowW[col] += w;
                    for (int ch = 0; ch < C; ++ch) rowAcc[size_t(col) * C + size_t(ch)] += w * v[ch];
                }
            };
            std::vector<double> one(static_cast<size_t>(span));
            // The one-sample source rows share the tent table: their weighted sum is splatted
            // once (one sum per pole shift), not each row apart.
            std::vector<double> sum[2];
            double sumW[2] = {0, 0};
            for (const Entry& e : entries[size_t(row)]) {
                const SubRow& sr = subRows[size_t(e.sub)];
                const float* line = src.pixels.data() + size_t(sr.y) * SW * C;
                const double base = sr.w * e.wy;
                if (sr.nx == 1) {
                    std::vector<double>& acc1 = sum[e.shift ? 1 : 0];
                    if (acc1.empty()) acc1.assign(size_t(SW) * C, 0.0);
                    for (size_t i = 0; i < size_t(SW) * C; ++i) acc1[i] += base * line[i];
                    sumW[e.shift ? 1 : 0] += base;
                    continue;
                }
                for (int x = 0; x < SW; ++x)
                    for (int i = 0; i < sr.nx; ++i) {
                        const double fx = (x + (i + 0.5) / sr.nx) * W / SW - 0.5;
                        const int c0 = int(std::ceil(fx - r)), c1 = int(std::floor(fx + r));
                        double cSum = 0;
                        int n = 0;
                        for (int c = c0; c <= c1 && n < span; ++c, ++n) cSum += one[size_t(n)] = std::max(0.0, 1.0 - std::abs(c - fx) / r);
                        if (!(cSum > 0)) continue;
                        for (int k = 0; k < n; ++k) one[size_t(k)] /= cSum;
                        splat(base, e.shift, line + size_t(x) * C, one.data(), c0, n);
                    }
            }
            for (int half = 0; half < 2; ++half) {
                if (sum[half].empty()) continue;
                if (!tabled) {
                    tab.assign(size_t(SW) * span, 0.0);
                    first.resize(size_t(SW));
                    for (int x = 0; x < SW; ++x) {
                        const double fx = (x + 0.5) * W / SW - 0.5;
                        const int c0 = int(std::ceil(fx - r)), c1 = int(std::floor(fx + r));
                        double cSum = 0;
                        for (int c = c0; c <= c1; ++c) cSum += std::max(0.0, 1.0 - std::abs(c - fx) / r);
                        first[size_t(x)] = c0;
                        for (int c = c0; c <= c1 && c - c0 < span; ++c)
                            tab[size_t(x) * span + size_t(c - c0)] = cSum > 0 ? std::max(0.0, 1.0 - std::abs(c - fx) / r) / cSum : 0.0;
                    }
                    tabled = true;
                }
                const int shift = half ? H : 0;
                for (int x = 0; x < SW; ++x) {
                    const double* weights = tab.data() + size_t(x) * span;
                    const double* v = sum[half].data() + size_t(x) * C;
                    for (int k = 0; k < span; ++k) {
                        const double t = weights[k];
                        if (t <= 0) continue;
                        const int col = (((first[size_t(x)] + k + shift) % W) + W) % W;
                        rowW[col] += sumW[half] * t;
                        for (int ch = 0; ch < C; ++ch) rowAcc[size_t(col) * C + size_t(ch)] += t * v[ch];
                    }
                }
            }
        }
    });
}

/// Reduces any map to the 2H × H latlong working map by splatting: every source texel is
/// cut into sub-samples finer than a working texel (each carrying its share of the texel's
/// solid angle and the texel's own value), and each sub-sample is spread over the 4 nearest
/// working texels with bilinear (tent) weights. Nothing is interpolated, so all of a texel's
/// flux lands in the working map, and the tent keeps its centroid: a sun smaller than a
/// working texel stays where it is (a box reduction would move it to the texel centre).
/// Working texel = Σ w·Ω·L / Σ w·Ω (a constant stays constant); texels no sub-sample reached
/// (only where the source is much coarser) take a bilinear sample of the source.
Result<Image> reduceTo(const Image& src, const Projection& srcProj, int workHeight, int threads) {
    const int H = workHeight, W = 2 * H, C = src.channels;
    auto proj = makeProjection(Layout::LatLong, W, H);
    if (!proj) return proj.status();
    const double h = kPi / H;
    std::vector<double> acc(size_t(W) * H * C, 0.0), wAcc(size_t(W) * H, 0.0);
    if (srcProj.layout() == Layout::LatLong) {
        splatLatLong(src, H, threads, acc, wAcc);
    } else {
        const int SW = src.width, SH = src.height;
        // Sub-sample directions and weights are computed in parallel per source row band, the
        // splats added serially in row order (the result does not depend on the thread count).
        struct Sample {
            Vec2 uv;  // working-map pixel position
            double w;
            int x, y;  // source texel
        };
        const int band = 16;
        std::vector<std::vector<Sample>> bands(size_t((SH + band - 1) / band));
        parallelFor(int(bands.size()), 1, threads, [&](int b0, int b1) {
            for (int b = b0; b < b1; ++b) {
                auto& out = bands[size_t(b)];
                const int y0 = b * band, y1 = std::min(SH, y0 + band);
                std::vector<Vec3> top(size_t(SW) + 1), bottom(size_t(SW) + 1);
                cornerRow(srcProj, y0, top);
                for (int y = y0; y < y1; ++y) {
                    cornerRow(srcProj, y + 1, bottom);
                    for (int x = 0; x < SW; ++x) {
                        const double omega = srcProj.texelSolidAngle(x, y);
                        if (!(omega > 0)) continue;
                        const Vec2 e = chordExtents(top, bottom, x);
                        const double ex = e.x, ey = e.y;
                        // Sub-samples no further apart than a working texel: the tent splat
                        // then leaves no gaps.
                        const int nx = std::clamp(int(std::ceil(ex / h)), 1, 32);
                        const int ny = std::clamp(int(std::ceil(ey / h)), 1, 32);
                        const size_t first = out.size();
                        double wSum = 0;
                        for (int j = 0; j < ny; ++j)
                            for (int i = 0; i < nx; ++i) {
                                const Vec2 q(x + (i + 0.5) / nx, y + (j + 0.5) / ny);
                                const auto d = srcProj.pixelToDir(q);
                                if (!d) continue;
                                const double w = nx * ny == 1 ? 1.0 : srcProj.solidAngleDensity(q);
                                if (!(w > 0)) continue;
                                const auto uv = (*proj)->dirToPixel(*d);
                                if (!uv) continue;
                                out.push_back({*uv, w, x, y});
                                wSum += w;
                            }
                        if (out.size() == first) {
                            // A rim sliver whose sub-samples all missed: its centre, continued.
                            const auto uv = (*proj)->dirToPixel(srcProj.pixelToDirExtended(Vec2(x + 0.5, y + 0.5)));
                            if (uv) out.push_back({*uv, 1.0, x, y});
                            wSum = 1.0;
                        }
                        for (size_t k = first; k < out.size(); ++k) out[k].w *= omega / wSum;
                    }
                    std::swap(top, bottom);
                }
            }
        });
        // Latitude tent: half-width one row. Longitude tent: half-width one row's angle h too,
        // i.e. 1/cos φ columns, so the tent is the same on the sphere everywhere (variance h²/6 per
        // axis, which workingKernel takes off the Gaussian) instead of narrowing toward the poles.
        std::vector<double> colW;
        for (const auto& samples : bands) {
            for (const Sample& sm : samples) {
                const float* v = src.at(sm.x, sm.y);
                const double fy = sm.uv.y - 0.5;
                const int y0 = int(std::floor(fy));
                const double ay = fy - y0;
                for (int j = 0; j < 2; ++j) {
                    int row = y0 + j, shift = 0;
                    // Over the pole: row −1 is row 0 half a turn away.
                    if (row < 0) row = -row - 1, shift = H;
                    else if (row >= H) row = 2 * H - row - 1, shift = H;
                    const double wy = j ? ay : 1.0 - ay;
                    if (wy <= 0) continue;
                    const double r = tentColumns(row, H);
                    const double fx = sm.uv.x - 0.5;
                    const int c0 = int(std::ceil(fx - r)), c1 = int(std::floor(fx + r));
                    colW.clear();
                    double cSum = 0;
                    for (int c = c0; c <= c1; ++c) {
                        const double t = std::max(0.0, 1.0 - std::abs(c - fx) / r);
                        colW.push_back(t);
                        cSum += t;
                    }
                    if (!(cSum > 0)) continue;
                    for (int c = c0; c <= c1; ++c) {
                        const double w = sm.w * wy * colW[size_t(c - c0)] / cSum;
                        if (w <= 0) continue;
                        const int col = (((c + shift) % W) + W) % W;
                        const size_t k = size_t(row) * W + size_t(col);
                        wAcc[k] += w;
                        for (int ch = 0; ch < C; ++ch) acc[k * C + size_t(ch)] += w * v[ch];
                    }
                }
            }
        }
    }
    Image work(W, H, C, 0.0f);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const size_t k = size_t(y) * W + size_t(x);
            float* o = work.at(x, y);
            if (wAcc[k] > 0) {
                for (int c = 0; c < C; ++c) o[c] = float(acc[k * C + size_t(c)] / wAcc[k]);
            } else if (const auto p = srcProj.dirToPixel((*proj)->pixelToDirExtended(Vec2(x + 0.5, y + 0.5)))) {
                sampleAt(src, srcProj, *p, Filter::Bilinear, o);
            }
        }
    return work;
}

Result<Image> copyTo(const Image& src, const Projection& srcProj, const Projection& dstProj, int threads) {
    if (sameGeometry(srcProj, dstProj)) return src;
    ResampleOptions ro;
    ro.filter = Filter::Area;
    ro.threads = threads;
    return resample(src, srcProj, dstProj, ro);
}

/// Colours × alpha, so that the area reduction and the convolution average only covered
/// texels; a copy without alpha is returned as it is.
Image premultiplied(const Image& src) {
    if (!src.hasAlpha()) return src;
    Image out = src;
    const int C = out.channels, aC = C - 1;
    for (size_t i = 0; i < out.pixelCount(); ++i) {
        float* v = out.pixels.data() + i * size_t(C);
        for (int c = 0; c < aC; ++c) v[c] *= v[aC];
    }
    return out;
}

/// ∫ L dω per channel with the projection's texel solid angles.
std::vector<double> fluxOf(const Image& img, const Projection& proj) {
    std::vector<double> f(size_t(img.channels), 0.0);
    // A latlong texel's solid angle depends on its row alone: one per row (not a sine pair per
    // texel), the row's values summed first.
    const bool rowConstant = proj.layout() == Layout::LatLong;
    std::vector<double> row(size_t(img.channels));
    for (int y = 0; y < img.height; ++y) {
        if (rowConstant) {
            const double w = proj.texelSolidAngle(0, y);
            if (!(w > 0)) continue;
            std::fill(row.begin(), row.end(), 0.0);
            for (int x = 0; x < img.width; ++x) {
                const float* v = img.at(x, y);
                for (int c = 0; c < img.channels; ++c) row[size_t(c)] += v[c];
            }
            for (int c = 0; c < img.channels; ++c) f[size_t(c)] += w * row[size_t(c)];
            continue;
        }
        for (int x = 0; x < img.width; ++x) {
            const double w = proj.texelSolidAngle(x, y);
            if (w <= 0) continue;
            const float* v = img.at(x, y);
            for (int c = 0; c < img.channels; ++c) f[size_t(c)] += w * v[c];
        }
    }
    return f;
}

Status checkInput(const Image& src, const Projection& srcProj) {
    if (src.empty() || src.channels < 1 || src.channels > 4)
        return Status::error("blur: the source image is empty or has an unsupported channel count");
    if (src.width != srcProj.width() || src.height != srcProj.height())
        return Status::error("blur: the source image size does not match its projection");
    const BadPixelCounts bad = countBadPixels(src);
    if (bad.total() > 0)
        return Status::error("blur: the source has " + std::to_string(bad.nan) + " NaN and " + std::to_string(bad.inf) +
                             " Inf values; apply a bad-pixel policy first");
    return {};
}

/// One level from an already reduced working map.
Result<Image> blurFromWork(const Image& work, double prefilterVariance, const Kernel& kernel, const Plan& plan,
                           const Projection& dstProj, const BlurOptions& options, BlurStats* stats,
                           const std::vector<double>* sourceFlux) {
    const auto corrected = workingKernel(kernel, prefilterVariance);
    const Kernel& applied = corrected ? *corrected : kernel;
    const double tail = options.tail > 0 ? options.tail : defaultTail(kernel);
    const double thetaMax = applied.truncationAngle(tail);
    double taps = 0;
    Image blurred = convolveLatLong(work, applied, thetaMax, options.threads, options.reporter, options.label, &taps);
    size_t clamped = 0;
    Image out = resampleToDestination(blurred, dstProj, options.threads, &clamped);
    if (sourceFlux && !out.hasAlpha()) {
        // The convolution conserves flux; the two resamples around it (area reduction, bicubic
        // back) lose up to 5e-4 of it at a sphere map's rim. One factor per channel restores it.
        const std::vector<double> f = fluxOf(out, dstProj);
        for (int c = 0; c < out.channels; ++c) {
            if (!(f[size_t(c)] > 0) || !((*sourceFlux)[size_t(c)] > 0)) continue;
            const float k = float((*sourceFlux)[size_t(c)] / f[size_t(c)]);
            for (size_t i = size_t(c); i < out.pixels.size(); i += size_t(out.channels)) out.pixels[i] *= k;
        }
    }
    if (stats) {
        stats->tier = plan.tier ? plan.tier->name : "custom";
        stats->workHeight = plan.workHeight;
        stats->texelsPerSigma = plan.texelsPerSigma;
        stats->truncationDeg = thetaMax * 180.0 / kPi;
        stats->taps = taps;
        stats->negativeClamped = clamped;
    }
    return out;
}

/// The lecture's method blurs the image it shows: the map in the output layout (a sphere map).
/// So a source in another layout or size is converted first (area filter) and that image is
/// blurred; blurring the source's pixels and converting after would blur a latlong's stretched
/// polar rows by a fraction of the angle its equator gets, and is not what the lecture computes.
Result<Image> blurImageMethod(const Image& src, const Projection& srcProj, const Kernel& kernel, const Projection& dstProj,
                              const BlurOptions& options, BlurStats* stats) {
    Image converted;
    const Image* image = &src;
    if (!sameGeometry(srcProj, dstProj)) {
        ResampleOptions ro;
        ro.filter = Filter::Area;
        ro.threads = options.threads;
        ro.reporter = options.reporter;
        auto r = resample(src, srcProj, dstProj, ro);
        if (!r) return r;
        converted = std::move(*r);
        image = &converted;
    }
    const double sigmaPx = options.imageSigmaPx > 0 ? options.imageSigmaPx : kernel.coreSigma() * pixelsPerRadianAtCentre(dstProj);
    auto blurred = blurImageSpace(*image, dstProj, sigmaPx);
    if (!blurred) return blurred;
    if (stats) {
        *stats = BlurStats{};
        stats->tier = "image";
    }
    return blurred;
}

} // namespace

std::optional<BlurMethod> parseBlurMethod(std::string_view name) {
    for (const auto& e : kMethods)
        if (e.name == name) return e.method;
    if (name == "lecture") return BlurMethod::Image;
    return std::nullopt;
}

std::string_view blurMethodName(BlurMethod method) {
    for (const auto& e : kMethods)
        if (e.method == method) return e.name;
    return "unknown";
}

std::string blurMethodList() {
    std::string s;
    for (const auto& e : kMethods) s += (s.empty() ? "" : ", ") + std::string(e.name);
    return s;
}

const std::vector<BlurTier>& blurTiers() { return kTiers; }

double pixelsPerRadianAtCentre(const Projection& proj) {
    // √(px² per sr) at the image centre: N/4 for an N² sphere map, H/π for a latlong.
    Vec2 centre(0.5 * proj.width(), 0.5 * proj.height());
    double density = proj.solidAngleDensity(centre);
    if (!(density > 0)) {
        // A cross's centre texel is a face centre; other layouts: search the first valid texel.
        for (int y = 0; y < proj.height() && !(density > 0); ++y)
            for (int x = 0; x < proj.width(); ++x)
                if (proj.texelValid(x, y)) {
                    density = proj.solidAngleDensity(Vec2(x + 0.5, y + 0.5));
                    if (density > 0) break;
                }
    }
    return density > 0 ? 1.0 / std::sqrt(density) : 1.0;
}

Result<Image> blurImageSpace(const Image& src, const Projection& proj, double sigmaPx) {
    if (src.empty() || src.channels < 1 || src.channels > 4)
        return Status::error("blur: the source image is empty or has an unsupported channel count");
    if (!(sigmaPx > 0) || !std::isfinite(sigmaPx)) return Status::error("blur: the image σ must be a positive number of pixels");
    cv::Mat in(src.height, src.width, CV_32FC(src.channels), const_cast<float*>(src.pixels.data()));
    Image out(src.width, src.height, src.channels, 0.0f);
    cv::Mat dst(out.height, out.width, CV_32FC(out.channels), out.pixels.data());
    // The lecture's filter: a 2-D Gaussian of the image, ±4σ taps, reflected border.
    const int radius = std::max(1, int(std::ceil(4.0 * sigmaPx)));
    cv::GaussianBlur(in, dst, cv::Size(2 * radius + 1, 2 * radius + 1), sigmaPx, sigmaPx, cv::BORDER_REFLECT_101);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            if (!proj.texelValid(x, y))
                for (int c = 0; c < out.channels; ++c) out.at(x, y)[c] = 0.0f;
    return out;
}

Result<Image> blur(const Image& src, const Projection& srcProj, const Kernel& kernel, const Projection& dstProj,
                   const BlurOptions& options, BlurStats* stats) {
    if (Status s = checkInput(src, srcProj); !s) return s;
    const Plan plan = planFor(kernel, srcProj, dstProj, options);
    if (stats) *stats = BlurStats{};
    if (plan.kind == Plan::ImageSpace) return blurImageMethod(src, srcProj, kernel, dstProj, options, stats);
    if (plan.kind == Plan::Copy) {
        if (stats) stats->tier = "copy";
        return copyTo(src, srcProj, dstProj, options.threads);
    }
    auto work = reduceTo(src.hasAlpha() ? premultiplied(src) : src, srcProj, plan.workHeight, options.threads);
    if (!work) return work.status();
    const std::vector<double> sourceFlux = fluxOf(src, srcProj);
    return blurFromWork(*work, splatVariance(plan.workHeight), kernel, plan, dstProj, options, stats, &sourceFlux);
}

Result<std::vector<Image>> blurChain(const Image& src, const Projection& srcProj,
                                     const std::vector<std::unique_ptr<Kernel>>& kernels, const Projection& dstProj,
                                     const BlurOptions& options, std::vector<BlurStats>* stats) {
    if (Status s = checkInput(src, srcProj); !s) return s;
    std::vector<Plan> plans;
    for (const auto& k : kernels) plans.push_back(planFor(*k, srcProj, dstProj, options));
    // Reduced sources by working height, shared by every level of that height; a coarser one
    // is reduced from a much finer one when there is one (cheaper than from the input).
    struct Reduced {
        Image image;
        double variance;  ///< prefilter variance per axis its reductions added
    };
    std::map<int, Reduced, std::greater<int>> reduced;
    const std::vector<double> sourceFlux = fluxOf(src, srcProj);
    Image premul;
    std::vector<Image> levels(kernels.size());
    if (stats) stats->assign(kernels.size(), BlurStats{});
    for (size_t l = 0; l < kernels.size(); ++l) {
        BlurOptions lo = options;
        lo.label = "level " + std::to_string(l + 1) + "/" + std::to_string(kernels.size());
        BlurStats* st = stats ? &(*stats)[l] : nullptr;
        const Plan& plan = plans[l];
        if (plan.kind == Plan::ImageSpace) {
            auto r = blurImageMethod(src, srcProj, *kernels[l], dstProj, lo, st);
            if (!r) return r.status();
            levels[l] = std::move(*r);
            continue;
        }
        if (plan.kind == Plan::Copy) {
            auto r = copyTo(src, srcProj, dstProj, options.threads);
            if (!r) return r.status();
            if (st) st->tier = "copy";
            levels[l] = std::move(*r);
            continue;
        }
        if (!reduced.count(plan.workHeight)) {
            // The coarsest reduced map at least 4× as fine serves as the source (its own texels
            // are then small against the new ones), else the input.
            const Reduced* from = nullptr;
            for (const auto& [h, red] : reduced)
                if (h >= 4 * plan.workHeight) from = &red;
            Result<Image> r = Status::error("");
            double variance = splatVariance(plan.workHeight);
            if (from) {
                auto fromProj = makeProjection(Layout::LatLong, from->image.width, from->image.height);
                if (!fromProj) return fromProj.status();
                r = reduceTo(from->image, **fromProj, plan.workHeight, options.threads);
                variance += from->variance;
            } else {
                if (src.hasAlpha() && premul.empty()) premul = premultiplied(src);
                r = reduceTo(src.hasAlpha() ? premul : src, srcProj, plan.workHeight, options.threads);
            }
            if (!r) return r.status();
            reduced.emplace(plan.workHeight, Reduced{std::move(*r), variance});
        }
        const Reduced& red = reduced.at(plan.workHeight);
        auto r = blurFromWork(red.image, red.variance, *kernels[l], plan, dstProj, lo, st, &sourceFlux);
        if (!r) return r.status();
        levels[l] = std::move(*r);
    }
    return levels;
}

std::vector<std::unique_ptr<Kernel>> roughnessSchedule(int levels) {
    std::vector<std::unique_ptr<Kernel>> out;
    for (int l = 0; l < levels; ++l) {
        const double r = levels > 1 ? double(l) / (levels - 1) : 0.0;
        out.push_back(makeGgxKernel(std::max(1e-4, r * r)));
    }
    return out;
}

std::optional<std::string> levelPath(const std::string& pattern, int level) {
    // Exactly one conversion: %d, %i or %0Nd; "%%" is a literal percent.
    size_t pos = std::string::npos;
    for (size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            ++i;
            continue;
        }
        if (pos != std::string::npos) return std::nullopt;
        pos = i;
    }
    if (pos == std::string::npos) return std::nullopt;
    size_t end = pos + 1;
    while (end < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[end]))) ++end;
    if (end >= pattern.size() || (pattern[end] != 'd' && pattern[end] != 'i')) return std::nullopt;
    const std::string spec = pattern.substr(pos, end - pos + 1);
    if (spec.size() > 2 && spec[1] != '0') return std::nullopt;
    // The width of "%0Nd" (0 for "%d"), applied by hand.
    const int width = spec.size() > 2 ? std::atoi(spec.c_str() + 1) : 0;
    std::string buf = std::to_string(level);
    if (int(buf.size()) < width) buf.insert(0, size_t(width) - buf.size(), '0');
    std::string out;
    for (size_t i = 0; i < pattern.size(); ++i) {
        if (i == pos) {
            out += buf;
            i = end;
            continue;
        }
        if (pattern[i] == '%' && i + 1 < pattern.size() && pattern[i + 1] == '%') {
            out += '%';
            ++i;
            continue;
        }
        out += pattern[i];
    }
    return out;
}

} // namespace sphmap
