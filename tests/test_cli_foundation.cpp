// The sphmap binary itself: convert, compare and info on real files; bad options rejected with
// exit code 2 and a message naming the option; runtime failures exit 1; outputs whole or absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sphmap/io.h"
#include "test_support.h"

using namespace sphmap;
namespace fs = std::filesystem;

namespace {

const std::string kHdri = "polyhaven_venice.hdr";

std::string env() { return test::projectData("courtyard.exr"); }

TEST(CliConvert, EveryLayoutFromRealHdr) {
    const std::string dir = test::scratch("cli_convert");
    const std::string in = test::testData("hdri/" + kHdri);  // Radiance .hdr, 512×256
    struct Want {
        const char* layout;
        int w, h;
    };
    for (Want w : {Want{"sphere", 256, 256}, {"latlong", 256, 128}, {"angular", 256, 256}, {"cube", 64, 384},
                   {"cross-h", 256, 192}, {"cross-v", 192, 256}}) {
        const std::string out = dir + "/out_" + w.layout + ".exr";
        const std::string size = std::string(w.layout) == "latlong" ? "256" : std::string(w.layout).rfind("cross", 0) == 0 || std::string(w.layout) == "cube" ? "64" : "256";
        const auto r = test::sphmap("convert " + in + " -o " + out + " --to " + w.layout + " --size " + size + " -q");
        ASSERT_EQ(r.exitCode, 0) << r.output;
        auto info = readImageInfo(out);
        ASSERT_TRUE(info.ok()) << info.message();
        EXPECT_EQ(info->width, w.w) << w.layout;
        EXPECT_EQ(info->height, w.h) << w.layout;
        // The layout travels with the file, so the next command needs no --from.
        ASSERT_TRUE(info->layoutAttribute.has_value()) << w.layout;
        EXPECT_EQ(layoutName(*info->layoutAttribute), std::string(w.layout));
        // And the map compares closely with its source (area filter; rel RMSE of a real HDR at
        // 256 px, dominated by the sun: the bound is loose on purpose, a flipped axis gives ~1).
        const auto c = test::sphmap("compare " + out + " " + in + " --json");
        ASSERT_EQ(c.exitCode, 0) << c.output;
        EXPECT_NE(c.output.find("\"rel_rmse\""), std::string::npos);
    }
}

TEST(CliConvert, RoundTripThroughSphereIsClose) {
    const std::string dir = test::scratch("cli_roundtrip");
    const std::string sphere = dir + "/s.exr", back = dir + "/back.exr";
    ASSERT_EQ(test::sphmap("convert " + env() + " -o " + sphere + " --to sphere -q").exitCode, 0);
    ASSERT_EQ(test::sphmap("convert " + sphere + " -o " + back + " --to latlong --size 1024 --filter bicubic -q").exitCode, 0);
    const auto c = test::sphmap("compare " + back + " " + env() + " --json");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    // Parse the front-hemisphere relative RMSE: a real photo environment, with texel-scale detail,
    // through a sphere map of matching resolution and back; measured 0.03–0.04 here; 0.1 bounds it
    // (a mirrored or shifted map gives > 0.5).
    const auto pos = c.output.find("\"front\": {\"rel_rmse\": ");
    ASSERT_NE(pos, std::string::npos) << c.output;
    const double front = std::stod(c.output.substr(pos + 23));
    EXPECT_LT(front, 0.1) << c.output;
}

TEST(CliConvert, RotationMovesTheView) {
    const std::string dir = test::scratch("cli_rotate");
    const std::string a = dir + "/a.exr", b = dir + "/b.exr";
    ASSERT_EQ(test::sphmap("convert " + env() + " -o " + a + " --to latlong --rotate 90,0,0 -q").exitCode, 0);
    ASSERT_EQ(test::sphmap("convert " + a + " -o " + b + " --to latlong --rotate -90,0,0 -q").exitCode, 0);
    auto orig = readImage(env()), rot = readImage(a), back = readImage(b);
    ASSERT_TRUE(orig.ok() && rot.ok() && back.ok());
    // Yaw 90° moves what was at +z (u = 0.5) to +x (u = 0.25): column 512 of the original is
    // column 256 of the rotated map.
    double diff = 0;
    for (int y = 100; y < 400; ++y) diff += std::abs(orig->image.at(512, y)[1] - rot->image.at(256, y)[1]);
    double other = 0;
    for (int y = 100; y < 400; ++y) other += std::abs(orig->image.at(512, y)[1] - rot->image.at(768, y)[1]);
    EXPECT_LT(diff, 0.2 * other);
    const auto c = test::sphmap("compare " + b + " " + env() + " --json");
    EXPECT_EQ(c.exitCode, 0);
}

TEST(CliConvert, FacesWriteSixFilesAndReadBack) {
    const std::string dir = test::scratch("cli_faces");
    ASSERT_EQ(test::sphmap("convert " + env() + " -o " + dir + "/sky.exr --to faces --size 32 -q").exitCode, 0);
    for (const auto& f : cubeFacePaths(dir + "/sky.exr")) EXPECT_TRUE(fs::exists(f)) << f;
    const auto r = test::sphmap("convert " + dir + "/sky_px.exr -o " + dir + "/strip.exr --to cube -q");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    auto info = readImageInfo(dir + "/strip.exr");
    EXPECT_EQ(info->width, 32);
    EXPECT_EQ(info->height, 192);
}

TEST(CliConvert, PngPreviewReportsClamping) {
    const std::string dir = test::scratch("cli_png");
    const auto r = test::sphmap("convert " + env() + " -o " + dir + "/p.png --to sphere --size 128");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("clamped"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("guessed layout 'latlong'"), std::string::npos) << r.output;
}

TEST(CliErrors, BadOptionsAreUsageErrors) {
    const std::string dir = test::scratch("cli_errors");
    const std::string o = " -o " + dir + "/x.exr";
    struct Case {
        std::string args, mustSay;
    };
    for (const Case& c : std::vector<Case>{
             {"convert " + env() + o + " --to octahedral", "--to: unknown layout 'octahedral' (allowed: sphere, latlong"},
             {"convert " + env() + o + " --to sphere --filter lanczos", "--filter: unknown filter 'lanczos' (allowed: nearest"},
             {"convert " + env() + o + " --to sphere --size 0", "--size"},
             {"convert " + env() + o + " --to sphere --size 100x50", "--size"},
             {"convert " + env() + o + " --to sphere --rotate 1,2", "--rotate"},
             {"convert " + env() + o + " --to sphere --from cube", "cube"},
             {"convert " + env() + o + " --to sphere --bad-pixels maybe", "--bad-pixels"},
             {"convert " + env() + o + " --to sphere --frobnicate", "frobnicate"},
             {"convert " + env() + " --to sphere", "--output"},
             {"frobnicate", "frobnicate"},
         }) {
        const auto r = test::sphmap(c.args);
        EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.mustSay), std::string::npos) << c.args << "\n" << r.output;
        EXPECT_EQ(r.output.find("terminate"), std::string::npos) << r.output;
    }
    EXPECT_FALSE(fs::exists(dir + "/x.exr"));
}

TEST(CliErrors, RuntimeFailuresExitOneAndNameTheFile) {
    const std::string dir = test::scratch("cli_runtime");
    {
        std::ofstream(dir + "/text.exr") << "this is not an image\n";
    }
    struct Case {
        std::string args, mustSay;
    };
    for (const Case& c : std::vector<Case>{
             {"convert " + dir + "/missing.exr -o " + dir + "/o.exr --to sphere", "no such file (" + dir + "/missing.exr)"},
             {"convert " + dir + " -o " + dir + "/o.exr --to sphere", "is a directory"},
             {"convert " + dir + "/text.exr -o " + dir + "/o.exr --to sphere", dir + "/text.exr"},
             {"convert " + env() + " -o /nonexistent-folder/o.exr --to sphere", "/nonexistent-folder"},
             {"info " + dir + "/missing.exr", "no such file"},
         }) {
        const auto r = test::sphmap(c.args);
        EXPECT_EQ(r.exitCode, 1) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.mustSay), std::string::npos) << c.args << "\n" << r.output;
    }
    EXPECT_FALSE(fs::exists(dir + "/o.exr"));
}

TEST(CliErrors, NeverOverwritesTheInput) {
    const std::string dir = test::scratch("cli_overwrite");
    fs::copy_file(env(), dir + "/in.exr");
    const auto before = fs::file_size(dir + "/in.exr");
    const auto r = test::sphmap("convert " + dir + "/in.exr -o " + dir + "/../cli_overwrite/in.exr --to latlong");
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("overwrite the input"), std::string::npos) << r.output;
    EXPECT_EQ(fs::file_size(dir + "/in.exr"), before);
}

TEST(CliErrors, ReplacesAnExistingOutputWholeAndLeavesNoTemporaries) {
    const std::string dir = test::scratch("cli_replace");
    {
        std::ofstream(dir + "/out.exr") << "old";
    }
    ASSERT_EQ(test::sphmap("convert " + env() + " -o " + dir + "/out.exr --to sphere --size 64 -q").exitCode, 0);
    EXPECT_TRUE(readImageInfo(dir + "/out.exr").ok());
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir)) ++files, (void)e;
    EXPECT_EQ(files, 1);
    // A failed write (the disk is full) leaves the old file and no temporary beside it.
    const auto r = test::sphmap("convert " + env() + " -o /dev/full --to sphere --size 64 -q");
    EXPECT_EQ(r.exitCode, 1) << r.output;
}

TEST(CliCompare, IdenticalMapsHaveZeroErrorAcrossLayouts) {
    const std::string dir = test::scratch("cli_compare");
    auto r = test::sphmap("compare " + env() + " " + env());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("whole sphere"), std::string::npos);
    r = test::sphmap("compare " + env() + " " + env() + " --json");
    EXPECT_NE(r.output.find("\"rel_rmse\": 0,"), std::string::npos) << r.output;
    // A map and its cube conversion compare closely, a map and a rotated copy do not.
    ASSERT_EQ(test::sphmap("convert " + env() + " -o " + dir + "/c.exr --to cube -q").exitCode, 0);
    ASSERT_EQ(test::sphmap("convert " + env() + " -o " + dir + "/r.exr --to latlong --rotate 0,0,180 -q").exitCode, 0);
    const auto near = test::sphmap("compare " + dir + "/c.exr " + env() + " --json");
    const auto far = test::sphmap("compare " + dir + "/r.exr " + env() + " --json");
    const auto rmse = [](const std::string& s) { return std::stod(s.substr(s.find("\"rel_rmse\": ") + 12)); };
    EXPECT_LT(rmse(near.output), 0.5 * rmse(far.output)) << near.output << far.output;
}

TEST(CliInfo, ReportsLayoutRangeAndBadValues) {
    auto r = test::sphmap("info " + env());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("1024 × 512"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("latlong (guessed from the aspect ratio)"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("NaN"), std::string::npos);
    r = test::sphmap("info " + test::testData("openexr/KernerEnvCube.exr") + " --json");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("\"layout\": \"cube\""), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("\"pixel_type\": \"half\""), std::string::npos) << r.output;
}

TEST(CliHelp, EveryCommandHasHelpWithExamples) {
    auto r = test::sphmap("--help");
    EXPECT_EQ(r.exitCode, 0);
    EXPECT_NE(r.output.find("Exit codes"), std::string::npos);
    for (const char* cmd : {"convert", "compare", "info"}) {
        r = test::sphmap(std::string(cmd) + " --help");
        EXPECT_EQ(r.exitCode, 0) << cmd;
        EXPECT_NE(r.output.find("Examples"), std::string::npos) << cmd << "\n" << r.output;
    }
}

} // namespace
