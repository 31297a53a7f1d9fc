// bench_crop_corpus: ball detection on a generated corpus of mirror-ball photos with a known
// answer (tests/corpus: its own ray tracer, random camera, ball, scene and sensor from a fixed
// seed), as `sphmap crop` runs it. Prints the outcome by scene kind against the targets:
//   within 0.25 px (centre and mean radius) on ≥ 95 % of the cases whose rim has contrast on
//   ≥ 40 % of the outline; confidently wrong (accepted, off by > 1 px) on ≤ 0.5 % of all cases.
// Usage: bench_crop_corpus [--count N] [--seed S] [--hdri DIR]... [--no-focal] [--keep DIR]
//                          [--min-side PX] [--max-side PX] [--verbose] [--csv FILE]
// Run from the repository root (data/courtyard.exr is one of the environments).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "crop_corpus.h"
#include "sphmap/detect.h"

using namespace sphmap;

namespace {

struct Row {
    int n = 0, contrast = 0, contrastOk = 0, ok = 0, near = 0, wrong = 0, refused = 0;
    double seconds = 0;
    std::vector<double> err;
    void add(const corpus::Case& c, bool accepted, double e, double s) {
        ++n;
        seconds += s;
        if (!accepted) ++refused;
        else if (e <= 0.25) ++ok;
        else if (e <= 1.0) ++near;
        else ++wrong;
        if (c.rimContrast >= 0.4) {
            ++contrast;
            if (accepted && e <= 0.25) ++contrastOk;
        }
        if (accepted) err.push_back(e);
    }
    void print(const std::string& name) const {
        std::vector<double> e = err;
        std::sort(e.begin(), e.end());
        const double med = e.empty() ? 0 : e[e.size() / 2];
        std::printf("%-22s %4d  %4d %6.1f%%  %4d %4d %4d %4d   %7.3f  %6.2f\n", name.c_str(), n, contrast,
                    contrast ? 100.0 * contrastOk / contrast : 0.0, ok, near, wrong, refused, med, n ? seconds / n : 0.0);
    }
};

} // namespace

int main(int argc, char** argv) {
    int count = 300, minSide = 640, maxSide = 1280;
    uint64_t seed = 1;
    bool focal = true, verbose = false;
    int only = -1;
    std::vector<std::string> hdriDirs;
    std::string keep, csv;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto next = [&]() -> std::string {
            if (i + 1 >= argc) { std::fprintf(stderr, "bench_crop_corpus: %s needs a value\n", a.c_str()); std::exit(2); }
            return argv[++i];
        };
        if (a == "--count") count = std::atoi(next().c_str());
        else if (a == "--seed") seed = std::strtoull(next().c_str(), nullptr, 10);
        else if (a == "--hdri") hdriDirs.push_back(next());
        else if (a == "--keep") keep = next();
        else if (a == "--csv") csv = next();
        else if (a == "--min-side") minSide = std::atoi(next().c_str());
        else if (a == "--max-side") maxSide = std::atoi(next().c_str());
        else if (a == "--no-focal") focal = false;
        else if (a == "--verbose") verbose = true;
        else if (a == "--case") only = std::atoi(next().c_str());
        else {
            std::fprintf(stderr, "usage: bench_crop_corpus [--count N] [--seed S] [--hdri DIR]... [--no-focal] [--keep DIR] "
                                 "[--min-side PX] [--max-side PX] [--verbose] [--csv FILE]\n");
            return 2;
        }
    }
    if (count <= 0 || minSide < 64 || maxSide < minSide) {
        std::fprintf(stderr, "bench_crop_corpus: bad --count/--min-side/--max-side\n");
        return 2;
    }
    std::vector<corpus::Environment> envs;
    try {
        envs = corpus::builtinEnvironments(".");
        for (const auto& d : hdriDirs) {
            auto more = corpus::folderEnvironments(d);
            envs.insert(envs.end(), std::make_move_iterator(more.begin()), std::make_move_iterator(more.end()));
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_crop_corpus: %s (run from the repository root)\n", e.what());
        return 1;
    }
    corpus::CorpusOptions opt;
    opt.seed = seed;
    opt.minSide = minSide;
    opt.maxSide = maxSide;
    opt.scratchDir = keep.empty() ? (std::filesystem::temp_directory_path() / "bench_crop_corpus").string() : keep;
    opt.keepFiles = !keep.empty();
    std::FILE* out = csv.empty() ? nullptr : std::fopen(csv.c_str(), "w");
    if (out) std::fprintf(out, "index,environment,background,stand,hand,hdr,jpeg,hfov,distance,off_axis,radius,in_frame,rim_contrast,"
                               "confidence,centre_err,radius_err,seconds,inlier,tight,rim_agree,contrast,gap,rms\n");
    std::map<std::string, Row> byEnv, byCond;
    Row all;
    std::printf("bench_crop_corpus: %d cases, seed %llu, %zu environments, focal length %s\n", count, (unsigned long long)seed,
                envs.size(), focal ? "given (the true --hfov)" : "not given");
    for (int i = 0; i < count; ++i) {
        if (only >= 0 && i != only) continue;
        corpus::Case c;
        try {
            c = corpus::makeCase(envs, opt, i);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "bench_crop_corpus: %s\n", e.what());
            return 1;
        }
        DetectOptions dopt;
        if (focal) dopt.camera = c.camera;
        const auto t0 = std::chrono::steady_clock::now();
        auto det = detectBall(c.photo, dopt);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const bool accepted = det && det->confidence >= 0.5;
        const double e = det ? corpus::outlineError(det->outline, c.truth).worst() : 1e9;
        all.add(c, accepted, e, s);
        byEnv[c.environment].add(c, accepted, e, s);
        byCond["background " + c.background].add(c, accepted, e, s);
        if (c.stand) byCond["stand"].add(c, accepted, e, s);
        if (c.hand) byCond["hand"].add(c, accepted, e, s);
        byCond[c.hdr ? "EXR" : "JPEG"].add(c, accepted, e, s);
        if (c.inFrame < 0.999) byCond["cut by the frame"].add(c, accepted, e, s);
        byCond[c.hfovDeg < 25 ? "hfov 8-25" : c.hfovDeg < 55 ? "hfov 25-55" : "hfov 55-90"].add(c, accepted, e, s);
        byCond[c.rimContrast >= 0.4 ? "rim contrast >= 40%" : "rim contrast < 40%"].add(c, accepted, e, s);
        if (out)
            std::fprintf(out, "%d,%s,%s,%d,%d,%d,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%.4f,%.3f", i, c.environment.c_str(),
                         c.background.c_str(), c.stand, c.hand, c.hdr, c.jpegQuality, c.hfovDeg, c.distanceRadii, c.offAxisDeg,
                         c.truth.meanRadius(), c.inFrame, c.rimContrast, det ? det->confidence : -1.0,
                         det ? corpus::outlineError(det->outline, c.truth).centre : -1.0,
                         det ? corpus::outlineError(det->outline, c.truth).radius : -1.0, s);
        if (out && det)
            std::fprintf(out, ",%.3f,%.3f,%.3f,%.3f,%.1f,%.3f\n", det->inlierFraction, det->tightFraction, det->rimAgreement,
                         det->edgeContrast, det->largestGapDeg, det->residualRmsPx);
        else if (out) std::fprintf(out, ",,,,,,\n");
        if (verbose || (accepted && e > 1.0)) {
            std::printf("  truth (%.2f, %.2f) a %.2f b %.2f\n", c.truth.center.x, c.truth.center.y, c.truth.semiMajor, c.truth.semiMinor);
            std::printf("%s%s\n  → %s", accepted && e > 1.0 ? "WRONG " : "", c.describe().c_str(),
                        det ? "" : det.message().c_str());
            if (det)
                std::printf("confidence %.2f, centre off %.3f px, radius off %.3f px%s%s\n", det->confidence,
                            corpus::outlineError(det->outline, c.truth).centre, corpus::outlineError(det->outline, c.truth).radius,
                            det->doubts.empty() ? "" : "; ", det->doubts.empty() ? "" : det->doubts[0].c_str());
            else std::printf("\n");
            if (det && verbose) {
                // Signed distances of the edge points to the truth (outward positive), by bin.
                int bins[9] = {0};
                for (const auto& e : det->edges) {
                    const double nr = c.truth.normalizedRadius(e.pos), len = glm::length(e.pos - c.truth.center);
                    const double d = len - len / nr;
                    bins[std::clamp(int(std::floor(d / 0.5)) + 4, 0, 8)]++;
                }
                std::printf("    edge points vs truth (0.5 px bins from -2): ");
                for (int b : bins) std::printf("%d ", b);
                std::printf("\n");
            }
            if (det && verbose)
                for (size_t k = 0; k < det->candidates.size() && k < 6; ++k) {
                    const auto& [o, sc] = det->candidates[k];
                    const auto ce = corpus::outlineError(o, c.truth);
                    std::printf("    candidate %zu: (%.1f, %.1f) r %.1f score %.3f (off %.1f / %.1f px)\n", k + 1, o.center.x, o.center.y,
                                o.meanRadius(), sc, ce.centre, ce.radius);
                }
        }
    }
    if (out) std::fclose(out);
    std::printf("\n%-22s %4s  %4s %7s  %4s %4s %4s %4s   %7s  %6s\n", "", "n", "rim", "≤0.25px", "ok", "near", "WRNG", "ref",
                "med px", "s/case");
    std::printf("%-22s %4s  %4s %7s  %4s %4s %4s %4s   %7s  %6s\n", "", "", "≥40%", "of rim", "", "≤1px", ">1px", "", "", "");
    for (const auto& [k, r] : byEnv) r.print(k);
    std::printf("\n");
    for (const auto& [k, r] : byCond) r.print(k);
    std::printf("\n");
    all.print("all");
    const double share = all.contrast ? double(all.contrastOk) / all.contrast : 0;
    std::printf("\ntargets: within 0.25 px on %.1f %% of the %d cases with rim contrast ≥ 40 %% (target ≥ 95 %%); confidently wrong "
                "%d of %d = %.2f %% (target ≤ 0.5 %%)\n",
                100 * share, all.contrast, all.wrong, all.n, 100.0 * all.wrong / all.n);
    return 0;
}
