// Prefiltered chains in one file (docs/blur.md, "Prefiltered chains"): the mip-mapped OpenEXR read
// back through OpenImageIO's TextureSystem as a renderer reads it, and the KTX2 cube read back by
// ktx-parse (npm) under Node, a reader written elsewhere, compared texel by texel with sphmap's EXR.
#include <OpenImageIO/Imath.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sphmap/ktx2.h"
#include "sphmap/mip_chain.h"
#include "sphmap/projection.h"
#include "test_support.h"

namespace sphmap {
namespace {

using test::sphmap;

const std::string kInput = test::projectData("courtyard.exr");  // 1024×512 latlong

/// One level of a file, as float RGB(A).
struct Level {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;
    const float* at(int x, int y) const { return pixels.data() + (size_t(y) * size_t(width) + size_t(x)) * size_t(channels); }
};

/// Mip level `level` of a file through OpenImageIO's ImageInput (empty when it has no such level).
Level readLevel(const std::string& path, int level = 0) {
    Level out;
    auto in = OIIO::ImageInput::open(path);
    if (!in || !in->seek_subimage(0, level)) return out;
    const OIIO::ImageSpec& spec = in->spec();
    out.width = spec.width;
    out.height = spec.height;
    out.channels = spec.nchannels;
    out.pixels.resize(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    if (!in->read_image(0, level, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, out.pixels.data())) out = Level{};
    return out;
}

int mipLevels(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    int n = 0;
    while (in && in->seek_subimage(0, n)) ++n;
    return n;
}

/// What level l of the chain must hold, written here independently of the library: the
/// solid-angle-weighted mean of a full-size level over each 2^l × 2^l block of texels.
Level blockMean(const Level& full, Layout layout, int l) {
    auto proj = makeProjection(layout, full.width, full.height);
    EXPECT_TRUE(proj.ok()) << proj.message();
    Level out;
    out.width = std::max(1, full.width >> l);
    out.height = std::max(1, full.height >> l);
    out.channels = full.channels;
    out.pixels.assign(size_t(out.width) * size_t(out.height) * size_t(out.channels), 0.0f);
    const int bx = full.width / out.width, by = full.height / out.height;
    for (int j = 0; j < out.height; ++j)
        for (int i = 0; i < out.width; ++i) {
            std::vector<double> sum(size_t(full.channels), 0.0);
            double w = 0;
            for (int y = j * by; y < (j + 1) * by; ++y)
                for (int x = i * bx; x < (i + 1) * bx; ++x) {
                    const double o = (*proj)->texelSolidAngle(x, y);
                    for (int c = 0; c < full.channels; ++c) sum[size_t(c)] += o * full.at(x, y)[c];
                    w += o;
                }
            for (int c = 0; c < full.channels; ++c)
                out.pixels[(size_t(j) * size_t(out.width) + size_t(i)) * size_t(out.channels) + size_t(c)] = float(sum[size_t(c)] / w);
        }
    return out;
}

double meanAbs(const Level& l) {
    double s = 0;
    for (float v : l.pixels) s += std::abs(v);
    return l.pixels.empty() ? 0 : s / double(l.pixels.size());
}

std::string roughnessList(int prefiltered, int mips) {
    std::string s;
    for (double a : chainRoughness(prefiltered, mips)) {
        char item[32];
        std::snprintf(item, sizeof item, "%s%.6g", s.empty() ? "" : " ", a);
        s += item;
    }
    return s;
}

/// A unit vector perpendicular to r.
Imath::V3f perpendicular(const Imath::V3f& r) {
    const Imath::V3f axis = std::abs(r.y) < 0.9f ? Imath::V3f(0, 1, 0) : Imath::V3f(1, 0, 0);
    return r.cross(axis).normalized();
}

// The tolerance of every comparison with a separately written level: 1e-3 relative (the bound
// the chain is held to). What is left between them is float rounding (1e-7) and, for
// environment() lookups, the bilinear weights OIIO computes in float (below). Relative to the
// value, but never to less than 1e-6 of the level's mean |value|: the courtyard has texels near
// 0 (and a few negative ones, kept), where a relative error means nothing.
constexpr double kRelative = 1e-3;

TEST(Chain, ExrLatLongThroughTextureSystemEnvironment) {
    const std::string dir = test::scratch("chain_latlong");
    const std::string chain = dir + "/chain.exr", sep = dir + "/sep_%d.exr";
    auto r = sphmap("blur " + kInput + " -o " + chain + " --levels 6 --mips --to latlong --size 256x128");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    r = sphmap("blur " + kInput + " -o " + sep + " --levels 6 --to latlong --size 256x128");
    ASSERT_EQ(r.exitCode, 0) << r.output;

    // OpenImageIO sees a tiled, mip-mapped lat-long environment (OpenEXR's envmap attribute).
    auto in = OIIO::ImageInput::open(chain);
    ASSERT_TRUE(in);
    EXPECT_GT(in->spec().tile_width, 0);
    EXPECT_EQ(in->spec().get_string_attribute("textureformat"), "LatLong Environment");
    EXPECT_EQ(in->spec().get_string_attribute("sphmap:roughness"), roughnessList(6, 9));
    EXPECT_EQ(in->spec().get_string_attribute("sphmap:prefilteredLevels"), "6");
    in.reset();
    ASSERT_EQ(mipLevels(chain), 9);  // 256×128 … 1×1

    // The shared texture system, never destroyed here: OpenImageIO 2.4's TextureSystem::destroy
    // deletes it through the wrong type (AddressSanitizer: new-delete-type-mismatch).
    OIIO::TextureSystem* ts = OIIO::TextureSystem::create(true);
    const OIIO::ustring name(chain);
    OIIO::ustring format;
    ASSERT_TRUE(ts->get_texture_info(name, 0, OIIO::ustring("textureformat"), OIIO::TypeString, &format));
    EXPECT_EQ(format.string(), "LatLong Environment");
    for (int l = 0; l < 9; ++l) {
        const int src = std::min(l, 5);  // levels past the chain repeat its last (docs/blur.md)
        const Level full = readLevel(dir + "/sep_" + std::to_string(src) + ".exr");
        ASSERT_EQ(full.width, 256) << "separate level " << src;
        const Level want = blockMean(full, Layout::LatLong, l);
        const int w = want.width, h = want.height;
        const double floor = 1e-6 * meanAbs(want);
        double worst = 0;
        int checked = 0;
        if (h <= 2) {
            // OIIO reads an OpenEXR lat-long by OpenEXR's rule (below): with 2 rows or fewer every
            // texel lies on a pole, so these levels (past the chain, its last level again) are
            // read through the TextureSystem's texel access instead.
            std::vector<float> got(want.pixels.size());
            OIIO::TextureOpt opt;
            ASSERT_TRUE(ts->get_texels(name, opt, l, 0, w, 0, h, 0, 1, 0, 3, OIIO::TypeDesc::FLOAT, got.data())) << ts->geterror();
            for (size_t k = 0; k < got.size(); ++k) {
                const double err = std::abs(double(got[k]) - want.pixels[k]) / std::max(std::abs(double(want.pixels[k])), floor);
                worst = std::max(worst, err);
                ASSERT_LE(err, kRelative) << "level " << l << " value " << k;
                ++checked;
            }
            std::printf("latlong level %d (%d×%d): %d texels by get_texels, worst relative %.2e\n", l, w, h, checked, worst);
            EXPECT_GT(checked, 0);
            continue;
        }
        // One level, chosen by the filter width as a renderer's derivatives would: OIIO takes
        // the finest level whose texel is narrower than the filter; 1.5 texels of this level
        // select it (its next level's texel is 2).
        OIIO::TextureOpt opt;
        opt.mipmode = OIIO::TextureOpt::MipModeOneLevel;
        opt.interpmode = OIIO::TextureOpt::InterpBilinear;
        const float width = float(1.5 * M_PI / h);
        // OIIO reads an OpenEXR lat-long by OpenEXR's rule (oiio:sampleborder): texel (i, j) at
        // s = i/(W − 1), t = j/(H − 1): the last column on the seam with the first, the first
        // and last rows on the poles. So every texel but those is reached at exactly its
        // position (docs/blur.md, "Prefiltered chains").
        for (int j = 1; j < h - 1; ++j)
            for (int i = 0; i < w - 1; ++i) {
                const double s = double(i) / (w - 1), t = double(j) / (h - 1);
                const double lambda = (0.5 - s) * 2 * M_PI, phi = (0.5 - t) * M_PI;
                const Imath::V3f dir(float(std::sin(lambda) * std::cos(phi)), float(std::sin(phi)),
                                     float(std::cos(lambda) * std::cos(phi)));
                const Imath::V3f a = perpendicular(dir), b = dir.cross(a).normalized();
                float got[3];
                ASSERT_TRUE(ts->environment(name, opt, dir, a * std::tan(width), b * std::tan(width), 3, got)) << ts->geterror();
                const float* ref = want.at(i, j);
                for (int c = 0; c < 3; ++c) {
                    // Beside the 1e-3, the bilinear weights: OIIO finds the position in float
                    // (s·(W − 1), ulp 3e-5 texel at 256) from a float direction, so the lookup
                    // may mix in up to 1e-4 of a neighbour's difference (3× margin).
                    double contrast = 0;
                    for (const auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                        const int x = (i + dx + w) % w, y = std::clamp(j + dy, 0, h - 1);
                        contrast = std::max(contrast, std::abs(double(want.at(x, y)[c]) - ref[c]));
                    }
                    const double err = std::abs(double(got[c]) - ref[c]);
                    const double bound = kRelative * std::max(std::abs(double(ref[c])), floor) + 1e-4 * contrast;
                    worst = std::max(worst, err / std::max(std::abs(double(ref[c])), floor));
                    ASSERT_LE(err, bound) << "level " << l << " texel " << i << "," << j << " channel " << c << ": "
                                          << got[c] << " vs " << ref[c];
                }
                ++checked;
            }
        std::printf("latlong level %d (%d×%d, alpha %.4g): %d environment() lookups, worst relative %.2e\n", l, w, h,
                    chainRoughness(6, 9)[size_t(l)], checked, worst);
        EXPECT_GT(checked, 0);
    }
    ts->invalidate_all(true);
}

TEST(Chain, ExrCubeThroughTextureSystem) {
    const std::string dir = test::scratch("chain_cube");
    const std::string chain = dir + "/chain.exr";
    auto r = sphmap("blur " + kInput + " -o " + chain + " --levels 6 --mips --to cube --size 64");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    r = sphmap("blur " + kInput + " -o " + dir + "/sep_%d.exr --levels 6 --to cube --size 64");
    ASSERT_EQ(r.exitCode, 0) << r.output;

    auto in = OIIO::ImageInput::open(chain);
    ASSERT_TRUE(in);
    EXPECT_GT(in->spec().tile_width, 0);
    EXPECT_EQ(in->spec().get_string_attribute("textureformat"), "CubeFace Environment");
    EXPECT_EQ(in->spec().get_string_attribute("sphmap:layout"), "cube");
    in.reset();
    ASSERT_EQ(mipLevels(chain), 9);  // faces 64 … 1, then OpenEXR's 1×3 and 1×1

    // OpenImageIO 2.4's environment() filters lat-long maps only (a cube-face file is sampled as
    // if it were one), so the cube's levels are read through the TextureSystem's texel access.
    // The shared texture system, never destroyed here: OpenImageIO 2.4's TextureSystem::destroy
    // deletes it through the wrong type (AddressSanitizer: new-delete-type-mismatch).
    OIIO::TextureSystem* ts = OIIO::TextureSystem::create(true);
    const OIIO::ustring name(chain);
    OIIO::ustring format;
    ASSERT_TRUE(ts->get_texture_info(name, 0, OIIO::ustring("textureformat"), OIIO::TypeString, &format));
    EXPECT_EQ(format.string(), "CubeFace Environment");
    for (int l = 0; l < 9; ++l) {
        const Level full = readLevel(dir + "/sep_" + std::to_string(std::min(l, 5)) + ".exr");
        ASSERT_EQ(full.width, 64);
        const Level want = blockMean(full, Layout::CubeStrip, l);
        std::vector<float> got(want.pixels.size());
        OIIO::TextureOpt opt;
        ASSERT_TRUE(ts->get_texels(name, opt, l, 0, want.width, 0, want.height, 0, 1, 0, 3, OIIO::TypeDesc::FLOAT, got.data()))
            << ts->geterror();
        const double floor = 1e-6 * meanAbs(want);
        double worst = 0;
        for (size_t k = 0; k < got.size(); ++k) {
            const double err = std::abs(double(got[k]) - want.pixels[k]) / std::max(std::abs(double(want.pixels[k])), floor);
            worst = std::max(worst, err);
            ASSERT_LE(err, kRelative) << "level " << l << " value " << k << ": " << got[k] << " vs " << want.pixels[k];
        }
        std::printf("cube level %d (%d×%d): worst relative %.2e\n", l, want.width, want.height, worst);
    }
    ts->invalidate_all(true);
}

/// ktx-parse's reading of a file: the summary, and the texels with their directions.
struct KtxRead {
    nlohmann::json summary;
    std::vector<float> records;  // dx dy dz r g b a
};

KtxRead readWithKtxParse(const std::string& file) {
    KtxRead out;
    const std::string texels = file + ".f32", json = file + ".json";
    const std::string script = std::string(SPHMAP_KTX_CHECK_DIR) + "/check_ktx2.mjs";
    EXPECT_TRUE(std::filesystem::exists(std::string(SPHMAP_KTX_CHECK_DIR) + "/node_modules/ktx-parse/package.json"))
        << "ktx-parse is not installed in " << SPHMAP_KTX_CHECK_DIR << " (the build's npm ci step: tests/CMakeLists.txt)";
    const auto r = test::run(std::string(SPHMAP_NODE) + " " + script + " " + file + " " + texels + " > " + json);
    EXPECT_EQ(r.exitCode, 0) << "ktx-parse check failed: " << r.output;
    std::ifstream js(json);
    std::stringstream text;
    text << js.rdbuf();
    out.summary = nlohmann::json::parse(text.str(), nullptr, false);
    EXPECT_FALSE(out.summary.is_discarded()) << text.str();
    std::ifstream bin(texels, std::ios::binary);
    bin.seekg(0, std::ios::end);
    out.records.resize(size_t(bin.tellg()) / sizeof(float));
    bin.seekg(0);
    bin.read(reinterpret_cast<char*>(out.records.data()), std::streamsize(out.records.size() * sizeof(float)));
    return out;
}

/// Every texel ktx-parse read, at the direction the cube-map rule gives it, against sphmap's own
/// cube (the mip levels of an EXR) looked up in that direction by sphmap's projection.
void compareWithCube(const KtxRead& k, const std::string& exr, int levels, double tolerance, const std::string& what) {
    size_t at = 0;
    for (int l = 0; l < levels; ++l) {
        const Level ref = readLevel(exr, l);
        ASSERT_GT(ref.width, 0) << exr << " level " << l;
        const int n = ref.width;
        auto proj = makeProjection(Layout::CubeStrip, n, 6 * n);
        ASSERT_TRUE(proj.ok());
        double worst = 0;
        for (int t = 0; t < 6 * n * n; ++t, at += 7) {
            ASSERT_LE(at + 7, k.records.size()) << what << ": fewer texels than levels " << levels;
            const float* rec = &k.records[at];
            const auto p = (*proj)->dirToPixel(Vec3(rec[0], rec[1], rec[2]));
            ASSERT_TRUE(p.has_value());
            const int x = std::min(n - 1, int(std::floor(p->x))), y = std::min(6 * n - 1, int(std::floor(p->y)));
            const float* v = ref.at(x, y);
            for (int c = 0; c < 3; ++c) {
                // `tolerance` relative, plus half of half's subnormal spacing 2^-24 (values below
                // 6.1e-5 lose relative precision in RGBA16F; 0 for RGBA32F).
                const double absolute = tolerance > 1e-6 ? std::ldexp(1.0, -25) : 0.0;
                const double diff = std::abs(double(rec[3 + c]) - v[c]);
                const double err = diff / std::max(std::abs(double(v[c])), 1e-30);
                if (std::abs(v[c]) >= std::ldexp(1.0, -14)) worst = std::max(worst, err);  // normal halves
                ASSERT_LE(diff, tolerance * std::abs(double(v[c])) + absolute) << what << " level " << l << " texel " << t << " channel " << c << ": ktx " << rec[3 + c]
                                          << " vs exr " << v[c];
            }
            ASSERT_EQ(rec[6], 1.0f) << what << ": alpha of an RGB map";
        }
        std::printf("%s level %d (faces %d): worst relative difference to the EXR %.2e\n", what.c_str(), l, n, worst);
    }
    EXPECT_EQ(at, k.records.size()) << what << ": more texels than levels " << levels;
}

TEST(Chain, Ktx2CubeChainReadByKtxParse) {
    const std::string dir = test::scratch("chain_ktx2");
    auto r = sphmap("blur " + kInput + " -o " + dir + "/chain.exr --levels 5 --mips --to cube --size 64");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    for (const bool half : {false, true}) {
        const std::string file = dir + (half ? "/chain16.ktx2" : "/chain32.ktx2");
        r = sphmap("blur " + kInput + " -o " + file + " --levels 5 --mips --to cube --size 64" + (half ? " --half" : ""));
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const KtxRead k = readWithKtxParse(file);
        const auto& s = k.summary;
        ASSERT_TRUE(s.is_object());
        EXPECT_EQ(s["vkFormat"], half ? 97 : 109);
        EXPECT_EQ(s["typeSize"], half ? 2 : 4);
        EXPECT_EQ(s["pixelWidth"], 64);
        EXPECT_EQ(s["pixelHeight"], 64);
        EXPECT_EQ(s["faceCount"], 6);
        EXPECT_EQ(s["layerCount"], 0);
        EXPECT_EQ(s["levelCount"], 5);
        EXPECT_EQ(s["supercompressionScheme"], 0);
        EXPECT_EQ(s["problems"].size(), 0u) << s["problems"].dump();
        EXPECT_EQ(s["keyValue"]["sphmap:roughness"], roughnessList(5, 5));
        ASSERT_EQ(s["levels"].size(), 5u);
        for (int l = 0; l < 5; ++l) EXPECT_EQ(s["levels"][size_t(l)]["size"], 64 >> l);
        // RGBA32F holds the EXR's floats exactly; RGBA16F rounds to 11 significant bits
        // (relative 2^-11 = 4.9e-4), within the 1e-3 bound.
        compareWithCube(k, dir + "/chain.exr", 5, half ? std::ldexp(1.0, -11) : 1e-7, half ? "RGBA16F" : "RGBA32F");
    }
}

TEST(Chain, Ktx2FromConvertIsOneLevel) {
    const std::string dir = test::scratch("chain_convert_ktx2");
    auto r = sphmap("convert " + kInput + " -o " + dir + "/one.ktx2 --to cube --size 32");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    r = sphmap("convert " + kInput + " -o " + dir + "/one.exr --to cube --size 32");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const KtxRead k = readWithKtxParse(dir + "/one.ktx2");
    EXPECT_EQ(k.summary["levelCount"], 1);
    EXPECT_EQ(k.summary["faceCount"], 6);
    EXPECT_EQ(k.summary["problems"].size(), 0u);
    compareWithCube(k, dir + "/one.exr", 1, 1e-7, "convert");
}

TEST(Chain, Ktx2FaceOrientationIsTheCubeMapRule) {
    // The writer's face turn, against sphmap's projection: the texel it stores at KTX2 face f,
    // (i, j) is the one sphmap's cube shows in the direction the cube-map rule gives (i, j).
    // The direction lands on that texel's centre: exact but for double rounding in the
    // projection (1e-9 of a texel).
    const int n = 8;
    auto proj = makeProjection(Layout::CubeStrip, n, 6 * n);
    ASSERT_TRUE(proj.ok());
    for (int f = 0; f < 6; ++f)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double sc = 2 * (i + 0.5) / n - 1, tc = 2 * (j + 0.5) / n - 1;
                const Vec3 d[6] = {{1, -tc, -sc}, {-1, -tc, sc}, {sc, 1, tc}, {sc, -1, -tc}, {sc, -tc, 1}, {-sc, -tc, -1}};
                const auto p = (*proj)->dirToPixel(d[f]);
                ASSERT_TRUE(p.has_value());
                const glm::ivec2 want = ktx2FaceTexel(f, i, j, n);
                EXPECT_NEAR(p->x, want.x + 0.5, 1e-9) << "face " << f << " " << i << "," << j;
                EXPECT_NEAR(p->y, want.y + 0.5, 1e-9) << "face " << f << " " << i << "," << j;
            }
}

TEST(Chain, DownsampleKeepsConstantsAndFlux) {
    // A level is a solid-angle mean over whole texels: a constant stays constant, and the flux
    // Σ Ω·v is the same at every level (float sums: 1e-5).
    for (const Layout layout : {Layout::CubeStrip, Layout::LatLong}) {
        const glm::ivec2 base = layout == Layout::CubeStrip ? glm::ivec2(32, 192) : glm::ivec2(64, 32);
        Image im(base.x, base.y, 3, 0.0f);
        for (int y = 0; y < base.y; ++y)
            for (int x = 0; x < base.x; ++x)
                for (int c = 0; c < 3; ++c) im.at(x, y)[c] = c == 0 ? 2.5f : float(1 + ((x * 7 + y * 3 + c) % 11));
        auto flux = [&](const Image& m, int c) {
            auto p = makeProjection(layout, m.width, m.height);
            double s = 0;
            for (int y = 0; y < m.height; ++y)
                for (int x = 0; x < m.width; ++x) s += (*p)->texelSolidAngle(x, y) * m.at(x, y)[c];
            return s;
        };
        const int levels = layoutMipCount(layout, base);
        for (int l = 0; l < levels; ++l) {
            auto m = downsampleToMip(im, layout, l);
            ASSERT_TRUE(m.ok()) << m.message();
            EXPECT_EQ(m->width, std::max(1, base.x >> l));
            for (size_t k = 0; k < m->pixelCount(); ++k) EXPECT_NEAR(m->pixels[k * 3], 2.5f, 1e-5);
            EXPECT_NEAR(flux(*m, 1) / flux(im, 1), 1.0, 1e-5) << layoutName(layout) << " level " << l;
        }
    }
}

/// A PFM (portable float map: the header, then float rows bottom to top, little-endian) of a
/// `w`×`h` latlong, gray (1 channel) or RGB, with a NaN block and one +Inf in it. sphmap reads it
/// through OpenImageIO; PFM is used because sphmap's own writers never write NaN.
std::string writeBadPfm(const std::string& path, int w, int h, int channels) {
    std::ofstream f(path, std::ios::binary);
    f << (channels == 1 ? "Pf" : "PF") << "\n" << w << " " << h << "\n-1.0\n";
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) {
                float v = 0.25f + 0.5f * float(x) / float(w) + 0.1f * float(c);
                if (x >= 10 && x < 14 && y >= 5 && y < 8 && c == 0) v = std::numeric_limits<float>::quiet_NaN();
                if (x == 30 && y == 20) v = std::numeric_limits<float>::infinity();
                f.write(reinterpret_cast<const char*>(&v), sizeof v);
            }
    return path;
}

/// The entries of a folder, sorted (to see that a failed write left nothing behind).
std::vector<std::string> listing(const std::string& dir) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

// An input with NaN and Inf (repaired on reading, as every command does) gives finite chains:
// every mip level of the EXR read back through OpenImageIO, and every KTX2 texel as ktx-parse
// reads it (check_ktx2.mjs counts NaN/Inf as a problem). A gray input's KTX2 has R = G = B
// and alpha 1 (exact: copies of one float).
TEST(Chain, BadPixelsAndGrayInputsGiveFiniteChains) {
    const std::string dir = test::scratch("chain_bad_pixels");
    const std::string rgb = writeBadPfm(dir + "/rgb.pfm", 128, 64, 3), gray = writeBadPfm(dir + "/gray.pfm", 128, 64, 1);
    auto r = sphmap("blur " + rgb + " -o " + dir + "/chain.exr --levels 3 --mips --to cube --size 16");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("NaN"), std::string::npos) << "the repair is reported: " << r.output;
    const int levels = mipLevels(dir + "/chain.exr");
    ASSERT_EQ(levels, 7);  // faces 16 … 1, then 1×3 and 1×1
    for (int l = 0; l < levels; ++l) {
        const Level level = readLevel(dir + "/chain.exr", l);
        ASSERT_FALSE(level.pixels.empty()) << "level " << l;
        for (float v : level.pixels) ASSERT_TRUE(std::isfinite(v)) << "level " << l;
    }
    for (const auto& [in, name] : {std::pair{rgb, "rgb"}, std::pair{gray, "gray"}}) {
        const std::string file = dir + "/" + name + ".ktx2";
        r = sphmap("blur " + in + " -o " + file + " --levels 3 --mips --to cube --size 16 --half");
        ASSERT_EQ(r.exitCode, 0) << r.output;
        const KtxRead k = readWithKtxParse(file);
        EXPECT_EQ(k.summary["problems"].size(), 0u) << k.summary["problems"].dump();
        ASSERT_EQ(k.records.size(), size_t(7) * 6 * (16 * 16 + 8 * 8 + 4 * 4));
        if (std::string(name) == "gray")
            for (size_t at = 0; at < k.records.size(); at += 7) {
                ASSERT_EQ(k.records[at + 3], k.records[at + 4]) << "texel " << at / 7;
                ASSERT_EQ(k.records[at + 3], k.records[at + 5]) << "texel " << at / 7;
                ASSERT_EQ(k.records[at + 6], 1.0f) << "texel " << at / 7;
            }
    }
}

// A chain is written whole or not at all and never over its input: an output that is a folder or
// a device (here a link to /dev/full) is refused with the file named (exit 1) and nothing is left
// beside it; -o naming the input is a usage error (exit 2) and the input keeps its bytes; an
// existing chain is replaced by a complete one.
TEST(Chain, FailedWritesLeaveNothingAndInputsStay) {
    const std::string dir = test::scratch("chain_writes");
    const std::string in = dir + "/in.exr";
    auto r = sphmap("convert " + kInput + " -o " + in + " --to latlong --size 128x64 -q");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    std::filesystem::create_directory(dir + "/folder.exr");
    std::filesystem::create_directory(dir + "/folder.ktx2");
    std::filesystem::create_symlink("/dev/full", dir + "/full.exr");
    std::filesystem::create_symlink("/dev/full", dir + "/full.ktx2");
    const auto before = listing(dir);
    const auto inSize = std::filesystem::file_size(in);
    const auto inTime = std::filesystem::last_write_time(in);
    struct Case {
        std::string args, says;
        int exitCode;
    };
    const std::string chain = " --levels 3 --mips --to cube --size 16 -q";
    const std::vector<Case> cases = {
        {"blur " + in + " -o " + dir + "/folder.exr" + chain, "folder.exr", 1},
        {"blur " + in + " -o " + dir + "/folder.ktx2" + chain, "folder.ktx2", 1},
        {"blur " + in + " -o " + dir + "/full.exr" + chain, "full.exr", 1},
        {"blur " + in + " -o " + dir + "/full.ktx2" + chain, "full.ktx2", 1},
        {"convert " + in + " -o " + dir + "/full.ktx2 --to cube --size 8 -q", "full.ktx2", 1},
        {"blur " + in + " -o " + dir + "/missing/chain.exr" + chain, "missing", 1},
        {"blur " + in + " -o " + in + chain, "overwrite the input", 2},
        {"blur " + in + " -o " + dir + "/./in.exr" + chain, "overwrite the input", 2},
    };
    for (const auto& c : cases) {
        r = sphmap(c.args);
        EXPECT_EQ(r.exitCode, c.exitCode) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
        EXPECT_EQ(listing(dir), before) << c.args << ": a file left behind";
    }
    EXPECT_EQ(std::filesystem::file_size(in), inSize);
    EXPECT_EQ(std::filesystem::last_write_time(in), inTime);
    EXPECT_TRUE(std::filesystem::is_empty(dir + "/folder.exr"));

    // Replacing: a 3-level chain over a 2-level one, the file read back complete.
    for (const std::string levels : {"2", "3"}) {
        r = sphmap("blur " + in + " -o " + dir + "/c.ktx2 --levels " + levels + " --mips --to cube --size 16 -q");
        ASSERT_EQ(r.exitCode, 0) << r.output;
    }
    EXPECT_EQ(readWithKtxParse(dir + "/c.ktx2").summary["levelCount"], 3);
}

// A disk that fills while a chain is written: the write fails with the reason and the file
// named, within the time limit (OpenEXR's tiled writer, writing to the file itself, waited
// forever here), and nothing is left. ulimit -f 64 (64 KiB) is the full disk: every chain here
// is larger (64² cube faces, float).
TEST(Chain, AFullDiskFailsTheWriteInsteadOfHanging) {
    const std::string dir = test::scratch("chain_full_disk");
    for (const char* name : {"c.exr", "c.ktx2"}) {
        SCOPED_TRACE(name);
        const std::string out = dir + "/" + name;
        const auto r = test::run("bash -c \"trap '' XFSZ; ulimit -f 64; timeout 120 " + std::string(SPHMAP_BIN) + " blur " +
                                 kInput + " -o " + out + " --levels 3 --mips --to cube --size 64 -q\"");
        EXPECT_EQ(r.exitCode, 1) << "124 is the time limit: " << r.output;
        EXPECT_NE(r.output.find(out), std::string::npos) << r.output;
        EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
        EXPECT_TRUE(listing(dir).empty()) << r.output;
    }
    // Without the limit the same command succeeds (the failures above were the limit's).
    const auto ok = sphmap("blur " + kInput + " -o " + dir + "/c.exr --levels 3 --mips --to cube --size 64 -q");
    EXPECT_EQ(ok.exitCode, 0) << ok.output;
}

TEST(Chain, BadOptionsAreUsageErrors) {
    const std::string dir = test::scratch("chain_usage");
    struct Case {
        std::string args, says;
    };
    const std::vector<Case> cases = {
        {"blur " + kInput + " -o " + dir + "/c.exr --mips --ggx 0.3 --to cube", "--levels"},
        {"blur " + kInput + " -o " + dir + "/c.exr --levels 1 --mips --to cube", "at least 2"},
        {"blur " + kInput + " -o " + dir + "/c.exr --levels 6 --mips", "--to"},
        {"blur " + kInput + " -o " + dir + "/c.exr --levels 6 --mips --to sphere", "--to"},
        {"blur " + kInput + " -o " + dir + "/c.exr --levels 6 --mips --to cube --size 100", "2^k"},
        {"blur " + kInput + " -o " + dir + "/c.exr --levels 6 --mips --to latlong --size 300x150", "power-of-two"},
        {"blur " + kInput + " -o " + dir + "/c.exr --levels 8 --mips --to cube --size 64", "at most 7"},
        {"blur " + kInput + " -o " + dir + "/c_%d.exr --levels 6 --mips --to cube", "one file"},
        {"blur " + kInput + " -o " + dir + "/c.png --levels 6 --mips --to cube", ".ktx2"},
        {"blur " + kInput + " -o " + dir + "/c.ktx2 --levels 5 --mips --to latlong", "cube"},
        {"blur " + kInput + " -o " + dir + "/c.ktx2 --levels 5 --to cube", "--mips"},
        {"convert " + kInput + " -o " + dir + "/c.ktx2 --to latlong", "cube"},
        {"convert " + kInput + " -o " + dir + "/c.ktx2", "--to cube"},
    };
    for (const auto& c : cases) {
        const auto r = sphmap(c.args);
        EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
    }
    EXPECT_TRUE(std::filesystem::is_empty(dir)) << "a refused command left a file behind";
}

} // namespace
} // namespace sphmap
