// The real `sphmap crop` and `sphmap merge` binaries on real files: outputs, JSON, exit codes,
// error messages.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <vector>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "sphmap/io.h"

using namespace sphmap;

namespace {

const std::string kBin = SPHMAP_BIN;
const std::string kRender = std::string(SPHMAP_SOURCE_DIR) + "/data/renders/venice_persp_povray.exr";

// One folder per test case: ctest runs the cases of this program in parallel processes, and a
// shared stdout.txt (or output name) let one case truncate another's.
std::string tmp(const std::string& name) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string dir = std::string(SPHMAP_TEST_TMP) + "/crop_cli/" + (info ? info->name() : "shared");
    std::filesystem::create_directories(dir);
    return dir + "/" + name;
}

struct RunResult {
    int code = -1;
    std::string out, err;
};

RunResult run(const std::string& args) {
    const std::string o = tmp("stdout.txt"), e = tmp("stderr.txt");
    const int status = std::system((kBin + " " + args + " > " + o + " 2> " + e).c_str());
    RunResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream fo(o), fe(e);
    std::stringstream so, se;
    so << fo.rdbuf();
    se << fe.rdbuf();
    r.out = so.str();
    r.err = se.str();
    return r;
}

double jsonNumber(const std::string& json, const std::string& key) {
    std::smatch m;
    if (!std::regex_search(json, m, std::regex("\"" + key + "\":\\s*([-0-9.eE]+)"))) return NAN;
    return std::stod(m[1]);
}

TEST(CropCli, RenderToLatlongWithJson) {
    const std::string out = tmp("venice_ll.exr"), overlay = tmp("venice_overlay.png");
    const RunResult r = run("crop " + kRender + " -o " + out + " --hfov 30 --json --quiet --debug-overlay " + overlay);
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    // Detection on this render lands within 0.7 px of the truth (test_crop_render).
    EXPECT_NEAR(j["center"][0].get<double>(), 256.0, 0.7);
    EXPECT_NEAR(j["center"][1].get<double>(), 256.0, 0.7);
    // The detector's candidates, best first, each with its outline and score; the best is the
    // ball the fit was refined from.
    const nlohmann::json& cands = j["candidates"];
    ASSERT_TRUE(cands.is_array() && !cands.empty()) << r.out;
    for (size_t i = 0; i < cands.size(); ++i) {
        for (const char* key : {"center", "radius", "semi_axes", "angle_deg", "score"}) EXPECT_TRUE(cands[i].contains(key)) << key;
        EXPECT_EQ(cands[i]["center"].size(), 2u);
        EXPECT_EQ(cands[i]["semi_axes"].size(), 2u);
        if (i > 0) EXPECT_LE(cands[i]["score"].get<double>(), cands[i - 1]["score"].get<double>()) << r.out;
    }
    EXPECT_NEAR(cands[0]["center"][0].get<double>(), 256.0, 3.0) << r.out;
    EXPECT_NEAR(cands[0]["center"][1].get<double>(), 256.0, 3.0) << r.out;
    EXPECT_NEAR(cands[0]["radius"].get<double>(), 195.0, 3.0) << r.out;
    EXPECT_NEAR(jsonNumber(r.out, "radius"), 195.0, 0.8);
    EXPECT_GT(jsonNumber(r.out, "confidence"), 0.8);
    // β = asin(1/5) = 11.54°, and the focal length from the 30° field of view.
    EXPECT_NEAR(jsonNumber(r.out, "half_angle_deg"), 11.537, 0.05);
    EXPECT_NEAR(jsonNumber(r.out, "focal_px"), 955.4, 0.1);
    EXPECT_GT(jsonNumber(r.out, "texels"), 0);  // the blind cone
    auto img = readImage(out);
    ASSERT_TRUE(img.ok()) << img.message();
    // Default size: about π·R wide (R ≈ 195 px).
    EXPECT_NEAR(img->image.width, 3.14159 * 195, 4);
    EXPECT_EQ(img->image.width, 2 * img->image.height);
    ASSERT_EQ(img->image.channels, 4);
    // Alpha: 1 in front (+z, the image centre), 0 straight behind (−z, the left/right edges).
    const auto& im = img->image;
    EXPECT_EQ(im.at(im.width / 2, im.height / 2)[3], 1.0f);
    EXPECT_EQ(im.at(0, im.height / 2)[3], 0.0f);
    EXPECT_TRUE(std::filesystem::exists(overlay));
}

TEST(CropCli, GivenCircleOtherLayoutsAndOrthographicWarning) {
    const std::string out = tmp("venice_cube.exr");
    RunResult r = run("crop " + kRender + " -o " + out + " --to cube --size 64 --circle 256,256,195 --focal-px 955.4 --quiet");
    ASSERT_EQ(r.code, 0) << r.err;
    auto img = readImage(out);
    ASSERT_TRUE(img.ok());
    EXPECT_EQ(img->image.width, 64);
    EXPECT_EQ(img->image.height, 6 * 64);
    // Without a focal length: orthographic, with a warning that states the error.
    r = run("crop " + kRender + " -o " + tmp("ortho.exr") + " --to sphere --size 128 --circle 256,256,195");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("orthographic"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("β at the rim"), std::string::npos) << r.err;
}

TEST(CropCli, TwoViewsFuseWithoutABlindCone) {
    const std::string dir = std::string(SPHMAP_SOURCE_DIR) + "/data/renders/";
    const RunResult r = run("crop " + dir + "venice_view0_fov30.jpg " + dir + "venice_view90_fov30.jpg -o " + tmp("fused.exr") +
                            " --hfov 30 --rotate-2 90,0,0 --json --quiet");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(jsonNumber(r.out, "uncovered_texels"), 0.0) << r.out;
    auto img = readImage(tmp("fused.exr"));
    ASSERT_TRUE(img.ok());
    ASSERT_EQ(img->image.channels, 4);
    // Straight behind the first camera's ball (−z, the latlong's left edge) is seen by the second.
    EXPECT_EQ(img->image.at(0, img->image.height / 2)[3], 1.0f);
    EXPECT_EQ(run("crop " + dir + "venice_view0_fov30.jpg -o " + tmp("f1.exr") + " --hfov 30 --rotate-2 90,0,0").code, 2);
}

TEST(CropCli, TwoViewsFindTheirRotation) {
    // No --rotate-2: two photos that are not brackets (no EXIF exposure times, no --times) are
    // two views, and the second camera's rotation is found by matching features.
    const std::string dir = std::string(SPHMAP_SOURCE_DIR) + "/data/renders/";
    const std::string views = dir + "venice_view0_fov30.jpg " + dir + "venice_view90_fov30.jpg";
    for (const std::string extra : {"", " --rotate-2 auto"}) {
        const std::string out = tmp("found.exr");
        std::filesystem::remove(out);
        const RunResult r = run("crop " + views + " -o " + out + " --hfov 30 --json" + extra);
        ASSERT_EQ(r.code, 0) << r.err;
        const nlohmann::json j = nlohmann::json::parse(r.out);
        const nlohmann::json& ypr = j["rotation_2"]["yaw_pitch_roll_deg"];
        ASSERT_EQ(ypr.size(), 3u) << r.out;
        // The truth is 90,0,0; test_view_align measures 0.09° of error on this pair (bound there 0.6°).
        EXPECT_NEAR(ypr[0].get<double>(), 90.0, 1.0);
        EXPECT_NEAR(ypr[1].get<double>(), 0.0, 1.0);
        EXPECT_NEAR(ypr[2].get<double>(), 0.0, 1.0);
        EXPECT_NE(r.out.find("\"source\": \"found\""), std::string::npos) << r.out;
        EXPECT_GE(jsonNumber(r.out, "inliers"), 40.0) << r.out;  // measured 94 of 97 matches
        EXPECT_LT(jsonNumber(r.out, "rms_deg"), 1.0) << r.out;   // measured 0.19°
        EXPECT_EQ(jsonNumber(r.out, "uncovered_texels"), 0.0) << r.out;
        // stderr says what was found, in --rotate-2's own spelling.
        EXPECT_TRUE(std::regex_search(r.err, std::regex("found the second camera's rotation: --rotate-2 [-0-9.]+,[-0-9.]+,[-0-9.]+ \\(")))
            << r.err;
        auto img = readImage(out);
        ASSERT_TRUE(img.ok());
        EXPECT_EQ(img->image.at(0, img->image.height / 2)[3], 1.0f);  // behind the first ball: seen by the second
    }
    // A given --rotate-2 is used as given.
    RunResult r = run("crop " + views + " -o " + tmp("given.exr") + " --hfov 30 --rotate-2 90,0,0 --json --quiet");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("\"source\": \"--rotate-2\""), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("inliers"), std::string::npos) << r.out;
    r = run("crop " + views + " -o " + tmp("given.exr") + " --hfov 30 --rotate-2 sideways");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("auto"), std::string::npos) << r.err;
    // Taken as views without being asked: errors say so, and how to get brackets instead.
    r = run("crop " + views + " -o " + tmp("given.exr"));
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("focal length"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("for brackets give --times"), std::string::npos) << r.err;
    // With --times the two photos are brackets, as before (and these two do not line up).
    r = run("crop " + views + " -o " + tmp("brackets.exr") + " --hfov 30 --times 0.01,0.04");
    EXPECT_NE(r.err.find("bracket"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("rotation"), std::string::npos) << r.err;
}

TEST(CropCli, TwoUnrelatedPhotosAskForTheRotation) {
    // The Venice render and a real photo of a ball elsewhere: no rotation to find.
    const std::string out = tmp("unrelated.exr");
    std::filesystem::remove(out);
    const RunResult r = run("crop " + std::string(SPHMAP_SOURCE_DIR) + "/data/renders/venice_view0_fov30.jpg " +
                            std::string(SPHMAP_SOURCE_DIR) + "/data/gene_miller.jpg -o " + out + " --hfov 30");
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("sphmap crop: error:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("may not overlap"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--rotate-2 yaw,pitch,roll"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(CropCli, BadInputGivesClearErrors) {
    RunResult r = run("crop " + kRender + " -o " + tmp("x.exr") + " --circle 256,abc,195");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("--circle"), std::string::npos) << r.err;
    r = run("crop " + kRender + " -o " + tmp("x.exr") + " --hfov 30 --focal-px 900");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("one way only"), std::string::npos) << r.err;
    r = run("crop /nonexistent/ball.jpg -o " + tmp("x.exr"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("sphmap crop: error:"), std::string::npos) << r.err;
    r = run("crop " + kRender + " -o " + kRender + " --hfov 30");
    EXPECT_NE(r.code, 0);  // never overwrite the input
    // A photo without a ball: refuse rather than unwrap a wrong circle.
    const std::string flat = tmp("flat.exr");
    std::filesystem::remove(tmp("flat_ll.exr"));
    ASSERT_TRUE(writeImage(flat, Image(300, 200, 3, 0.25f)).ok());
    r = run("crop " + flat + " -o " + tmp("flat_ll.exr") + " --hfov 40");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("ball"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp("flat_ll.exr")));
}

TEST(CropCli, MergeBracketsAndCatchAShift) {
    // Three brackets, two stops apart, of a real HDR (sRGB codes, 8-bit PNG); a second set with
    // the longest bracket moved 5 px to the right.
    auto hdr = readImage(std::string(SPHMAP_SOURCE_DIR) + "/tests/data/hdri/studio.exr");
    ASSERT_TRUE(hdr.ok()) << hdr.message();
    const Image& src = hdr->image;
    double mean = 0;
    for (size_t i = 0; i < src.pixelCount(); ++i) mean += src.pixels[i * size_t(src.channels) + 1];
    const double k = 0.18 / (mean / double(src.pixelCount()));
    const auto bracket = [&](double t, int shift) {
        Image img(src.width, src.height, 3);
        for (int y = 0; y < src.height; ++y)
            for (int x = 0; x < src.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    const int sx = std::clamp(x - shift, 0, src.width - 1);
                    const double e = std::clamp(src.at(sx, y)[c] * k * t, 0.0, 1.0);
                    img.at(x, y)[c] = float(e <= 0.0031308 ? 12.92 * e : 1.055 * std::pow(e, 1 / 2.4) - 0.055);
                }
        return img;
    };
    std::string names, shifted;
    const double times[] = {0.25, 1.0, 4.0};
    for (int i = 0; i < 3; ++i) {
        const std::string p = tmp("b" + std::to_string(i) + ".png"), q = tmp("s" + std::to_string(i) + ".png");
        WriteOptions wo;
        wo.displayColorSpace = "linear";  // the values are already sRGB-encoded
        ASSERT_TRUE(writeImage(p, bracket(times[i], 0), wo).ok());
        ASSERT_TRUE(writeImage(q, bracket(times[i], i == 2 ? 5 : 0), wo).ok());
        names += " " + p;
        shifted += " " + q;
    }
    RunResult r = run("merge" + names + " -o " + tmp("merged.exr") + " --times 0.25,1,4 --quiet");
    ASSERT_EQ(r.code, 0) << r.err;
    auto m = readImage(tmp("merged.exr"));
    ASSERT_TRUE(m.ok());
    // Back to the scaled HDR: 8-bit quantisation over three brackets (test_merge: 0.3 % median).
    std::vector<double> rel;
    for (size_t i = 0; i < src.pixels.size(); i += 5) {
        const double truth = src.pixels[i] * k;
        if (truth > 0.01 && truth < 3.0) rel.push_back(std::abs(m->image.pixels[i] - truth) / truth);
    }
    std::sort(rel.begin(), rel.end());
    EXPECT_LT(rel[rel.size() / 2], 0.01);
    std::filesystem::remove(tmp("merged_s.exr"));  // left by an earlier run's --align step
    r = run("merge" + shifted + " -o " + tmp("merged_s.exr") + " --times 0.25,1,4");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("misaligned"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp("merged_s.exr")));
    r = run("merge" + shifted + " -o " + tmp("merged_s.exr") + " --times 0.25,1,4 --align --quiet");
    EXPECT_EQ(r.code, 0) << r.err;
    r = run("merge" + names + " -o " + tmp("m.exr") + " --times 0.25,1");
    EXPECT_EQ(r.code, 2);
}

} // namespace
