// bench_blur: time against error for every blur method, σ = 1°..60°, on a sphere map and a
// latlong, against the closed-form vMF convolution of an analytic environment (texel-averaged).
// Prints a table, writes it as CSV, and draws the time–error plane as a PNG.
//
//   bench_blur [--quick] [--csv FILE] [--png FILE] [--sigmas 1,2,4] [--methods image,fast-2,exact]
//              [--cases sphere1024,latlong2048,sphere512,sphere2048] [--threads N] [--levels]
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sphmap/analytic.h"
#include "sphmap/blur.h"
#include "sphmap/io.h"
#include "sphmap/metrics.h"

using namespace sphmap;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Case {
    std::string name;
    Layout layout;
    int width, height;
};

struct Row {
    std::string caseName, method;
    double sigmaDeg, seconds, relRmse, fluxError, rimRmse;
    int workHeight;
};

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(item);
    return out;
}

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Log-log time–error plane, one colour per method, one dot per (case, σ).
void drawPlot(const std::vector<Row>& rows, const std::vector<std::string>& methods, const std::string& path) {
    const int W = 900, H = 600, L = 90, R = 200, T = 30, B = 60;
    cv::Mat img(H, W, CV_32FC3, cv::Scalar(1, 1, 1));
    const double tMin = 1e-3, tMax = 1e2, eMin = 1e-4, eMax = 1.0;
    auto px = [&](double t, double e) {
        const double fx = (std::log10(std::clamp(t, tMin, tMax)) - std::log10(tMin)) / (std::log10(tMax) - std::log10(tMin));
        const double fy = (std::log10(std::clamp(e, eMin, eMax)) - std::log10(eMin)) / (std::log10(eMax) - std::log10(eMin));
        return cv::Point(int(L + fx * (W - L - R)), int(H - B - fy * (H - T - B)));
    };
    const cv::Scalar grey(0.8, 0.8, 0.8), black(0, 0, 0);
    for (int d = -3; d <= 2; ++d) {
        cv::line(img, px(std::pow(10.0, d), eMin), px(std::pow(10.0, d), eMax), grey, 1);
        cv::putText(img, d >= 0 ? std::to_string(int(std::pow(10, d))) + "s" : "1e" + std::to_string(d) + "s",
                    px(std::pow(10.0, d), eMin) + cv::Point(-15, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1);
    }
    for (int d = -4; d <= 0; ++d) {
        cv::line(img, px(tMin, std::pow(10.0, d)), px(tMax, std::pow(10.0, d)), grey, 1);
        cv::putText(img, "1e" + std::to_string(d), px(tMin, std::pow(10.0, d)) + cv::Point(-50, 5), cv::FONT_HERSHEY_SIMPLEX,
                    0.45, black, 1);
    }
    // The targets: 0.5 % (auto) and 0.2 % (exact).
    cv::line(img, px(tMin, 0.005), px(tMax, 0.005), cv::Scalar(0.5, 0.5, 1.0), 1);
    cv::line(img, px(tMin, 0.002), px(tMax, 0.002), cv::Scalar(0.5, 0.5, 1.0), 1);
    cv::putText(img, "time per map (s), 2 cores", cv::Point(W / 2 - 120, H - 15), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1);
    cv::putText(img, "rel. RMSE", cv::Point(5, T - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1);
    const std::vector<cv::Scalar> colours = {{0.1, 0.1, 0.9}, {0.9, 0.5, 0.1}, {0.1, 0.7, 0.1}, {0.8, 0.1, 0.8},
                                             {0.6, 0.6, 0.0}, {0.0, 0.6, 0.8}, {0.4, 0.2, 0.1}};
    for (size_t m = 0; m < methods.size(); ++m) {
        const cv::Scalar c = colours[m % colours.size()];
        for (const auto& r : rows)
            if (r.method == methods[m]) {
                const int rad = 3 + int(std::log2(std::max(1.0, r.sigmaDeg)));
                cv::circle(img, px(r.seconds, r.relRmse), rad, c, r.caseName.rfind("latlong", 0) == 0 ? 1 : -1, cv::LINE_AA);
            }
        cv::circle(img, cv::Point(W - R + 20, T + 20 + int(m) * 22), 5, c, -1, cv::LINE_AA);
        cv::putText(img, methods[m], cv::Point(W - R + 32, T + 25 + int(m) * 22), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1);
    }
    cv::putText(img, "filled: sphere map", cv::Point(W - R + 15, T + 40 + int(methods.size()) * 22), cv::FONT_HERSHEY_SIMPLEX,
                0.42, black, 1);
    cv::putText(img, "ring: latlong", cv::Point(W - R + 15, T + 58 + int(methods.size()) * 22), cv::FONT_HERSHEY_SIMPLEX, 0.42,
                black, 1);
    cv::putText(img, "dot size grows with sigma", cv::Point(W - R + 15, T + 76 + int(methods.size()) * 22),
                cv::FONT_HERSHEY_SIMPLEX, 0.42, black, 1);
    Image out(W, H, 3);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const cv::Vec3f v = img.at<cv::Vec3f>(y, x);
            // OpenCV colours above are BGR.
            out.at(x, y)[0] = v[2];
            out.at(x, y)[1] = v[1];
            out.at(x, y)[2] = v[0];
        }
    WriteOptions wo;
    wo.displayColorSpace = "linear";
    if (Status s = writeImage(path, out, wo); !s) std::fprintf(stderr, "bench_blur: %s\n", s.message().c_str());
}

} // namespace

int main(int argc, char** argv) {
    std::vector<double> sigmas = {1, 2, 4, 8, 16, 32, 60};
    std::vector<std::string> methods = {"image", "fast-1.5", "fast-2", "fast-3", "exact"};
    std::vector<std::string> caseNames = {"sphere1024", "latlong2048", "sphere512"};
    std::string csvPath = "bench_blur.csv", pngPath = "bench_blur.png";
    int threads = 0;
    bool levels = false;
    std::string dumpDir;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "bench_blur: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--quick") {
            sigmas = {2, 8, 32};
            caseNames = {"sphere512"};
        } else if (a == "--csv") csvPath = next();
        else if (a == "--png") pngPath = next();
        else if (a == "--sigmas") {
            sigmas.clear();
            for (const auto& s : split(next())) sigmas.push_back(std::atof(s.c_str()));
        } else if (a == "--methods") methods = split(next());
        else if (a == "--cases") caseNames = split(next());
        else if (a == "--threads") threads = std::atoi(next().c_str());
        else if (a == "--levels") levels = true;
        else if (a == "--dump") dumpDir = next();
        else {
            std::fprintf(stderr, "bench_blur: unknown option %s\n", a.c_str());
            return 2;
        }
    }
    const std::map<std::string, Case> known = {
        {"sphere512", {"sphere512", Layout::Sphere, 512, 512}},
        {"sphere1024", {"sphere1024", Layout::Sphere, 1024, 1024}},
        {"sphere2048", {"sphere2048", Layout::Sphere, 2048, 2048}},
        {"latlong1024", {"latlong1024", Layout::LatLong, 1024, 512}},
        {"latlong2048", {"latlong2048", Layout::LatLong, 2048, 1024}},
    };
    const AnalyticEnvironment env = AnalyticEnvironment::random(7);
    std::vector<Row> rows;
    std::printf("%-12s %-9s %7s %10s %10s %10s %10s %6s\n", "case", "method", "sigma", "time_s", "rel_rmse", "flux_err",
                "rim_rmse", "workH");
    for (const auto& cn : caseNames) {
        if (!known.count(cn)) {
            std::fprintf(stderr, "bench_blur: unknown case %s\n", cn.c_str());
            return 2;
        }
        const Case c = known.at(cn);
        auto proj = makeProjection(c.layout, c.width, c.height);
        if (!proj) {
            std::fprintf(stderr, "bench_blur: %s\n", proj.message().c_str());
            return 1;
        }
        const Image input = renderAnalytic(env, **proj, 4, 0.0, threads);
        for (double sigmaDeg : sigmas) {
            const double kappa = kappaFromSigmaDeg(sigmaDeg);
            const Image reference = renderAnalytic(env, **proj, 4, kappa, threads);
            const auto kernel = makeGaussianKernel(kappa);
            for (const auto& m : methods) {
                BlurOptions opt;
                opt.threads = threads;
                if (m == "image") opt.method = BlurMethod::Image;
                else if (m == "auto") opt.method = BlurMethod::Auto;
                else if (m == "exact") opt.method = BlurMethod::Exact;
                else {
                    bool found = false;
                    for (const auto& t : blurTiers())
                        if (m == t.name) {
                            opt.method = BlurMethod::Exact;
                            opt.texelsPerSigma = t.texelsPerSigma;
                            found = true;
                        }
                    if (!found) {
                        std::fprintf(stderr, "bench_blur: unknown method %s\n", m.c_str());
                        return 2;
                    }
                }
                BlurStats st;
                const double t0 = now();
                auto out = blur(input, **proj, *kernel, **proj, opt, &st);
                const double t1 = now();
                if (!out) {
                    std::fprintf(stderr, "bench_blur: %s\n", out.message().c_str());
                    return 1;
                }
                const CompareResult e = compareSameLayout(*out, reference, **proj);
                if (!dumpDir.empty()) {
                    // Output, reference and |difference| ×10 relative to the reference's mean.
                    double mean = 0;
                    for (float v : reference.pixels) mean += v;
                    mean /= double(reference.pixels.size());
                    Image diff = *out;
                    for (size_t k = 0; k < diff.pixels.size(); ++k)
                        diff.pixels[k] = float(10.0 * std::abs(out->pixels[k] - reference.pixels[k]) / mean);
                    char name[256];
                    std::snprintf(name, sizeof name, "%s/%s_%s_%g", dumpDir.c_str(), c.name.c_str(), m.c_str(), sigmaDeg);
                    writeImage(std::string(name) + "_out.png", *out);
                    writeImage(std::string(name) + "_ref.png", reference);
                    WriteOptions lin;
                    lin.displayColorSpace = "linear";
                    writeImage(std::string(name) + "_diff.png", diff, lin);
                }
                Row r{c.name, m, sigmaDeg, t1 - t0, e.all.relRmse, e.all.fluxError, e.rim.relRmse, st.workHeight};
                rows.push_back(r);
                std::printf("%-12s %-9s %6.1f° %10.4f %10.3e %10.2e %10.3e %6d\n", r.caseName.c_str(), r.method.c_str(),
                            r.sigmaDeg, r.seconds, r.relRmse, r.fluxError, r.rimRmse, r.workHeight);
                std::fflush(stdout);
            }
        }
    }
    if (FILE* f = std::fopen(csvPath.c_str(), "w")) {
        std::fprintf(f, "case,method,sigma_deg,seconds,rel_rmse,flux_error,rim_rel_rmse,work_height\n");
        for (const auto& r : rows)
            std::fprintf(f, "%s,%s,%g,%.6f,%.6e,%.6e,%.6e,%d\n", r.caseName.c_str(), r.method.c_str(), r.sigmaDeg, r.seconds,
                         r.relRmse, r.fluxError, r.rimRmse, r.workHeight);
        std::fclose(f);
        std::printf("wrote %s\n", csvPath.c_str());
    }
    drawPlot(rows, methods, pngPath);
    std::printf("wrote %s\n", pngPath.c_str());

    if (levels) {
        // Cost of each level of a 6-level GGX chain and how it grows with the input size.
        std::printf("\n%-12s %6s %-22s %10s %6s\n", "input", "level", "kernel", "time_s", "workH");
        for (int n : {256, 512, 1024, 2048}) {
            auto proj = makeProjection(Layout::Sphere, n, n);
            const Image input = renderAnalytic(env, **proj, 2, 0.0, threads);
            const auto kernels = roughnessSchedule(6);
            for (size_t l = 0; l < kernels.size(); ++l) {
                BlurOptions opt;
                opt.threads = threads;
                BlurStats st;
                const double t0 = now();
                auto out = blur(input, **proj, *kernels[l], **proj, opt, &st);
                const double t1 = now();
                std::printf("sphere%-6d %6zu %-22s %10.4f %6d\n", n, l, kernels[l]->name().c_str(), t1 - t0, st.workHeight);
            }
            BlurOptions opt;
            opt.threads = threads;
            const double t0 = now();
            auto chain = blurChain(input, **proj, kernels, **proj, opt);
            std::printf("sphere%-6d chain of 6 (shared reductions): %.4f s\n", n, now() - t0);
        }
    }
    return 0;
}
