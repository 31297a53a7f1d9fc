// Merging brackets synthesised from a real HDR with a known response (sRGB), exposure times and
// 8-bit quantisation back into that HDR; a shifted bracket is caught and, with align, fixed.
// The HDR: Blender's studio (tests/data/hdri/studio.exr, 1024×512); MergeFullSize runs the same
// on Poly Haven's studio (the bounds' origin), which measures alike: median 0.32 % vs 0.30 % here,
// p99 0.91 % vs 0.92 %, calibrated median 1.2 % vs 0.98 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sphmap/io.h"
#include "sphmap/merge.h"
#include "test_support.h"

using namespace sphmap;

namespace {

double srgbEncode(double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055; }

struct Scene {
    Image hdr;                   // radiance (times 1 s)
    std::vector<double> times;
    std::vector<Image> brackets; // codes / 255
};

const std::string kHdr = test::testData("hdri/studio.exr");

// Brackets 2 stops apart around a scale that puts the median at 0.18 in the middle exposure.
Scene makeScene(int shiftX = 0, int shiftY = 0, const std::string& path = kHdr) {
    Scene s;
    auto in = readImage(path);
    if (!in.ok()) {  // an empty scene: the merge then fails, and the test with it (not a crash)
        ADD_FAILURE() << in.message();
        return s;
    }
    s.hdr = in->image;
    std::vector<float> lum;
    for (size_t i = 0; i < s.hdr.pixelCount(); i += 7) lum.push_back(s.hdr.pixels[3 * i + 1]);
    std::nth_element(lum.begin(), lum.begin() + long(lum.size() / 2), lum.end());
    const double k = 0.18 / std::max(1e-6f, lum[lum.size() / 2]);
    for (auto& v : s.hdr.pixels) v = float(v * k);
    s.times = {1.0 / 16, 1.0 / 4, 1.0, 4.0, 16.0};
    for (size_t b = 0; b < s.times.size(); ++b) {
        Image img(s.hdr.width, s.hdr.height, 3);
        const int dx = b == 3 ? shiftX : 0, dy = b == 3 ? shiftY : 0;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x) {
                const int sx = std::clamp(x - dx, 0, img.width - 1), sy = std::clamp(y - dy, 0, img.height - 1);
                for (int c = 0; c < 3; ++c) {
                    const double e = std::clamp(s.hdr.at(sx, sy)[c] * s.times[b], 0.0, 1.0);
                    img.at(x, y)[c] = float(std::lround(255 * srgbEncode(e)) / 255.0);
                }
            }
        s.brackets.push_back(std::move(img));
    }
    return s;
}

struct Errors {
    double median = 0, p99 = 0;
    size_t count = 0;
};

// Relative error per pixel and channel, where the scene is within the brackets' range (some
// bracket exposes it between codes 8 and 247) and away from the 8 px border.
Errors relativeErrors(const Image& merged, const Scene& s, double scale = 1.0) {
    std::vector<double> e;
    for (int y = 8; y < merged.height - 8; ++y)
        for (int x = 8; x < merged.width - 8; ++x)
            for (int c = 0; c < 3; ++c) {
                const double truth = s.hdr.at(x, y)[c];
                const double lo = 8 / 255.0, hi = 247 / 255.0;
                bool exposed = false;
                for (double t : s.times) {
                    const double v = srgbEncode(std::clamp(truth * t, 0.0, 1.0));
                    exposed |= v > lo && v < hi;
                }
                if (!exposed || truth <= 0) continue;
                e.push_back(std::abs(merged.at(x, y)[c] * scale - truth) / truth);
            }
    Errors r;
    r.count = e.size();
    if (e.empty()) return r;
    std::sort(e.begin(), e.end());
    r.median = e[e.size() / 2];
    r.p99 = e[e.size() * 99 / 100];
    return r;
}

void srgbBracketsMergeBack(const std::string& path) {
    const Scene s = makeScene(0, 0, path);
    auto m = mergeBrackets(s.brackets, s.times);
    ASSERT_TRUE(m.ok()) << m.message();
    EXPECT_EQ(m->misaligned, 0);
    for (float v : m->hdr.pixels) ASSERT_TRUE(std::isfinite(v) && v >= 0);
    const Errors e = relativeErrors(m->hdr, s);
    std::printf("sRGB response: median relative error %.4f, p99 %.4f over %zu values; %zu unexposed pixels\n", e.median,
                e.p99, e.count, m->unexposed);
    // 8-bit sRGB quantisation: half a code is ±1 % of the linear value at mid-grey and up to
    // ±6 % near code 8; the hat-weighted average over 2–3 usable brackets shrinks that.
    EXPECT_LT(e.median, 0.005);
    EXPECT_LT(e.p99, 0.03);
    EXPECT_GT(e.count, s.hdr.pixelCount());
}

void calibratedResponseComesClose(const std::string& path) {
    const Scene s = makeScene(0, 0, path);
    MergeOptions o;
    o.response = CameraResponse::Calibrate;
    auto m = mergeBrackets(s.brackets, s.times, o);
    ASSERT_TRUE(m.ok()) << m.message();
    for (float v : m->hdr.pixels) ASSERT_TRUE(std::isfinite(v) && v >= 0);
    // The calibration fixes the curve up to a scale (pinned at code 118); take the median ratio.
    std::vector<double> ratio;
    for (size_t i = 0; i < m->hdr.pixels.size(); i += 13)
        if (s.hdr.pixels[i] > 0.01 && m->hdr.pixels[i] > 0) ratio.push_back(s.hdr.pixels[i] / m->hdr.pixels[i]);
    std::nth_element(ratio.begin(), ratio.begin() + long(ratio.size() / 2), ratio.end());
    const Errors e = relativeErrors(m->hdr, s, ratio[ratio.size() / 2]);
    std::printf("calibrated response: median relative error %.4f, p99 %.4f (scale %.3f)\n", e.median, e.p99,
                ratio[ratio.size() / 2]);
    // Debevec & Malik's smoothness-regularised curve from 200 samples is not the exact sRGB
    // curve: measured 1.2 % median, 3 % p99; 4 % leaves room for OpenCV's sampling.
    EXPECT_LT(e.median, 0.04);
}

void shiftedBracketIsCaughtAndAligned(const std::string& path) {
    const Scene s = makeScene(6, -4, path);
    auto m = mergeBrackets(s.brackets, s.times);
    ASSERT_TRUE(m.ok()) << m.message();
    EXPECT_EQ(m->misaligned, 1);
    const auto [dx, dy] = m->shifts[3];
    std::printf("shift found for the moved bracket: (%d, %d)\n", dx, dy);
    EXPECT_EQ(dx, -6);
    EXPECT_EQ(dy, 4);
    MergeOptions o;
    o.align = true;
    auto aligned = mergeBrackets(s.brackets, s.times, o);
    ASSERT_TRUE(aligned.ok());
    const Errors bad = relativeErrors(m->hdr, s), good = relativeErrors(aligned->hdr, s);
    std::printf("misaligned merge p99 %.4f, aligned %.4f\n", bad.p99, good.p99);
    EXPECT_LT(good.p99, bad.p99);
    EXPECT_LT(good.median, 0.005);  // as the unshifted set
}

TEST(Merge, SrgbBracketsMergeBackToTheHdr) { srgbBracketsMergeBack(kHdr); }
TEST(Merge, CalibratedResponseComesClose) { calibratedResponseComesClose(kHdr); }
TEST(Merge, ShiftedBracketIsCaughtAndAligned) { shiftedBracketIsCaughtAndAligned(kHdr); }

TEST(MergeFullSize, PolyHavenStudio) {
    SPHMAP_NEEDS_EXTRA_DATA();
    const std::string path = test::extraData("hdri/polyhaven_studio.hdr");
    srgbBracketsMergeBack(path);
    calibratedResponseComesClose(path);
    shiftedBracketIsCaughtAndAligned(path);
}

TEST(Merge, RejectsBadInput) {
    Image a(8, 8, 3, 0.5f), b(9, 8, 3, 0.5f);
    EXPECT_FALSE(mergeBrackets({a}, {1.0}).ok());
    EXPECT_FALSE(mergeBrackets({a, b}, {1.0, 2.0}).ok());
    EXPECT_FALSE(mergeBrackets({a, a}, {1.0}).ok());
    EXPECT_FALSE(mergeBrackets({a, a}, {1.0, -2.0}).ok());
}

} // namespace
