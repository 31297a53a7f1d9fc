// Bracketed 8-bit exposures to one linear HDR: the camera response (OpenCV's CalibrateDebevec
// or the sRGB curve), misalignment from OpenCV's median-threshold bitmaps, and Debevec &
// Malik's weighted average of log exposures (their eq. 6) with weight 0 for codes 0 and 255.
#include "sphmap/merge.h"

#include <opencv2/photo.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sphmap/parallel.h"

namespace sphmap {

namespace {

double srgbToLinear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

cv::Mat toMat8(const Image& img) {
    cv::Mat m(img.height, img.width, CV_8UC3);
    for (int y = 0; y < img.height; ++y) {
        auto* row = m.ptr<uint8_t>(y);
        for (int x = 0; x < img.width; ++x) {
            const float* p = img.at(x, y);
            for (int c = 0; c < 3; ++c) {
                const float v = std::isfinite(p[c]) ? p[c] : 0.0f;
                row[3 * x + c] = uint8_t(std::clamp(std::lround(v * 255.0f), 0L, 255L));
            }
        }
    }
    return m;
}

// Hat weight of Debevec & Malik, zero for the codes that carry no information.
inline double hat(int z) { return double(std::min(z, 255 - z)); }

} // namespace

Result<MergeResult> mergeBrackets(const std::vector<Image>& encoded, const std::vector<double>& times,
                                  const MergeOptions& options) {
    const size_t n = encoded.size();
    if (n < 2) return Status::error("merge needs at least two brackets, got " + std::to_string(n));
    if (times.size() != n)
        return Status::error("merge: " + std::to_string(n) + " brackets but " + std::to_string(times.size()) +
                             " exposure times");
    for (size_t i = 0; i < n; ++i) {
        if (encoded[i].width != encoded[0].width || encoded[i].height != encoded[0].height)
            return Status::error("merge: bracket " + std::to_string(i + 1) + " is " + std::to_string(encoded[i].width) +
                                 "×" + std::to_string(encoded[i].height) + ", the first is " +
                                 std::to_string(encoded[0].width) + "×" + std::to_string(encoded[0].height));
        if (encoded[i].channels < 3) return Status::error("merge: bracket " + std::to_string(i + 1) + " is not RGB");
        if (!(times[i] > 0) || !std::isfinite(times[i]))
            return Status::error("merge: exposure time " + std::to_string(i + 1) + " must be a positive number of seconds");
    }
    MergeResult res;
    std::vector<cv::Mat> mats;
    for (const auto& img : encoded) mats.push_back(toMat8(img));
    options.reporter.step("merge", 0.1);

    // Misalignment: shifts to the middle exposure.
    std::vector<size_t> order(n);
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return times[a] < times[b]; });
    const size_t ref = order[n / 2];
    auto mtb = cv::createAlignMTB();
    cv::Mat refGray;
    cv::cvtColor(mats[ref], refGray, cv::COLOR_RGB2GRAY);
    res.shifts.assign(n, {0, 0});
    for (size_t i = 0; i < n; ++i) {
        if (i == ref) continue;
        cv::Mat g;
        cv::cvtColor(mats[i], g, cv::COLOR_RGB2GRAY);
        const cv::Point s = mtb->calculateShift(refGray, g);
        // calculateShift gives the shift that moves img1 onto img0.
        res.shifts[i] = {s.x, s.y};
        if (std::hypot(double(s.x), double(s.y)) > options.misalignedPx) ++res.misaligned;
        if (options.align && (s.x != 0 || s.y != 0)) {
            cv::Mat shifted;
            mtb->shiftMat(mats[i], shifted, s);
            mats[i] = shifted;
        }
    }
    options.reporter.step("merge", 0.3);

    // Response: code → linear exposure, per channel.
    res.response.assign(3, std::vector<float>(256));
    if (options.response == CameraResponse::Calibrate) {
        cv::Mat resp;
        std::vector<float> t(times.begin(), times.end());
        auto cal = cv::createCalibrateDebevec(200, 10.0f, false);
        cal->process(mats, resp, t);
        for (int z = 0; z < 256; ++z)
            for (int c = 0; c < 3; ++c) res.response[size_t(c)][size_t(z)] = resp.at<cv::Vec3f>(z, 0)[c];
        // Calibration fixes the curve up to scale: pin code 255·sRGB(0.18)≈118 to 0.18 so that
        // results are comparable with the sRGB assumption.
        for (int c = 0; c < 3; ++c) {
            const float s = res.response[size_t(c)][118] > 0 ? float(srgbToLinear(118 / 255.0) / res.response[size_t(c)][118]) : 1.0f;
            for (auto& v : res.response[size_t(c)]) v *= s;
        }
    } else {
        for (int z = 0; z < 256; ++z)
            for (int c = 0; c < 3; ++c) res.response[size_t(c)][size_t(z)] = float(srgbToLinear(z / 255.0));
    }
    std::vector<std::vector<double>> logResp(3, std::vector<double>(256, 0.0));
    for (int c = 0; c < 3; ++c)
        for (int z = 0; z < 256; ++z) {
            const double v = res.response[size_t(c)][size_t(z)];
            logResp[size_t(c)][size_t(z)] = v > 0 ? std::log(v) : -700.0;
        }
    std::vector<double> logT(n);
    for (size_t i = 0; i < n; ++i) logT[i] = std::log(times[i]);
    const size_t shortest = order.front(), longest = order.back();

    const int W = encoded[0].width, H = encoded[0].height;
    res.hdr = Image(W, H, 3);
    std::vector<size_t> unexposedRows(size_t(H), 0);
    parallelFor(H, 16, 0, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            size_t bad = 0;
            for (int x = 0; x < W; ++x) {
                bool pixelBad = false;
                for (int c = 0; c < 3; ++c) {
                    double num = 0, den = 0;
                    for (size_t i = 0; i < n; ++i) {
                        const int z = mats[i].ptr<uint8_t>(y)[3 * x + c];
                        const double w = hat(z);
                        num += w * (logResp[size_t(c)][size_t(z)] - logT[i]);
                        den += w;
                    }
                    double v;
                    if (den > 0) {
                        v = std::exp(num / den);
                    } else {
                        // Saturated in the shortest bracket: at least its clipped value; black in
                        // the longest: at most its floor. Counted, never invented beyond that.
                        pixelBad = true;
                        const int zs = mats[shortest].ptr<uint8_t>(y)[3 * x + c];
                        v = zs >= 255 ? res.response[size_t(c)][255] / times[shortest]
                                      : res.response[size_t(c)][size_t(mats[longest].ptr<uint8_t>(y)[3 * x + c])] / times[longest];
                    }
                    res.hdr.at(x, y)[c] = std::isfinite(v) ? float(std::min(v, 3.0e38)) : 0.0f;
                }
                bad += pixelBad;
            }
            unexposedRows[size_t(y)] = bad;
        }
    });
    res.unexposed = std::accumulate(unexposedRows.begin(), unexposedRows.end(), size_t(0));
    options.reporter.step("merge", 1.0);
    return res;
}

} // namespace sphmap
