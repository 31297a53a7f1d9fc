// The sphmap-view program itself: headless screenshots, and clear errors with the right exit
// code for every way it can be misused. CTest runs this under tests/headless_run.sh (Xvfb).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sphmap/analytic.h"
#include "test_data.h"
#include "sphmap/io.h"
#include "sphmap/projection.h"
#include "sphmap/resample.h"

namespace {

namespace fs = std::filesystem;

struct ViewRun {
    int code = -1;
    std::string output;  ///< stdout and stderr together
};

ViewRun runView(const std::string& args, const std::string& env = "")
{
    const std::string cmd = env + " '" + std::string(SPHMAP_VIEW_BIN) + "' " + args + " 2>&1";
    ViewRun r;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
    const int status = pclose(pipe);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::string tmp()
{
    const std::string dir = std::string(SPHMAP_TEST_TMP) + "/cli";
    fs::create_directories(dir);
    return dir;
}

// A small sphere map to view (an analytic environment, EXR).
const std::string& sampleMap()
{
    static const std::string path = [] {
        const std::string p = tmp() + "/sample_sphere.exr";
        auto proj = sphmap::makeProjection(sphmap::Layout::Sphere, 128, 128);
        const sphmap::Image img = sphmap::renderAnalytic(sphmap::AnalyticEnvironment::random(9, 8, 5, 100), **proj, 2);
        sphmap::WriteOptions wo;
        wo.layout = sphmap::Layout::Sphere;
        EXPECT_TRUE(sphmap::writeImage(p, img, wo));
        return p;
    }();
    return path;
}

TEST(ViewerCli, ScreenshotWritesAPictureOfTheRequestedSize)
{
    const std::string out = tmp() + "/shot.png";
    fs::remove(out);
    const ViewRun r = runView("'" + sampleMap() + "' --mesh torus --view 20,30 --size 160x120 --screenshot '" + out + "'");
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("wrote"), std::string::npos) << r.output;
    auto img = sphmap::readImage(out);
    ASSERT_TRUE(img) << img.message();
    EXPECT_EQ(img->image.width, 160);
    EXPECT_EQ(img->image.height, 120);
    // The torus is drawn: some pixels differ from the clear colour in the corner.
    const float* corner = img->image.at(0, 0);
    size_t differ = 0;
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 160; ++x)
            differ += std::abs(img->image.at(x, y)[1] - corner[1]) > 0.02f;
    EXPECT_GT(differ, size_t(160 * 120 / 10));
}

TEST(ViewerCli, LatlongInputAndLectureShaderAndBackground)
{
    // A latlong (2:1) analytic environment, converted to a sphere map on load.
    const std::string map = tmp() + "/sample_latlong.exr";
    auto ll = sphmap::makeProjection(sphmap::Layout::LatLong, 256, 128);
    ASSERT_TRUE(sphmap::writeImage(map, sphmap::renderAnalytic(sphmap::AnalyticEnvironment::random(2, 8, 5, 200), **ll, 2)));
    const std::string out = tmp() + "/latlong_lecture.png";
    fs::remove(out);
    const ViewRun r = runView("'" + map + "' --shader lecture --blend blend --background --map-size 256 --size 96x96 "
                      "--screenshot '" + out + "' -q");
    ASSERT_EQ(r.code, 0) << r.output;
    auto img = sphmap::readImage(out);
    ASSERT_TRUE(img) << img.message();
    // The background fills the frame with the environment, whose lobes make the frame vary
    // (a blank frame has a range of 0; the lobes span more than 0.1 after encoding).
    float lo = 1e9f, hi = -1e9f;
    for (float v : img->image.pixels) lo = std::min(lo, v), hi = std::max(hi, v);
    EXPECT_GT(hi - lo, 0.1f);
}

// 8-bit codes of a PNG as the file holds them (no decoding).
sphmap::Image readCodes(const std::string& path)
{
    sphmap::ReadOptions ro;
    ro.colorSpace = "linear";
    auto r = sphmap::readImage(path, ro);
    EXPECT_TRUE(r) << r.message();
    if (!r) return {};
    sphmap::Image img = std::move(r->image);
    for (float& v : img.pixels) v *= 255.0f;
    return img;
}

// Writes 8-bit codes as they are (no display transform) to a PNG.
void writeCodes(const std::string& path, const sphmap::Image& codes)
{
    sphmap::Image img = codes;
    for (float& v : img.pixels) v /= 255.0f;
    sphmap::WriteOptions wo;
    wo.displayColorSpace = "linear";
    ASSERT_TRUE(sphmap::writeImage(path, img, wo));
}

TEST(ViewerCli, FlatTextureRoundTripsThroughReplace)
{
    // An 8-bit texture is decoded with the sRGB curve on load; the frame must be encoded with
    // the same curve, so that a texel shown unchanged (replace) comes back as its own code.
    // With a pure 2.2 power on output, 16 came back as 23 and 64 as 66.
    for (int code : {4, 16, 64, 128, 200, 250}) {
        const std::string map = tmp() + "/flat_" + std::to_string(code) + ".png";
        writeCodes(map, sphmap::Image(32, 32, 3, float(code)));
        const std::string out = tmp() + "/flat_" + std::to_string(code) + "_shot.png";
        fs::remove(out);
        const ViewRun r = runView("'" + map + "' --from sphere --mesh sphere --blend replace --camera ortho --filter linear "
                                  "--size 64x64 --screenshot '" + out + "' -q");
        ASSERT_EQ(r.code, 0) << r.output;
        const sphmap::Image shot = readCodes(out);
        ASSERT_EQ(shot.width, 64);
        double worst = 0;
        for (int y = 16; y < 48; ++y)  // well inside the sphere's disc
            for (int x = 16; x < 48; ++x)
                for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(double(shot.at(x, y)[c]) - code));
        const float* mid = shot.at(32, 32);
        std::printf("flat texture %3d -> frame %.0f,%.0f,%.0f (worst |diff| %.0f)\n", code, mid[0], mid[1], mid[2], worst);
        EXPECT_LE(worst, 1.0) << "flat code " << code << " came back as " << mid[0];
    }
}

TEST(ViewerCli, MirrorSphereOrthoHasTheMapsBrightness)
{
    // An orthographic frame of a mirror sphere with replace is the sphere map itself: its mean
    // code over the disc must be the map's, within a level (measured 0.03; the pure 2.2 output
    // power made this one 4.1 levels brighter).
    // The project's courtyard (a real environment: sky, shade, dark corners) as a sphere map.
    const int n = 128;
    auto proj = sphmap::makeProjection(sphmap::Layout::Sphere, n, n);
    auto courtyard = sphmap::readImage(std::string(SPHMAP_SOURCE_DIR) + "/data/courtyard.exr");
    ASSERT_TRUE(courtyard) << courtyard.message();
    auto llProj = sphmap::makeProjection(sphmap::Layout::LatLong, courtyard->image.width, courtyard->image.height);
    sphmap::ResampleOptions ro;
    ro.filter = sphmap::Filter::Area;
    auto linear = sphmap::resample(courtyard->image, **llProj, **proj, ro);
    ASSERT_TRUE(linear) << linear.message();
    const std::string map = tmp() + "/mirror_map.png";
    sphmap::WriteOptions wo;
    wo.layout = sphmap::Layout::Sphere;
    wo.exposureStops = -2;  // a darker print: more of it in the low codes, where 2.2 and sRGB differ most
    ASSERT_TRUE(sphmap::writeImage(map, *linear, wo));  // sRGB-encoded 8-bit codes
    const std::string out = tmp() + "/mirror_ortho.png";
    fs::remove(out);
    const ViewRun r = runView("'" + map + "' --from sphere --mesh sphere --blend replace --camera ortho --filter linear "
                              "--size " + std::to_string(n) + "x" + std::to_string(n) + " --screenshot '" + out + "' -q");
    ASSERT_EQ(r.code, 0) << r.output;
    const sphmap::Image shot = readCodes(out), codes = readCodes(map);
    ASSERT_EQ(shot.width, n);
    ASSERT_EQ(codes.width, n);
    double sumShot = 0, sumMap = 0;
    size_t count = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            // Inside ρ ≤ 0.9: away from the tessellated silhouette.
            if (std::hypot((x + 0.5) / n * 2 - 1, (y + 0.5) / n * 2 - 1) > 0.9) continue;
            for (int c = 0; c < 3; ++c) sumShot += shot.at(x, y)[c], sumMap += codes.at(x, y)[c];
            count += 3;
        }
    const double meanShot = sumShot / double(count), meanMap = sumMap / double(count);
    std::printf("mirror sphere ortho: frame mean %.2f, map mean %.2f (8-bit levels)\n", meanShot, meanMap);
    EXPECT_NEAR(meanShot, meanMap, 1.0);
}

TEST(ViewerCli, NoDisplayIsAClearErrorNotACrash)
{
    const std::string out = tmp() + "/nodisplay.png";
    const ViewRun r = runView("'" + sampleMap() + "' --screenshot '" + out + "'", "env -u DISPLAY -u WAYLAND_DISPLAY");
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("xvfb-run"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("sphmap-view: error:"), std::string::npos) << r.output;
}

TEST(ViewerCli, UsageErrorsExitTwoAndNameTheOption)
{
    const std::pair<std::string, std::string> cases[] = {
        {"--blend foo", "--blend"},         {"--shader phong", "--shader"},  {"--space object", "--space"},
        {"--camera fisheye", "--camera"},   {"--view 1,2,3", "--view"},      {"--size 0x10", "--size"},
        {"--size 640", "--size"},           {"--distance 0.5", "--distance"}, {"--light 0,0,0", "--light"},
        {"--color 1,x,1", "--color"},       {"--from nonsense", "--from"},   {"--no-such-option", "no-such-option"},
        {"'" + sampleMap() + "' --level-roughness 0.5,0.1", "--level-roughness"},
    };
    for (const auto& [args, option] : cases) {
        const ViewRun r = runView("'" + sampleMap() + "' " + args + " --screenshot '" + tmp() + "/x.png'");
        EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
        EXPECT_NE(r.output.find(option), std::string::npos) << args << "\n" << r.output;
    }
    const ViewRun missing = runView("");
    EXPECT_EQ(missing.code, 2) << missing.output;
}

TEST(ViewerCli, BadFilesExitOneAndNameTheFile)
{
    const std::string notObj = tmp() + "/not_a_mesh.obj";
    { std::ofstream(notObj) << "this is not an OBJ file\n"; }
    const std::string notImage = tmp() + "/not_an_image.exr";
    { std::ofstream(notImage) << "garbage"; }
    const std::pair<std::string, std::string> cases[] = {
        {"/no/such/map.exr", "/no/such/map.exr"},
        {"'" + notImage + "'", "not_an_image.exr"},
        {"'" + sampleMap() + "' --mesh /no/such/mesh.obj", "/no/such/mesh.obj"},
        {"'" + sampleMap() + "' --mesh '" + notObj + "'", "not_a_mesh.obj"},
        {"/no/such/glossy_%d.exr", "glossy_%d.exr"},
        {"'" + sampleMap() + "' --screenshot /no/such/folder/out.png", "/no/such/folder/out.png"},
    };
    for (const auto& [args, name] : cases) {
        const ViewRun r = runView(args + (args.find("--screenshot") == std::string::npos ? " --screenshot '" + tmp() + "/y.png'" : ""));
        EXPECT_EQ(r.code, 1) << args << "\n" << r.output;
        EXPECT_NE(r.output.find(name), std::string::npos) << args << "\n" << r.output;
    }
}

TEST(ViewerCli, ShaderCompileErrorNamesTheFileAndLine)
{
    // A copy of the shaders with a syntax error on a known line of corrected.frag, loaded through
    // $SPHMAP_SHADER_DIR instead of the copies compiled into the binary.
    const fs::path dir = fs::path(tmp()) / "broken_shaders";
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const auto& e : fs::directory_iterator(fs::path(SPHMAP_SOURCE_DIR) / "shaders")) fs::copy(e.path(), dir / e.path().filename());
    std::ifstream in(dir / "corrected.frag");
    std::string text, line;
    int n = 0, broken = 0;
    while (std::getline(in, line)) {
        ++n;
        if (!broken && line.find("vec4 tex_color = environment(uv);") != std::string::npos) {
            line = "    vec4 tex_color = environment(uv) +;";
            broken = n;
        }
        text += line + "\n";
    }
    in.close();
    ASSERT_GT(broken, 0);
    std::ofstream(dir / "corrected.frag") << text;
    const ViewRun r = runView("'" + sampleMap() + "' --screenshot '" + tmp() + "/z.png'", "SPHMAP_SHADER_DIR='" + dir.string() + "'");
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_NE(r.output.find("corrected.frag:" + std::to_string(broken)), std::string::npos)
        << "expected corrected.frag:" << broken << " in\n" << r.output;
}

TEST(ViewerCli, GlossyChainFromAPatternChangesWithRoughness)
{
    // Levels named as `sphmap blur --levels 3 -o glossy_%02d.exr` names them; the sharp one
    // and two vMF-blurred ones of one analytic environment.
    const sphmap::AnalyticEnvironment env = sphmap::AnalyticEnvironment::random(4, 10, 20, 600);
    auto proj = sphmap::makeProjection(sphmap::Layout::Sphere, 128, 128);
    const double kappas[3] = {0.0, 40.0, 6.0};
    for (int l = 0; l < 3; ++l) {
        char name[64];
        std::snprintf(name, sizeof name, "/chain_%02d.exr", l);
        ASSERT_TRUE(sphmap::writeImage(tmp() + name, sphmap::renderAnalytic(env, **proj, 2, kappas[l])));
    }
    const std::string bunny = sphview::test::dataFile("meshes/bunny.obj");
    std::vector<sphmap::Image> frames;
    for (const char* roughness : {"0", "1"}) {
        const std::string out = tmp() + "/chain_bunny_" + roughness + ".png";
        const ViewRun r = runView("'" + tmp() + "/chain_%02d.exr' --mesh '" + bunny + "' --blend replace --roughness " +
                                  roughness + " --size 120x100 --screenshot '" + out + "'");
        ASSERT_EQ(r.code, 0) << r.output;
        auto img = sphmap::readImage(out);
        ASSERT_TRUE(img) << img.message();
        frames.push_back(std::move(img->image));
    }
    double diff = 0;
    for (size_t i = 0; i < frames[0].pixels.size(); ++i) diff += std::abs(frames[0].pixels[i] - frames[1].pixels[i]);
    diff /= double(frames[0].pixels.size());
    // The bunny covers ~20 % of the frame and its reflections lose their lobes when blurred:
    // a mean change of 0.005 over the whole frame is well below what that gives and well above
    // an unchanged frame (0).
    EXPECT_GT(diff, 0.005);
}

TEST(ViewerCli, InteractiveWindowTakesKeysAndScreenshots)
{
    // The interactive path (visible window on the Xvfb screen, blit to it, key handling): press
    // blend keys, switch shader set, space, camera and background, take a screenshot with P
    // (written to the working folder), and quit.
    const fs::path dir = fs::path(tmp()) / "interactive";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const ViewRun r = runView("'" + sampleMap() + "' --mesh cube --size 200x150 --keys 1L3EB5ROP -q",
                              "cd '" + dir.string() + "' &&");
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_NE(r.output.find("wrote sphmap-view-1.png"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("shader lecture, blend replace, space eye, camera ortho"), std::string::npos) << r.output;
    auto img = sphmap::readImage((dir / "sphmap-view-1.png").string());
    ASSERT_TRUE(img) << img.message();
    EXPECT_EQ(img->image.width, 200);
    const ViewRun bad = runView("'" + sampleMap() + "' --keys 1x");
    EXPECT_EQ(bad.code, 2) << bad.output;
}

TEST(ViewerCli, HelpListsTheKeys)
{
    const ViewRun r = runView("--help");
    EXPECT_EQ(r.code, 0);
    for (const char* word : {"--screenshot", "--roughness", "Keys", "orbit", "replace"})
        EXPECT_NE(r.output.find(word), std::string::npos) << word;
}

} // namespace
