// `sphmap crop` as a user meets it on photos it was not tuned on: RGBA and gray views fused
// like RGB ones, the exact cone fitted where the focal length is known, a refusal that names
// its candidates, and --candidate N taking one of them.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "crop_corpus.h"
#include "sphmap/io.h"
#include "test_support.h"

using namespace sphmap;

namespace {

const std::string kViews = std::string(SPHMAP_SOURCE_DIR) + "/data/renders/";

// The JPEG view rewritten as `channels` channels (1, 3 or 4; alpha 1), as EXR.
std::string asChannels(const std::string& jpeg, int channels, const std::string& out) {
    auto in = readImage(jpeg);
    EXPECT_TRUE(in.ok()) << in.message();
    Image img(in->image.width, in->image.height, channels);
    for (size_t p = 0; p < img.pixelCount(); ++p) {
        const float* s = in->image.pixels.data() + p * size_t(in->image.channels);
        float* d = img.pixels.data() + p * size_t(channels);
        if (channels == 1) d[0] = 0.2126f * s[0] + 0.7152f * s[1] + 0.0722f * s[2];
        else for (int c = 0; c < 3; ++c) d[c] = s[c];
        if (channels == 4) d[3] = 1.0f;
    }
    EXPECT_TRUE(writeImage(out, img).ok());
    return out;
}

// Two views 90° apart as RGBA EXR (what renderers write) and as gray: the fusion takes them as
// it takes RGB, and the fused map covers the whole sphere (no blind cone).
TEST(CropAcquisition, TwoViewsFuseFromRgbaAndGray) {
    const std::string dir = test::scratch("acq_views");
    for (int channels : {4, 1}) {
        const std::string a = asChannels(kViews + "venice_view0_fov30.jpg", channels, dir + "/v0_" + std::to_string(channels) + ".exr");
        const std::string b = asChannels(kViews + "venice_view90_fov30.jpg", channels, dir + "/v90_" + std::to_string(channels) + ".exr");
        const std::string out = dir + "/fused_" + std::to_string(channels) + ".exr";
        const auto r = test::sphmap("crop " + a + " " + b + " -o " + out + " --hfov 30 --rotate-2 90,0,0 --size 256x128 --json");
        ASSERT_EQ(r.exitCode, 0) << channels << " channels: " << r.output;
        EXPECT_NE(r.output.find("0 texels seen by neither"), std::string::npos) << r.output;
        EXPECT_TRUE(std::filesystem::exists(out));
    }
}

// With --hfov the detection fits the cone (the JSON says so) and finds the off-axis render's
// ellipse; the corpus-free check: the outline from the cone the JSON reports equals the one
// the corpus's own conic gives for it.
TEST(CropAcquisition, KnownFocalLengthFitsTheCone) {
    const std::string dir = test::scratch("acq_cone");
    const auto r = test::sphmap("crop " + kViews + "venice_offaxis_fov50.jpg -o " + dir + "/o.exr --hfov 50 --size 64x32 --json");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
    EXPECT_EQ(j["outline_source"], "detected cone");
    ASSERT_TRUE(j["candidates"].is_array());
    ASSERT_GE(j["candidates"].size(), 1u);
    // The first candidate is the chosen outline.
    EXPECT_NEAR(j["candidates"][0]["center"][0].get<double>(), j["center"][0].get<double>(), 1e-3);
    const auto& ax = j["camera"]["ball_axis"];
    const double f = j["camera"]["focal_px"];
    const double W = j["width"], H = j["height"];
    const double beta = std::asin(1.0 / j["camera"]["ball_distance_radii"].get<double>());
    const BallOutline o = corpus::silhouette(PinholeCamera{f, Vec2(0.5 * W, 0.5 * H)}, Vec3(ax[0], ax[1], ax[2]), beta);
    // The JSON rounds the axis to 1e-6 and the distance to 1e-4 radii: a few thousandths of a pixel.
    EXPECT_NEAR(o.center.x, j["center"][0].get<double>(), 0.02);
    EXPECT_NEAR(o.center.y, j["center"][1].get<double>(), 0.02);
    EXPECT_NEAR(o.semiMajor, j["semi_axes"][0].get<double>(), 0.02);
    EXPECT_NEAR(o.semiMinor, j["semi_axes"][1].get<double>(), 0.02);
    EXPECT_GT(o.semiMajor - o.semiMinor, 1.0);  // off axis: an ellipse, not a circle
}

// A photo with two equally good balls side by side: the detector cannot tell which one is
// meant, refuses (exit 1), names both as candidates with --candidate N, and the overlay is
// written; --candidate 2 then takes the other one.
TEST(CropAcquisition, RefusalNamesCandidatesAndCandidateTakesOne) {
    const std::string dir = test::scratch("acq_two_balls");
    auto in = readImage(kViews + "venice_view0_fov30.jpg");
    ASSERT_TRUE(in.ok());
    const Image& v = in->image;
    Image two(2 * v.width, v.height, 3);
    for (int y = 0; y < v.height; ++y)
        for (int x = 0; x < 2 * v.width; ++x)
            for (int c = 0; c < 3; ++c) two.at(x, y)[c] = v.at(x % v.width, y)[c];
    const std::string photo = dir + "/two.exr";
    ASSERT_TRUE(writeImage(photo, two).ok());
    auto r = test::sphmap("crop " + photo + " -o " + dir + "/o.exr --debug-overlay " + dir + "/overlay.png --size 64x32");
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_NE(r.output.find("Candidates: 1: centre"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("; 2: centre"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("--candidate N"), std::string::npos) << r.output;
    EXPECT_TRUE(std::filesystem::exists(dir + "/overlay.png"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/o.exr"));
    double x1 = 0, x2 = 0;
    for (int k : {1, 2}) {
        r = test::sphmap("crop " + photo + " -o " + dir + "/o" + std::to_string(k) + ".exr --candidate " + std::to_string(k) +
                         " --size 64x32 --json");
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const auto j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
        (k == 1 ? x1 : x2) = j["center"][0].get<double>();
        // Either ball, to the precision of one: centres at 256 and 768, radius 195.0.
        EXPECT_NEAR(std::fmod(j["center"][0].get<double>(), 512.0), 256.0, 0.5) << r.output;
        EXPECT_NEAR(j["radius"].get<double>(), 195.0, 0.5) << r.output;
    }
    EXPECT_GT(std::abs(x1 - x2), 400.0);  // the two picks are the two balls
    r = test::sphmap("crop " + photo + " -o " + dir + "/o9.exr --candidate 99");
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("--candidate 99"), std::string::npos) << r.output;
}

} // namespace
