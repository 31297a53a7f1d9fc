// sphmap info: what a file holds.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>

#include "command.h"

namespace sphmap::cli {
namespace {

struct InfoArgs {
    std::vector<std::string> inputs;
    bool json = false;
    InputOptions in;
};

int runInfo(const InfoArgs& a) {
    int rc = kExitOk;
    Json all = Json::array();
    checkInputOptions(a.in);
    for (size_t k = 0; k < a.inputs.size(); ++k) {
        const std::string& path = a.inputs[k];
        ReadOptions ro{.colorSpace = a.in.colorSpace, .maxPixels = a.in.maxPixels, .keepChannels = true, .threads = globals().threads};
        auto r = readImage(path, ro);
        if (!r) {
            std::cerr << "sphmap info: error: " << r.message() << "\n";
            rc = kExitFailure;
            continue;
        }
        const Image& img = r->image;
        const FileInfo& fi = r->info;
        // Layout: the attribute, else the aspect ratio.
        std::string layout = "unknown", why;
        if (fi.layoutAttribute) {
            layout = std::string(layoutName(*fi.layoutAttribute));
            why = "from the file's layout attribute";
        } else if (auto g = guessLayoutFromSize(img.width, img.height)) {
            layout = std::string(layoutName(*g));
            why = "guessed from the aspect ratio";
        } else {
            why = "no attribute and no layout has this aspect ratio";
        }
        const BadPixelCounts bad = countBadPixels(img);
        const int nc = img.channels;
        std::vector<double> mn(nc, std::numeric_limits<double>::infinity()), mx(nc, -std::numeric_limits<double>::infinity()), sum(nc, 0);
        std::vector<size_t> finite(nc, 0);
        for (size_t i = 0; i < img.pixelCount(); ++i)
            for (int c = 0; c < nc; ++c) {
                const double v = img.pixels[i * nc + c];
                if (!std::isfinite(v)) continue;
                mn[c] = std::min(mn[c], v);
                mx[c] = std::max(mx[c], v);
                sum[c] += v;
                ++finite[c];
            }
        const auto chanName = [nc](int c) -> std::string {
            static const char* rgba[] = {"R", "G", "B", "A"};
            if (nc == 1) return "Y";
            if (nc == 2) return c == 0 ? "Y" : "A";
            return rgba[c];
        };
        if (a.json) {
            Json j{{"file", path},
                   {"format", fi.format},
                   {"width", img.width},
                   {"height", img.height},
                   {"channels", fi.fileChannels},
                   {"pixel_type", fi.pixelType},
                   {"compression", fi.compression.empty() ? Json(nullptr) : Json(fi.compression)},
                   {"layout", layout},
                   {"layout_reason", why},
                   {"colorspace", fi.colorSpaceApplied},
                   {"nan", bad.nan},
                   {"inf", bad.inf},
                   {"negative", bad.negative}};
            Json stats = Json::object();
            for (int c = 0; c < nc; ++c)
                stats[chanName(c)] = Json{{"min", finite[c] ? mn[c] : 0.0},
                                          {"max", finite[c] ? mx[c] : 0.0},
                                          {"mean", finite[c] ? sum[c] / double(finite[c]) : 0.0}};
            j["stats"] = std::move(stats);
            if (fi.exposureTime) j["exposure_time"] = *fi.exposureTime;
            if (fi.focalLengthMm) j["focal_length_mm"] = *fi.focalLengthMm;
            if (fi.focalLength35mm) j["focal_length_35mm"] = *fi.focalLength35mm;
            all.push_back(std::move(j));
            continue;
        }
        std::printf("%s\n", path.c_str());
        std::printf("  format      %s, %s, %d channel%s%s%s%s\n", fi.format.c_str(), fi.pixelType.c_str(), fi.fileChannels,
                    fi.fileChannels == 1 ? "" : "s", fi.compression.empty() ? "" : (", " + fi.compression + " compression").c_str(),
                    fi.tiled ? ", tiled" : "",
                    fi.subimages > 1 ? (", " + std::to_string(fi.subimages) + " subimages (the first is read)").c_str() : "");
        std::printf("  size        %d × %d\n", img.width, img.height);
        std::printf("  layout      %s (%s)\n", layout.c_str(), why.c_str());
        std::printf("  colour      read as %s\n", fi.colorSpaceApplied == "linear" ? "linear" : ("linearised from " + fi.colorSpaceApplied).c_str());
        for (int c = 0; c < nc; ++c)
            std::printf("  %-11s min %-12.6g max %-12.6g mean %.6g\n", chanName(c).c_str(), finite[c] ? mn[c] : 0.0,
                        finite[c] ? mx[c] : 0.0, finite[c] ? sum[c] / finite[c] : 0.0);
        std::printf("  bad values  %zu NaN, %zu Inf, %zu negative", bad.nan, bad.inf, bad.negative);
        if (bad.total()) std::printf(" (first NaN/Inf at pixel %ld, %ld)", bad.firstBadX, bad.firstBadY);
        std::printf("\n");
        if (fi.exposureTime || fi.focalLengthMm || fi.focalLength35mm) {
            std::printf("  exif       ");
            if (fi.exposureTime) std::printf(" exposure %g s", *fi.exposureTime);
            if (fi.fNumber) std::printf(" f/%g", *fi.fNumber);
            if (fi.focalLengthMm) std::printf(" focal %g mm", *fi.focalLengthMm);
            if (fi.focalLength35mm) std::printf(" (%g mm equiv.)", *fi.focalLength35mm);
            std::printf("\n");
        }
    }
    // One object for one file, an array of them for several (files that failed are left out).
    if (a.json && !all.empty()) printJson(a.inputs.size() == 1 ? all[0] : all);
    return rc;
}

std::function<int()> setupInfo(CLI::App& app) {
    auto a = std::make_shared<InfoArgs>();
    app.add_option("inputs", a->inputs, "Image files")->required();
    app.add_flag("--json", a->json, "Print the figures as JSON: one object, or an array of one per file");
    addInputOptions(app, a->in);
    app.footer(R"(Examples:
  sphmap info probe.exr
  sphmap info ball.jpg --json)");
    return [a] { return runInfo(*a); };
}

const bool registered = registerCommand({"info", "Show what a file holds: layout, size, type, range, bad values", 50, setupInfo});

} // namespace
} // namespace sphmap::cli
