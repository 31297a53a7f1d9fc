#include "crop_corpus.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>

#include "sphmap/io.h"
#include "sphmap/parallel.h"
#include "sphmap/projection.h"

namespace sphmap::corpus {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

struct Rng {
    std::mt19937_64 g;
    Rng(uint64_t seed, int index) : g(seed * 0x9E3779B97F4A7C15ull + uint64_t(index) * 0xBF58476D1CE4E5B9ull + 1) {}
    double u(double a, double b) { return a + (b - a) * double(g() >> 11) * 0x1.0p-53; }
    bool chance(double p) { return u(0, 1) < p; }
    int pick(int n) { return std::min(n - 1, int(u(0, n))); }
};

// Bilinear lookup of a latlong (u wraps, v clamps): u = atan2(x, −z) / 2π + ½, v = acos(y) / π.
glm::dvec3 lookup(const Image& ll, const Vec3& d) {
    const double u = std::atan2(d.x, -d.z) / (2 * kPi) + 0.5, v = std::acos(std::clamp(d.y, -1.0, 1.0)) / kPi;
    const double fx = u * ll.width - 0.5, fy = std::clamp(v * ll.height - 0.5, 0.0, ll.height - 1.0);
    const int x0 = int(std::floor(fx)), y0 = std::min(int(fy), ll.height - 2);
    const double ax = fx - x0, ay = fy - y0;
    const auto px = [&](int x, int y) {
        x = ((x % ll.width) + ll.width) % ll.width;
        const float* p = ll.at(x, y);
        return glm::dvec3(p[0], p[1], p[2]);
    };
    return (1 - ay) * ((1 - ax) * px(x0, y0) + ax * px(x0 + 1, y0)) + ay * ((1 - ax) * px(x0, y0 + 1) + ax * px(x0 + 1, y0 + 1));
}

Image makeLatlong(int w, int h, const std::function<glm::dvec3(const Vec3&)>& f) {
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double phi = (x + 0.5) / w * 2 * kPi - kPi, theta = (y + 0.5) / h * kPi;
            const Vec3 d(std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi));
            const glm::dvec3 v = f(d);
            float* p = img.at(x, y);
            for (int c = 0; c < 3; ++c) p[c] = float(v[c]);
        }
    return img;
}

Image reduced(const Image& src, int w, int h) {
    cv::Mat m(src.height, src.width, CV_32FC(src.channels), const_cast<float*>(src.pixels.data())), out;
    cv::resize(m, out, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) img.at(x, y)[c] = out.ptr<float>(y)[x * src.channels + std::min(c, src.channels - 1)];
    return img;
}

Environment loadEnvironment(const std::string& path) {
    auto r = readImage(path);
    if (!r) throw std::runtime_error("corpus: " + r.message());
    Environment e;
    e.name = std::filesystem::path(path).stem().string();
    e.latlong = reduced(r->image, 1024, 512);
    for (float& v : e.latlong.pixels) v = std::isfinite(v) ? std::max(0.0f, v) : 0.0f;
    return e;
}

double luminance(const glm::dvec3& v) { return 0.2126 * v.x + 0.7152 * v.y + 0.0722 * v.z; }
double tonemap(double L) { return std::sqrt(std::max(0.0, L) / (1 + std::max(0.0, L))); }
float srgbEncode(double v) {
    v = std::clamp(v, 0.0, 1.0);
    return float(v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055);
}

} // namespace

std::vector<Environment> builtinEnvironments(const std::string& sourceDir) {
    std::vector<Environment> envs;
    // Softboxes (bright rectangles in latlong angles) in a dark room with a lighter floor.
    envs.push_back({"studio", makeLatlong(1024, 512, [](const Vec3& d) {
                        const double phi = std::atan2(d.x, -d.z) / kDeg, elev = std::asin(std::clamp(d.y, -1.0, 1.0)) / kDeg;
                        struct Box { double phi, elev, w, h, v; };
                        static const Box boxes[] = {{-60, 20, 30, 25, 12}, {45, 35, 22, 30, 8}, {170, 10, 40, 15, 5}, {-140, 60, 25, 12, 15}};
                        for (const auto& b : boxes)
                            if (std::abs(std::remainder(phi - b.phi, 360.0)) < 0.5 * b.w && std::abs(elev - b.elev) < 0.5 * b.h)
                                return glm::dvec3(b.v, b.v * 0.97, b.v * 0.92);
                        if (d.y < -0.05) return glm::dvec3(0.09, 0.085, 0.08);
                        return glm::dvec3(0.025, 0.025, 0.03) * (1.0 + 0.3 * d.y);
                    })});
    // A clear sky with a sun above a plain ground.
    envs.push_back({"sky", makeLatlong(1024, 512, [](const Vec3& d) {
                        const Vec3 sun = glm::normalize(Vec3(0.5, 0.6, -0.4));
                        if (d.y < 0) return glm::dvec3(0.12, 0.1, 0.07);
                        const double t = std::pow(1 - d.y, 3);
                        glm::dvec3 sky = (1 - t) * glm::dvec3(0.15, 0.3, 0.8) + t * glm::dvec3(0.8, 0.85, 0.9);
                        if (glm::dot(d, sun) > std::cos(0.6 * kDeg)) sky += glm::dvec3(400.0);
                        return sky;
                    })});
    // A smooth gradient: no texture for the detector to hold on to but the rim itself.
    envs.push_back({"gradient", makeLatlong(1024, 512, [](const Vec3& d) {
                        return glm::dvec3(0.3 + 0.25 * d.x, 0.35 + 0.3 * d.y, 0.4 - 0.3 * d.z);
                    })});
    const std::string courtyard = sourceDir + "/data/courtyard.exr";
    if (!sourceDir.empty()) envs.push_back(loadEnvironment(courtyard));
    return envs;
}

std::vector<Environment> folderEnvironments(const std::string& dir) {
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string ext = e.path().extension().string();
        if (ext == ".exr" || ext == ".hdr") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    std::vector<Environment> envs;
    for (const auto& f : files) envs.push_back(loadEnvironment(f));
    return envs;
}

BallOutline silhouette(const PinholeCamera& camera, const Vec3& axisIn, double betaRad) {
    // The cone {d : (d·a)² = cos²β |d|²} with d = (u, −v, −1), (u, v) = (pixel − principal) / f:
    // a conic in (u, v).
    const Vec3 a = glm::normalize(axisIn);
    const double c2 = std::cos(betaRad) * std::cos(betaRad);
    double M[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) M[i][j] = a[i] * a[j] - (i == j ? c2 : 0.0);
    const double s[3] = {1, -1, -1};  // d = diag(s)·(u, v, 1)
    double Q[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) Q[i][j] = s[i] * s[j] * M[i][j];
    double A = Q[0][0], B = Q[0][1], C = Q[1][1], D = Q[0][2], E = Q[1][2], F = Q[2][2];
    const double det = A * C - B * B;
    const double u0 = (-D * C + E * B) / det, v0 = (-E * A + D * B) / det;
    double Fc = F + D * u0 + E * v0;
    if (A + C < 0) { A = -A; B = -B; C = -C; Fc = -Fc; }
    const double mid = 0.5 * (A + C), half = std::sqrt(0.25 * (A - C) * (A - C) + B * B);
    const double lMax = mid + half, lMin = mid - half;
    BallOutline o;
    const double f = camera.focalPx;
    o.center = camera.principalPoint + f * Vec2(u0, v0);
    o.semiMajor = f * std::sqrt(-Fc / lMin);
    o.semiMinor = f * std::sqrt(-Fc / lMax);
    o.angleRad = std::remainder(0.5 * std::atan2(2 * B, A - C) + 0.5 * kPi, kPi);
    return o;
}

OutlineError outlineError(const BallOutline& found, const BallOutline& truth) {
    return {glm::length(found.center - truth.center), std::abs(found.meanRadius() - truth.meanRadius())};
}

std::string Case::describe() const {
    char b[512];
    std::snprintf(b, sizeof b, "case %d: %s, background %s%s%s%s, %s, %dx%d, hfov %.1f°, %.1f radii, %.1f° off axis, R %.1f px, "
                  "in frame %.0f %%, rim contrast %.0f %%",
                  index, environment.c_str(), background.c_str(), stand ? ", stand" : "", hand ? ", hand" : "",
                  vignetting ? ", vignetting" : "", hdr ? "EXR" : ("JPEG q" + std::to_string(jpegQuality)).c_str(), photo.width,
                  photo.height, hfovDeg, distanceRadii, offAxisDeg, truth.meanRadius(), 100 * inFrame, 100 * rimContrast);
    return b;
}

Case makeCase(const std::vector<Environment>& envs, const CorpusOptions& opt, int index) {
    if (envs.empty()) throw std::runtime_error("corpus: no environments");
    Rng rng(opt.seed, index);
    Case c;
    c.index = index;
    const Environment& env = envs[size_t(index) % envs.size()];
    c.environment = env.name;

    // ---- the frame and camera
    const int side = int(std::lround(rng.u(opt.minSide, opt.maxSide)));
    const double aspects[] = {1.0, 4.0 / 3, 3.0 / 2, 16.0 / 9};
    const double aspect = aspects[rng.pick(4)];
    int W = side, H = int(std::lround(side / aspect));
    if (rng.chance(0.2)) std::swap(W, H);
    c.hfovDeg = rng.u(8, 90);
    const double f = 0.5 * W / std::tan(0.5 * c.hfovDeg * kDeg);
    c.camera = PinholeCamera{f, Vec2(0.5 * W, 0.5 * H)};

    // ---- the ball: its pixel radius and distance drawn together (1.3–40 radii)
    double R = 0, k = 0;
    for (int tries = 0; tries < 200; ++tries) {
        R = rng.u(0.08, 0.5) * std::min(W, H);
        k = std::sqrt(R * R + f * f) / R;
        if (k >= 1.3 && k <= 40) break;
    }
    k = std::clamp(k, 1.3, 40.0);
    R = f / std::sqrt(k * k - 1);
    Vec2 at;
    const bool whole = rng.chance(0.7) && W > 2.2 * R && H > 2.2 * R;
    const double mx = whole ? 1.05 * R : std::min(0.35 * R, 0.5 * W), my = whole ? 1.05 * R : std::min(0.35 * R, 0.5 * H);
    at.x = W > 2 * mx ? rng.u(mx, W - mx) : 0.5 * W;
    at.y = H > 2 * my ? rng.u(my, H - my) : 0.5 * H;
    const Vec3 axis = glm::normalize(Vec3((at.x - 0.5 * W) / f, -(at.y - 0.5 * H) / f, -1.0));
    c.distanceRadii = k;
    c.cone = BallCone{axis, std::asin(1 / k)};
    c.offAxisDeg = std::acos(-axis.z) / kDeg;
    c.truth = silhouette(c.camera, axis, c.cone.betaRad);
    const Vec3 C = axis * k;
    const double c2m1 = k * k - 1;
    const double reflectance = rng.u(0.55, 0.92);

    // ---- the scene around it
    const Mat3 envRot = rotationFromYawPitchRoll(rng.u(-180, 180), rng.u(-15, 15), rng.u(-5, 5));
    double median = 0;
    {
        std::vector<double> L;
        for (size_t i = 0; i < env.latlong.pixelCount(); i += 97) {
            const float* p = env.latlong.pixels.data() + i * 3;
            L.push_back(luminance(glm::dvec3(p[0], p[1], p[2])));
        }
        std::nth_element(L.begin(), L.begin() + long(L.size() / 2), L.end());
        median = std::max(1e-3, L[L.size() / 2]);
    }
    const double bgPick = rng.u(0, 1);
    c.background = bgPick < 0.5 ? "scene" : bgPick < 0.75 ? "defocus" : "backdrop";
    Image blurredEnv;
    if (c.background == "defocus") {
        cv::Mat m(env.latlong.height, env.latlong.width, CV_32FC3, const_cast<float*>(env.latlong.pixels.data())), out;
        cv::GaussianBlur(m, out, cv::Size(0, 0), rng.u(2, 12));
        blurredEnv = Image(env.latlong.width, env.latlong.height, 3);
        std::memcpy(blurredEnv.pixels.data(), out.ptr<float>(0), blurredEnv.pixels.size() * sizeof(float));
    }
    const glm::dvec3 backdrop = median * rng.u(0.3, 3.0) * glm::dvec3(rng.u(0.7, 1.0), rng.u(0.7, 1.0), rng.u(0.7, 1.0));
    const double backdropSlope = rng.u(-0.4, 0.4);
    c.stand = rng.chance(0.4);
    const double standW = rng.u(0.12, 0.4) * R, standX = c.truth.center.x + rng.u(-0.1, 0.1) * R;
    const glm::dvec3 standColour = median * rng.u(0.05, 2.0) * glm::dvec3(1.0, 0.98, 0.95);
    c.hand = rng.chance(0.15);
    const double handAng = (rng.chance(0.5) ? rng.u(100, 150) : rng.u(30, 80)) * kDeg;  // below the centre (y down)
    const Vec2 handC = c.truth.center + 1.05 * c.truth.meanRadius() * Vec2(std::cos(handAng), std::sin(handAng));
    const double handA = rng.u(0.3, 0.45) * R, handB = rng.u(0.5, 0.7) * R;
    const glm::dvec3 handColour = median * rng.u(0.5, 2.5) * glm::dvec3(0.75, 0.5, 0.4);
    const auto inHand = [&](double x, double y) {
        if (!c.hand) return false;
        const double dx = x - handC.x, dy = y - handC.y, ca = std::cos(handAng), sa = std::sin(handAng);
        const double p = dx * ca + dy * sa, q = -dx * sa + dy * ca;
        return (p * p) / (handB * handB) + (q * q) / (handA * handA) <= 1;
    };
    const auto ray = [&](double x, double y) { return glm::normalize(Vec3((x - 0.5 * W) / f, -(y - 0.5 * H) / f, -1.0)); };
    const auto hits = [&](const Vec3& d) { const double b = glm::dot(d, C); return b > 0 && b * b - c2m1 >= 0; };
    const auto radiance = [&](double x, double y) -> glm::dvec3 {
        if (inHand(x, y)) return handColour;
        const Vec3 d = ray(x, y);
        const double b = glm::dot(d, C), disc = b * b - c2m1;
        if (b > 0 && disc >= 0) {
            const double t = b - std::sqrt(disc);
            const Vec3 n = t * d - C;  // unit: the ball's radius is 1
            const Vec3 r = d - 2 * glm::dot(d, n) * n;
            return reflectance * lookup(env.latlong, envRot * r);
        }
        if (c.stand && std::abs(x - standX) < 0.5 * standW && y > c.truth.center.y + 0.5 * R) return standColour;
        if (c.background == "backdrop")
            return backdrop * (1 + backdropSlope * (x / W - 0.5)) * (1 + 0.02 * std::sin(0.37 * x) * std::sin(0.23 * y));
        return lookup(c.background == "defocus" ? blurredEnv : env.latlong, envRot * d);
    };

    // ---- render: box average of 3×3 rays, 8×8 where the silhouette crosses the pixel
    Image lin(W, H, 3);
    parallelFor(H, 4, 0, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < W; ++x) {
                const bool h00 = hits(ray(x, y)), h10 = hits(ray(x + 1, y)), h01 = hits(ray(x, y + 1)), h11 = hits(ray(x + 1, y + 1)),
                           hc = hits(ray(x + 0.5, y + 0.5));
                const bool edge = !(h00 == h10 && h10 == h01 && h01 == h11 && h11 == hc) || (c.hand && inHand(x + 0.5, y + 0.5) != inHand(x, y));
                const int n = edge ? 8 : 3;
                glm::dvec3 acc(0.0);
                for (int j = 0; j < n; ++j)
                    for (int i = 0; i < n; ++i) acc += radiance(x + (i + 0.5) / n, y + (j + 0.5) / n);
                acc /= double(n * n);
                float* p = lin.at(x, y);
                for (int ch = 0; ch < 3; ++ch) p[ch] = float(acc[ch]);
            }
    });
    // The lens: a small Gaussian blur (σ 0.3–1 px).
    {
        cv::Mat m(H, W, CV_32FC3, lin.pixels.data());
        cv::GaussianBlur(m, m, cv::Size(0, 0), rng.u(0.3, 1.0));
    }
    c.vignetting = rng.chance(0.5);
    const double vig = rng.u(0.1, 0.5);
    // Exposure: the photo's median luminance at 0.18 × [0.5, 2].
    std::vector<double> L;
    for (size_t i = 0; i < lin.pixelCount(); i += 7) {
        const float* p = lin.pixels.data() + i * 3;
        L.push_back(luminance(glm::dvec3(p[0], p[1], p[2])));
    }
    std::nth_element(L.begin(), L.begin() + long(L.size() / 2), L.end());
    const double expo = 0.18 * rng.u(0.5, 2.0) / std::max(1e-6, L[L.size() / 2]);
    const double halfDiag = 0.5 * std::hypot(W, H);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double r2 = (std::pow(x + 0.5 - 0.5 * W, 2) + std::pow(y + 0.5 - 0.5 * H, 2)) / (halfDiag * halfDiag);
            const double g = expo * (c.vignetting ? 1 - vig * r2 : 1.0);
            for (int ch = 0; ch < 3; ++ch) lin.at(x, y)[ch] *= float(g);
        }

    // ---- the truth's contrast: share of 720 outline points (in the frame, not hidden by the
    // hand) whose tonemapped luminance 2 px inside and 2 px outside differ by more than 0.02.
    {
        const auto tm = [&](const Vec2& p) {
            const int x = std::clamp(int(p.x), 0, W - 1), y = std::clamp(int(p.y), 0, H - 1);
            const float* q = lin.at(x, y);
            return tonemap(luminance(glm::dvec3(q[0], q[1], q[2])));
        };
        int contrast = 0, inside = 0;
        for (int i = 0; i < 720; ++i) {
            const double phi = 2 * kPi * (i + 0.5) / 720;
            const Vec2 p = c.truth.pointAt(phi), u = glm::normalize(p - c.truth.center);
            const Vec2 a = p - 2.0 * u, b = p + 2.0 * u;
            if (p.x < 0 || p.y < 0 || p.x >= W || p.y >= H) continue;
            ++inside;
            if (a.x < 0 || a.y < 0 || a.x >= W || a.y >= H || b.x < 0 || b.y < 0 || b.x >= W || b.y >= H) continue;
            if (inHand(a.x, a.y) || inHand(b.x, b.y)) continue;
            if (std::abs(tm(a) - tm(b)) > 0.02) ++contrast;
        }
        c.inFrame = inside / 720.0;
        c.rimContrast = contrast / 720.0;
    }

    // ---- the sensor: noise, then 8-bit sRGB JPEG (75 %) or float EXR
    c.hdr = rng.chance(0.25);
    const double shot = rng.u(0, 0.002), read = rng.u(0, 0.004);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::mt19937_64 noiseRng(rng.g());
    for (float& v : lin.pixels) v = float(std::max(0.0, v + std::sqrt(shot * std::max(0.0f, v) + read * read) * gauss(noiseRng)));
    std::filesystem::create_directories(opt.scratchDir);
    char name[64];
    if (c.hdr) {
        std::snprintf(name, sizeof name, "case_%04d.exr", index);
        c.path = (std::filesystem::path(opt.scratchDir) / name).string();
        if (Status s = writeImage(c.path, lin); !s) throw std::runtime_error("corpus: " + s.message());
    } else {
        c.jpegQuality = int(std::lround(rng.u(70, 95)));
        cv::Mat bgr(H, W, CV_8UC3);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                for (int ch = 0; ch < 3; ++ch)
                    bgr.ptr<uint8_t>(y)[3 * x + 2 - ch] = uint8_t(std::lround(255 * srgbEncode(lin.at(x, y)[ch])));
        std::snprintf(name, sizeof name, "case_%04d.jpg", index);
        c.path = (std::filesystem::path(opt.scratchDir) / name).string();
        if (!cv::imwrite(c.path, bgr, {cv::IMWRITE_JPEG_QUALITY, c.jpegQuality})) throw std::runtime_error("corpus: cannot write " + c.path);
    }
    auto back = readImage(c.path);
    if (!back) throw std::runtime_error("corpus: " + back.message());
    c.photo = std::move(back->image);
    if (!opt.keepFiles) std::filesystem::remove(c.path);
    return c;
}

} // namespace sphmap::corpus
