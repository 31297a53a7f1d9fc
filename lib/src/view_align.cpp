// The rotation between two photos of one ball: SIFT on the views unwrapped to widened cube faces,
// mutual ratio-test matches as pairs of unit directions, RANSAC over 2-pair sets (TRIAD), and the
// least-squares rotation (Wahba / Kabsch by SVD) on the inliers.
#include "sphmap/view_align.h"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "sphmap/parallel.h"
#include "sphere_math.h"

namespace sphmap {
namespace {

constexpr double kDeg = kPi / 180.0;

// The angle between two unit vectors, accurate at small angles (atan2 of |a×b| and a·b).
double angleBetween(const Vec3& a, const Vec3& b) { return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)); }

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// TRIAD: the rotation taking the frame (b1, b1×b2, …) onto (a1, a1×a2, …): exact for b1 → a1 and
// puts b2 in the plane of a1 and a2. Empty when either pair is (nearly) parallel.
std::optional<Mat3> triad(const Vec3& a1, const Vec3& a2, const Vec3& b1, const Vec3& b2) {
    const Vec3 ca = glm::cross(a1, a2), cb = glm::cross(b1, b2);
    const double la = glm::length(ca), lb = glm::length(cb);
    if (!(la > 1e-9) || !(lb > 1e-9)) return std::nullopt;
    const Vec3 ta2 = ca / la, tb2 = cb / lb;
    const Mat3 fa(a1, ta2, glm::cross(a1, ta2)), fb(b1, tb2, glm::cross(b1, tb2));
    return fa * glm::transpose(fb);
}

// Residual angles of all pairs under R, and the indices within the threshold.
std::vector<size_t> inliersOf(const std::vector<DirectionPair>& pairs, const Mat3& r, double cosThreshold, double* sumResidual = nullptr) {
    std::vector<size_t> in;
    double sum = 0;
    for (size_t i = 0; i < pairs.size(); ++i) {
        const double c = glm::dot(pairs[i].first, r * pairs[i].second);
        if (c >= cosThreshold) {
            in.push_back(i);
            sum += 1.0 - c;
        }
    }
    if (sumResidual) *sumResidual = sum;
    return in;
}

// ---- the unwrapped views

// A cube face widened by a margin: gnomonic coordinates (a, b) ∈ [−T, T]², T = tan(45° + margin),
// direction ∝ axis + a·right + b·up. Image x grows with a, y with −b; OpenCV's pixel centres are at
// integer positions, so pixel (x, y) holds a = ((x + 0.5)/N·2 − 1)·T.
struct Face {
    Vec3 axis, right, up;
    int size = 0;
    double halfExtent = 1;  // T

    Vec3 dirAt(double x, double y) const {
        const double a = ((x + 0.5) / size * 2.0 - 1.0) * halfExtent;
        const double b = -((y + 0.5) / size * 2.0 - 1.0) * halfExtent;
        return safeNormalize(axis + a * right + b * up);
    }
    // Is the direction in this face's own (unwidened) 90° part: its axis the dominant component?
    bool owns(const Vec3& d) const {
        const double n = glm::dot(d, axis);
        return n > 0 && n >= std::abs(glm::dot(d, right)) && n >= std::abs(glm::dot(d, up));
    }
};

std::array<Face, 6> cubeFaces(int size, double marginDeg) {
    const double t = std::tan((45.0 + marginDeg) * kDeg);
    const Vec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
    return {Face{x, -z, y, size, t}, Face{-x, z, y, size, t}, Face{y, x, -z, size, t},
            Face{-y, x, z, size, t}, Face{z, x, y, size, t},  Face{-z, -x, y, size, t}};
}

// The photo's linear luminance, reduced by an integer factor k (area average: reduced pixel i
// covers photo pixels [k·i, k·(i + 1)), so a photo position p is p/k there). Non-finite values
// become NaN, which lumaAt refuses.
cv::Mat lumaImage(const Image& img, int k) {
    cv::Mat l(img.height, img.width, CV_32F);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const float* v = img.at(x, y);
            const double y709 = img.channels >= 3 ? 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2] : double(v[0]);
            l.at<float>(y, x) = std::isfinite(y709) ? float(std::max(0.0, y709)) : NAN;
        }
    if (k <= 1) return l;
    cv::Mat r;
    cv::resize(l, r, cv::Size(std::max(1, img.width / k), std::max(1, img.height / k)), 0, 0, cv::INTER_AREA);
    return r;
}

// Bilinear value at a continuous position (pixel centres at +0.5); empty when the 2×2 footprint
// leaves the image or holds a non-finite value.
std::optional<double> lumaAt(const cv::Mat& l, const Vec2& p) {
    const double fx = p.x - 0.5, fy = p.y - 0.5;
    const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    if (!(x0 >= 0 && y0 >= 0 && x0 + 1 < l.cols && y0 + 1 < l.rows)) return std::nullopt;
    const double tx = fx - x0, ty = fy - y0;
    const auto at = [&](int x, int y) { return double(l.at<float>(y, x)); };
    const double v = (1 - ty) * ((1 - tx) * at(x0, y0) + tx * at(x0 + 1, y0)) + ty * ((1 - tx) * at(x0, y0 + 1) + tx * at(x0 + 1, y0 + 1));
    return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

struct Features {
    std::vector<Vec3> dirs;     // camera frame
    std::vector<Vec2> pixels;   // where the photo shows them
    cv::Mat descriptors;        // one row per direction
};

// Unwraps one view to the widened faces, finds SIFT features where the view samples well, and
// keeps each in the one face that owns its direction.
Result<Features> viewFeatures(const AlignView& view, const AlignOptions& o, int index) {
    const std::string which = "view " + std::to_string(index);
    if (!view.photo || !view.ball || view.photo->empty()) return Status::error("align: " + which + " is empty");
    const Image& img = *view.photo;
    const MirrorBallPhoto& ball = *view.ball;
    const double radius = ball.outline().meanRadius();
    if (!(radius > 2)) return Status::error("align: " + which + ": the ball is too small to match features on");
    // Texels per radian at a face's centre, and the face size that gives (at most maxFaceSize).
    const double t = std::tan((45.0 + o.faceMarginDeg) * kDeg);
    const int size = std::clamp(int(std::lround(2 * t * o.scale * 0.5 * radius)), 16, std::max(16, o.maxFaceSize));
    // Reduce the photo where faces are coarser than it (the ball's centre: R/2 photo pixels per radian).
    const double texPerRad = size / (2 * t);
    const int reduce = std::max(1, int(std::floor(0.5 * radius / texPerRad)));
    const cv::Mat luma = lumaImage(img, reduce);
    const auto faces = cubeFaces(size, o.faceMarginDeg);
    const double cosMaxTheta = std::cos(o.maxThetaDeg * kDeg);
    const Vec3 front = ball.towardCamera();

    // Linear luminance per face, and where it may hold features.
    std::vector<cv::Mat> lumas(6), masks(6);
    std::vector<float> kept;
    for (int f = 0; f < 6; ++f) {
        lumas[f] = cv::Mat(size, size, CV_32F, cv::Scalar(0));
        masks[f] = cv::Mat(size, size, CV_8U, cv::Scalar(0));
        parallelFor(size, 8, o.threads, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < size; ++x) {
                    const Vec3 d = faces[size_t(f)].dirAt(x, y);
                    const auto p = ball.dirToPixel(d);
                    if (!p) continue;
                    const auto v = lumaAt(luma, *p / double(reduce));
                    if (!v) continue;
                    lumas[f].at<float>(y, x) = float(*v);
                    if (glm::dot(d, front) >= cosMaxTheta) masks[f].at<uchar>(y, x) = 255;
                }
        });
        for (int y = 0; y < size; y += 2)
            for (int x = 0; x < size; x += 2)
                if (masks[f].at<uchar>(y, x)) kept.push_back(lumas[f].at<float>(y, x));
    }
    if (kept.size() < 100) return Status::error("align: " + which + " samples almost nothing within " + std::to_string(int(o.maxThetaDeg)) + "° of its front");
    // One display-like encoding for all faces of a view: the 99th percentile to 1, then a 1/2.2 power.
    const size_t k = std::min(kept.size() - 1, size_t(0.99 * double(kept.size())));
    std::nth_element(kept.begin(), kept.begin() + long(k), kept.end());
    const double white = kept[k] > 0 ? kept[k] : 1.0;

    Features out;
    auto sift = cv::SIFT::create(o.maxFeaturesPerFace);
    const cv::Mat erodeKernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7));
    for (int f = 0; f < 6; ++f) {
        if (cv::countNonZero(masks[f]) < 64) continue;
        cv::Mat grey(size, size, CV_8U);
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x)
                grey.at<uchar>(y, x) = cv::saturate_cast<uchar>(255.0 * std::pow(std::min(1.0, lumas[f].at<float>(y, x) / white), 1 / 2.2));
        cv::Mat mask;
        cv::erode(masks[f], mask, erodeKernel);  // no keypoint on the edge of the photo's data
        std::vector<cv::KeyPoint> kps;
        cv::Mat desc;
        sift->detectAndCompute(grey, mask, kps, desc);
        for (size_t i = 0; i < kps.size(); ++i) {
            // OpenCV 4.6's SIFT finds keypoints on the face doubled with INTER_LINEAR (its pixel
            // u shows face position u/2 − 0.25) but reports u/2: 0.25 px too far right and down
            // (the shift 4.8's enable_precise_upscale removes); correcting it lowers the residual
            // on the renders.
            const Vec3 d = faces[size_t(f)].dirAt(kps[i].pt.x - 0.25, kps[i].pt.y - 0.25);
            if (!faces[size_t(f)].owns(d)) continue;
            const auto p = ball.dirToPixel(d);
            if (!p) continue;
            out.dirs.push_back(d);
            out.pixels.push_back(*p);
            out.descriptors.push_back(desc.row(int(i)));
        }
        o.reporter.step("align: features", (index - 1 + (f + 1) / 6.0) / 2.0);
    }
    return out;
}

// Lowe's ratio test both ways and the mutual check: index pairs (a, b).
std::vector<std::pair<size_t, size_t>> matchFeatures(const Features& a, const Features& b, double ratio) {
    std::vector<std::pair<size_t, size_t>> pairs;
    if (a.descriptors.rows < 2 || b.descriptors.rows < 2) return pairs;
    cv::BFMatcher matcher(cv::NORM_L2);
    std::vector<std::vector<cv::DMatch>> ab, ba;
    matcher.knnMatch(a.descriptors, b.descriptors, ab, 2);
    matcher.knnMatch(b.descriptors, a.descriptors, ba, 2);
    const auto best = [ratio](const std::vector<cv::DMatch>& m) {
        return m.size() == 2 && m[0].distance < ratio * m[1].distance ? m[0].trainIdx : -1;
    };
    std::vector<int> back(size_t(b.descriptors.rows), -1);
    for (const auto& m : ba)
        if (!m.empty()) back[size_t(m[0].queryIdx)] = best(m);
    for (const auto& m : ab) {
        if (m.empty()) continue;
        const int j = best(m);
        if (j >= 0 && back[size_t(j)] == m[0].queryIdx) pairs.emplace_back(size_t(m[0].queryIdx), size_t(j));
    }
    return pairs;
}

// ---- joint refinement of the rotation and the outlines

// Rodrigues: the rotation by |w| about w.
Mat3 rotationFromVector(const Vec3& w) {
    const double t = glm::length(w);
    if (!(t > 1e-300)) return Mat3(1.0);
    const Vec3 k = w / t;
    const Mat3 kx(Vec3(0, k.z, -k.y), Vec3(-k.z, 0, k.x), Vec3(k.y, -k.x, 0));  // columns of [k]×
    return Mat3(1.0) + std::sin(t) * kx + (1 - std::cos(t)) * (kx * kx);
}

// The outline moved by (dx, dy) and grown by dr (both semi-axes).
BallOutline adjusted(const BallOutline& o, const double* d) {
    BallOutline s = o;
    s.center += Vec2(d[0], d[1]);
    s.semiMajor += d[2];
    s.semiMinor += d[2];
    return s;
}

// The same ball model with another outline.
std::optional<MirrorBallPhoto> withOutline(const MirrorBallPhoto& ball, const BallOutline& o) {
    if (!(o.semiMinor > 1)) return std::nullopt;
    if (ball.model() == BallModel::Perspective) {
        const auto cone = coneFromOutline(o, ball.camera());
        if (!cone) return std::nullopt;
        return MirrorBallPhoto::perspective(ball.width(), ball.height(), ball.camera(), *cone);
    }
    return MirrorBallPhoto::orthographic(ball.width(), ball.height(), o.center, o.meanRadius());
}

struct Refined {
    Mat3 firstFromSecond;
    BallOutline outline1, outline2;
};

// Minimises Σ |d₁ − R·d₂|²/σ_f² + Σ δ²/σ_px² over R and the outline changes δ (3 per view),
// d the directions of the matched pixels under the changed outlines: Levenberg–Marquardt with
// central differences.
std::optional<Refined> refineJointly(const MirrorBallPhoto& ball1, const MirrorBallPhoto& ball2, const std::vector<Vec2>& px1,
                                     const std::vector<Vec2>& px2, const Mat3& r0, const AlignOptions& o) {
    constexpr int kParams = 9;  // rotation vector (rad), view 1 dx dy dr, view 2 dx dy dr (px)
    const size_t n = px1.size();
    const double sf = o.featureSigmaDeg * kDeg, sp = o.outlineSigmaPx;
    if (n < 3 || !(sf > 0) || !(sp > 0)) return std::nullopt;
    const auto residuals = [&](const std::array<double, kParams>& x, std::vector<double>& r) {
        const auto b1 = withOutline(ball1, adjusted(ball1.outline(), &x[3]));
        const auto b2 = withOutline(ball2, adjusted(ball2.outline(), &x[6]));
        if (!b1 || !b2) return false;
        const Mat3 rot = rotationFromVector(Vec3(x[0], x[1], x[2])) * r0;
        r.assign(3 * n + 6, 0.0);
        for (size_t i = 0; i < n; ++i) {
            const Vec3 e = (b1->pixelToDirExtended(px1[i]) - rot * b2->pixelToDirExtended(px2[i])) / sf;
            for (int c = 0; c < 3; ++c) r[3 * i + size_t(c)] = e[c];
        }
        for (int k = 0; k < 6; ++k) r[3 * n + size_t(k)] = x[size_t(3 + k)] / sp;
        return true;
    };
    const auto cost = [](const std::vector<double>& r) {
        double c = 0;
        for (double v : r) c += v * v;
        return c;
    };
    std::array<double, kParams> x{};
    std::vector<double> r, rp, rm;
    if (!residuals(x, r)) return std::nullopt;
    double c0 = cost(r), lambda = 1e-3;
    for (int it = 0; it < 15; ++it) {
        // J by central differences: 1e-5 rad and 0.01 px, far below the solution's scale.
        cv::Mat jtj = cv::Mat::zeros(kParams, kParams, CV_64F), jtr = cv::Mat::zeros(kParams, 1, CV_64F);
        std::vector<std::vector<double>> cols(kParams);
        for (int k = 0; k < kParams; ++k) {
            const double h = k < 3 ? 1e-5 : 0.01;
            auto xp = x, xm = x;
            xp[size_t(k)] += h;
            xm[size_t(k)] -= h;
            if (!residuals(xp, rp) || !residuals(xm, rm)) return std::nullopt;
            cols[size_t(k)].resize(r.size());
            for (size_t i = 0; i < r.size(); ++i) cols[size_t(k)][i] = (rp[i] - rm[i]) / (2 * h);
        }
        for (int a = 0; a < kParams; ++a) {
            for (int b = a; b < kParams; ++b) {
                double s = 0;
                for (size_t i = 0; i < r.size(); ++i) s += cols[size_t(a)][i] * cols[size_t(b)][i];
                jtj.at<double>(a, b) = jtj.at<double>(b, a) = s;
            }
            double s = 0;
            for (size_t i = 0; i < r.size(); ++i) s += cols[size_t(a)][i] * r[i];
            jtr.at<double>(a) = s;
        }
        bool improved = false;
        for (int tries = 0; tries < 8 && !improved; ++tries) {
            cv::Mat a = jtj.clone();
            for (int k = 0; k < kParams; ++k) a.at<double>(k, k) *= 1 + lambda;
            cv::Mat step;
            if (!cv::solve(a, -jtr, step, cv::DECOMP_CHOLESKY)) {
                lambda *= 10;
                continue;
            }
            auto xn = x;
            for (int k = 0; k < kParams; ++k) xn[size_t(k)] += step.at<double>(k);
            std::vector<double> rn;
            if (residuals(xn, rn) && cost(rn) < c0) {
                const double gain = c0 - cost(rn);
                x = xn;
                r = std::move(rn);
                c0 = cost(r);
                lambda = std::max(1e-7, lambda / 10);
                improved = true;
                if (gain < 1e-9 * c0) it = 1000;  // converged
            } else {
                lambda *= 10;
            }
        }
        if (!improved) break;
    }
    for (double v : x)
        if (!std::isfinite(v)) return std::nullopt;
    return Refined{rotationFromVector(Vec3(x[0], x[1], x[2])) * r0, adjusted(ball1.outline(), &x[3]), adjusted(ball2.outline(), &x[6])};
}

} // namespace

Mat3 wahbaRotation(const std::vector<DirectionPair>& pairs, const std::vector<double>& weights) {
    // M = Σ w·a·bᵀ = U·S·Vᵀ; R = U·diag(1, 1, det(U·Vᵀ))·Vᵀ maximises Σ w·a·(R·b).
    cv::Matx33d m = cv::Matx33d::zeros();
    double total = 0;
    for (size_t i = 0; i < pairs.size(); ++i) {
        const double w = weights.empty() ? 1.0 : weights[i];
        const Vec3& a = pairs[i].first;
        const Vec3& b = pairs[i].second;
        if (!(w > 0) || !std::isfinite(w) || !finite(a) || !finite(b)) continue;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) m(r, c) += w * a[r] * b[c];
        total += w;
    }
    if (!(total > 0)) return Mat3(1.0);
    cv::Matx33d u, vt;
    cv::Matx31d s;
    cv::SVD::compute(m, s, u, vt);
    if (!(s(0) > 0)) return Mat3(1.0);
    const double d = cv::determinant(u * vt) < 0 ? -1.0 : 1.0;
    const cv::Matx33d r = u * cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, d) * vt;
    Mat3 out;
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) out[col][row] = r(row, col);  // glm is column-major
    return out;
}

Result<RotationFit> fitRotation(const std::vector<DirectionPair>& input, const RotationFitOptions& o) {
    // Unit, finite pairs only (the indices reported refer to `input`).
    std::vector<DirectionPair> pairs;
    std::vector<size_t> original;
    for (size_t i = 0; i < input.size(); ++i) {
        if (!finite(input[i].first) || !finite(input[i].second)) continue;
        const double la = glm::length(input[i].first), lb = glm::length(input[i].second);
        if (!(la > 0) || !(lb > 0)) continue;
        pairs.push_back({input[i].first / la, input[i].second / lb});
        original.push_back(i);
    }
    const size_t minInliers = std::max<size_t>(o.minInliers, 2);
    const auto tooFew = [&](size_t agreeing) {
        return Status::error("only " + std::to_string(agreeing) + " of " + std::to_string(input.size()) +
                             " matched directions agree on one rotation (need " + std::to_string(minInliers) +
                             "): the views may not overlap, or show too little texture");
    };
    if (pairs.size() < minInliers)
        return Status::error("only " + std::to_string(pairs.size()) + " matched directions (need " + std::to_string(minInliers) +
                             " to fix a rotation): the views may not overlap, or show too little texture");
    const double thr = o.inlierThresholdDeg * kDeg;
    const double cosThr = std::cos(thr);
    const double minSep = o.minPairSeparationDeg * kDeg;

    // RANSAC: the most pairs within the threshold; ties go to the smaller summed residual.
    std::mt19937_64 rng(o.seed);
    std::uniform_int_distribution<size_t> pick(0, pairs.size() - 1);
    Mat3 best(1.0);
    size_t bestCount = 0;
    double bestSum = 0;
    for (int it = 0; it < o.iterations; ++it) {
        const size_t i = pick(rng), j = pick(rng);
        if (i == j) continue;
        const DirectionPair &p = pairs[i], &q = pairs[j];
        // A rotation keeps angles: a minimal set whose two angles differ cannot be all inliers.
        const double angA = angleBetween(p.first, q.first), angB = angleBetween(p.second, q.second);
        if (angA < minSep || angA > kPi - minSep || std::abs(angA - angB) > 2 * thr) continue;
        const auto r = triad(p.first, q.first, p.second, q.second);
        if (!r) continue;
        double sum = 0;
        const size_t count = inliersOf(pairs, *r, cosThr, &sum).size();
        if (count > bestCount || (count == bestCount && count > 0 && sum < bestSum)) {
            best = *r;
            bestCount = count;
            bestSum = sum;
        }
    }
    if (bestCount < minInliers) return tooFew(bestCount);

    // Refine: least squares on the inliers, then the inliers of that, until they settle.
    std::vector<size_t> in = inliersOf(pairs, best, cosThr);
    Mat3 r = best;
    for (int round = 0; round < 20; ++round) {
        std::vector<DirectionPair> sel;
        for (size_t i : in) sel.push_back(pairs[i]);
        const Mat3 next = wahbaRotation(sel);
        std::vector<size_t> nextIn = inliersOf(pairs, next, cosThr);
        if (nextIn.size() < minInliers) break;  // keep the last good rotation
        r = next;
        if (nextIn == in) break;
        in = std::move(nextIn);
    }
    if (in.size() < minInliers) return tooFew(in.size());

    RotationFit fit;
    fit.firstFromSecond = r;
    fit.pairs = input.size();
    fit.inliers = in.size();
    double sq = 0;
    Vec3 mean(0);
    for (size_t i : in) {
        const double e = angleBetween(pairs[i].first, r * pairs[i].second);
        sq += e * e;
        mean += pairs[i].first;
        fit.inlierIndices.push_back(original[i]);
    }
    fit.rmsDeg = std::sqrt(sq / double(in.size())) / kDeg;
    const Vec3 centre = safeNormalize(mean);
    double spread = 0;
    for (size_t i : in) {
        const double e = angleBetween(pairs[i].first, centre);
        spread += e * e;
    }
    fit.spreadDeg = std::sqrt(spread / double(in.size())) / kDeg;
    // Heuristic: full marks from 40 inliers spread over 20° (RMS) on; each factor falls linearly.
    fit.confidence = std::min(1.0, double(fit.inliers) / 40.0) * std::min(1.0, fit.spreadDeg / 20.0);
    return fit;
}

Vec3 yawPitchRollFromRotation(const Mat3& m) {
    // R = Ry·Rx·Rz: R(1,2) = −sin p, R(0,2) = sin y·cos p, R(2,2) = cos y·cos p,
    // R(1,0) = cos p·sin r, R(1,1) = cos p·cos r (row, column; glm's m[column][row]).
    const double cp = std::hypot(m[0][1], m[1][1]);
    const double pitch = std::atan2(-m[2][1], cp);
    double yaw, roll;
    if (cp > 1e-9) {
        yaw = std::atan2(m[2][0], m[2][2]);
        roll = std::atan2(m[0][1], m[1][1]);
    } else {  // gimbal lock: roll 0, R(0,0) = cos y, R(2,0) = −sin y
        yaw = std::atan2(-m[0][2], m[0][0]);
        roll = 0;
    }
    return Vec3(yaw, pitch, roll) / kDeg;
}

double rotationAngleDeg(const Mat3& m) {
    // cos φ = (tr R − 1)/2, sin φ = |axial vector of R − Rᵀ| / 2.
    const Vec3 ax(m[1][2] - m[2][1], m[2][0] - m[0][2], m[0][1] - m[1][0]);
    return std::atan2(0.5 * glm::length(ax), 0.5 * (m[0][0] + m[1][1] + m[2][2] - 1.0)) / kDeg;
}

Result<ViewAlignment> alignViews(const AlignView& first, const AlignView& second, const AlignOptions& options) {
    if (!(options.scale > 0) || !(options.maxThetaDeg > 0) || !(options.ratio > 0 && options.ratio <= 1))
        return Status::error("align: bad options (scale, maxThetaDeg and ratio must be positive, ratio at most 1)");
    auto fa = viewFeatures(first, options, 1);
    if (!fa) return fa.status();
    auto fb = viewFeatures(second, options, 2);
    if (!fb) return fb.status();
    ViewAlignment out;
    out.features1 = fa->dirs.size();
    out.features2 = fb->dirs.size();
    const auto matched = matchFeatures(*fa, *fb, options.ratio);
    for (const auto& [i, j] : matched) out.pairs.push_back({fa->dirs[i], fb->dirs[j]});
    out.matches = out.pairs.size();
    auto fit = fitRotation(out.pairs, options.fit);
    if (!fit)
        return Status::error("align: " + fit.message() + " (" + std::to_string(out.features1) + " and " +
                             std::to_string(out.features2) + " features, " + std::to_string(out.matches) + " matches)");
    out.fit = std::move(*fit);
    out.firstFromSecond = out.fit.firstFromSecond;
    out.rigidRmsDeg = out.fit.rmsDeg;
    out.outline1 = first.ball->outline();
    out.outline2 = second.ball->outline();
    if (!options.refineOutlines) return out;

    // Refine on the inliers; keep it when the inliers of the refined model fit it better.
    std::vector<Vec2> px1, px2;
    for (size_t k : out.fit.inlierIndices) {
        px1.push_back(fa->pixels[matched[k].first]);
        px2.push_back(fb->pixels[matched[k].second]);
    }
    const auto refined = refineJointly(*first.ball, *second.ball, px1, px2, out.firstFromSecond, options);
    if (!refined) return out;
    const auto b1 = withOutline(*first.ball, refined->outline1), b2 = withOutline(*second.ball, refined->outline2);
    if (!b1 || !b2) return out;
    std::vector<DirectionPair> pairs;
    for (const auto& [i, j] : matched) pairs.push_back({b1->pixelToDirExtended(fa->pixels[i]), b2->pixelToDirExtended(fb->pixels[j])});
    const auto rmsOver = [&](const std::vector<size_t>& idx) {
        double sq = 0;
        for (size_t i : idx) {
            const double e = angleBetween(pairs[i].first, refined->firstFromSecond * pairs[i].second);
            sq += e * e;
        }
        return std::sqrt(sq / double(std::max<size_t>(idx.size(), 1))) / kDeg;
    };
    // Better on the pairs it was fitted to, or not taken.
    if (!(rmsOver(out.fit.inlierIndices) < out.fit.rmsDeg)) return out;
    const double cosThr = std::cos(options.fit.inlierThresholdDeg * kDeg);
    std::vector<size_t> in = inliersOf(pairs, refined->firstFromSecond, cosThr);
    if (in.size() < std::max<size_t>(options.fit.minInliers, 2)) return out;
    const double rms = rmsOver(in);
    out.pairs = std::move(pairs);
    out.fit.firstFromSecond = out.firstFromSecond = refined->firstFromSecond;
    out.fit.inliers = in.size();
    out.fit.inlierIndices = std::move(in);
    out.fit.rmsDeg = rms;
    out.outline1 = refined->outline1;
    out.outline2 = refined->outline2;
    out.outlinesRefined = true;
    return out;
}

} // namespace sphmap
