// Point reads of a map (sampling.h): nearest, bilinear, bicubic, reading across charts through
// the projection.
#include "sampling.h"

#include <algorithm>
#include <cmath>

namespace sphmap {

namespace {
constexpr int kMaxChannels = 4;
}  // namespace

void sampleNearest(const Image& src, const Projection& proj, const Vec2& p, float* out) {
    const int x = std::clamp(int(std::floor(p.x)), 0, src.width - 1);
    const int y = std::clamp(int(std::floor(p.y)), 0, src.height - 1);
    const float* v = fetchTexel(src, proj, proj.chartAt(p), x, y);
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
        v00 = fetchTexel(src, proj, chart, x0, y0);
        v10 = fetchTexel(src, proj, chart, x0 + 1, y0);
        v01 = fetchTexel(src, proj, chart, x0, y0 + 1);
        v11 = fetchTexel(src, proj, chart, x0 + 1, y0 + 1);
    }
    for (int c = 0; c < nc; ++c) {
        const float top = v00[c] + ax * (v10[c] - v00[c]);
        const float bot = v01[c] + ax * (v11[c] - v01[c]);
        out[c] = top + ay * (bot - top);
    }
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
            const float* v = direct ? row + i * nc : fetchTexel(src, proj, chart, x0 - 1 + i, y0 - 1 + j);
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

} // namespace sphmap
