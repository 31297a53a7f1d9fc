// EXR through OpenEXR directly (lib/src/io/exr_direct.h): every compression round-trips, the
// reader gives what OpenImageIO gives, the structure check catches every kind of cut or damaged
// file, a write that hits a file-size limit part-way fails cleanly for every format, and the
// thread count changes nothing in the files or the pixels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <Imath/half.h>

#include "io/exr_direct.h"
#include "io/io_module.h"
#include "sphmap/io.h"
#include "test_support.h"

using namespace sphmap;
namespace fs = std::filesystem;

namespace {

/// Values of every magnitude and sign a map can hold, from a fixed seed.
Image randomImage(int w, int h, int c, uint32_t seed) {
    Image img(w, h, c);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> mant(0.5f, 1.0f);
    std::uniform_int_distribution<int> ex(-12, 14);
    for (float& v : img.pixels) v = std::ldexp(mant(rng), ex(rng)) * (rng() % 8 == 0 ? -1.0f : 1.0f);
    return img;
}

/// A smooth map (lossy compressions are made for images, not noise).
Image smoothImage(int w, int h, int c) {
    Image img(w, h, c);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k) img.at(x, y)[k] = 0.2f + 0.5f * float(x) / w + 0.3f * float(y) / h + 0.1f * k;
    return img;
}

std::string readBytes(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}
void writeBytes(const std::string& p, const std::string& b) { std::ofstream(p, std::ios::binary) << b; }

bool hasTemporary(const std::string& dir) {
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
    return false;
}

const std::vector<std::string> kLossless = {"none", "rle", "zips", "zip", "piz"};

} // namespace

TEST(ExrIo, EveryCompressionRoundTrips) {
    const std::string dir = test::scratch("exr_roundtrip");
    // 37 × 45: no chunk size (1, 16, 32, 256 lines) divides the height.
    for (int channels : {1, 2, 3, 4}) {
        const Image img = randomImage(37, 45, channels, 7 + channels);
        const Image smooth = smoothImage(37, 45, channels);
        for (const std::string& c : exrCompressionNames())
            for (bool half : {false, true}) {
                SCOPED_TRACE(c + (half ? " half " : " float ") + std::to_string(channels) + " channels");
                const bool lossless = std::count(kLossless.begin(), kLossless.end(), c) > 0 || (c == "pxr24" && half) ||
                                      ((c == "b44" || c == "b44a") && !half);  // B44 leaves float channels as they are
                const Image& src = lossless || c == "pxr24" ? img : smooth;
                WriteOptions wo;
                wo.compression = c;
                wo.half = half;
                const std::string path = dir + "/" + c + (half ? "_h" : "_f") + std::to_string(channels) + ".exr";
                const Status s = writeImage(path, src, wo);
                ASSERT_TRUE(s.ok()) << s.message();
                ReadOptions ro;
                ro.keepChannels = true;
                auto r = readImage(path, ro);
                ASSERT_TRUE(r.ok()) << r.message();
                EXPECT_EQ(r->info.compression, c);
                EXPECT_EQ(r->info.pixelType, half ? "half" : "float");
                ASSERT_EQ(r->image.width, 37);
                ASSERT_EQ(r->image.height, 45);
                ASSERT_EQ(r->image.channels, channels);
                double err2 = 0, ref2 = 0, worstRel = 0;
                for (size_t i = 0; i < src.pixels.size(); ++i) {
                    const float want = half ? float(Imath::half(src.pixels[i])) : src.pixels[i];
                    const float got = r->image.pixels[i];
                    ASSERT_TRUE(std::isfinite(got)) << i;
                    if (lossless) ASSERT_EQ(got, want) << i;
                    err2 += double(got - want) * (got - want);
                    ref2 += double(want) * want;
                    worstRel = std::max(worstRel, std::abs(double(got - want)) / std::abs(double(want)));
                }
                // PXR24 stores a float in 24 bits (8 exponent, 15 mantissa): at most one unit of
                // the 15th mantissa bit off, 2^-15 relative, even if it truncated.
                if (c == "pxr24" && !half) EXPECT_LE(worstRel, std::ldexp(1.0, -15));
                // B44 and DWA are lossy block/DCT codecs without a closed bound; on this smooth
                // ramp they measured at most 2.3e-4 (b44 on half) and 9.7e-4 (dwaa/dwab at the
                // default quality 45) relative RMSE: 5e-3 leaves room and still fails a broken
                // codec path (a wrong channel or stride is O(1)).
                if (!lossless) EXPECT_LT(std::sqrt(err2 / ref2), 5e-3);
            }
    }
}

TEST(ExrIo, DirectReadMatchesOpenImageIO) {
    const std::string dir = test::scratch("exr_direct_vs_oiio");
    // The bundled EXRs (half RGBA with envmap attributes, float DWA), and OIIO-made variants:
    // gray, gray + alpha, tiled, a data window that does not start at 0.
    const Image flat = smoothImage(40, 20, 4);
    ASSERT_TRUE(writeImage(dir + "/rgba.exr", flat).ok());
    const std::string src = dir + "/rgba.exr";
    const auto made = test::run("oiiotool " + src + " --ch R -o " + dir + "/gray.exr " + src + " --ch R,A -o " + dir +
                                "/gray_alpha.exr " + src + " -o:tile=16x16 " + dir + "/tiled.exr " + src +
                                " --origin +3+5 -o " + dir + "/window.exr");
    ASSERT_EQ(made.exitCode, 0) << made.output;
    std::vector<std::string> files = {test::testData("openexr/KernerEnvLatLong.exr"), test::testData("openexr/KernerEnvCube.exr"),
                                      test::testData("openexr/OrientationLatLong.exr"), test::projectData("courtyard.exr"),
                                      test::testData("hdri/studio.exr"),
                                      src, dir + "/gray.exr", dir + "/gray_alpha.exr", dir + "/tiled.exr", dir + "/window.exr"};
    std::string error;
    const iomod::Table* module = iomod::ioModule(&error);
    ASSERT_NE(module, nullptr) << error;
    for (const std::string& file : files) {
        SCOPED_TRACE(file);
        // OIIO's reading of it, through the module's own functions.
        iomod::Header h;
        void* in = module->openInput(file.c_str(), &h, &error);
        ASSERT_NE(in, nullptr) << error;
        Image ref(h.width, h.height, std::min(h.channels, 4));
        const bool read = module->readInput(in, ref.channels, ref.pixels.data(), &error);
        module->closeInput(in);
        ASSERT_TRUE(read) << error;
        ReadOptions ro;
        ro.keepChannels = true;
        auto direct = readImage(file, ro);
        ASSERT_TRUE(direct.ok()) << direct.message();
        EXPECT_EQ(direct->info.format, h.format);
        EXPECT_EQ(direct->info.pixelType, h.pixelType);
        EXPECT_EQ(direct->info.fileChannels, h.channels);
        EXPECT_EQ(direct->info.tiled, h.tiled);
        EXPECT_FALSE(direct->info.compression.empty()) << "not read directly";
        ASSERT_EQ(direct->image.width, ref.width);
        ASSERT_EQ(direct->image.height, ref.height);
        ASSERT_EQ(direct->image.channels, ref.channels);
        EXPECT_EQ(direct->image.pixels, ref.pixels);
    }
    // The envmap attribute gives the layout, as it did through OIIO.
    auto ll = readImageInfo(files[0]);
    auto cube = readImageInfo(files[1]);
    ASSERT_TRUE(ll.ok() && cube.ok());
    EXPECT_EQ(ll->layoutAttribute, Layout::LatLong);
    EXPECT_EQ(cube->layoutAttribute, Layout::CubeStrip);
    EXPECT_EQ(ll->pixelType, "half");
    EXPECT_EQ(ll->compression, "zip");
    auto tiled = readImageInfo(dir + "/tiled.exr");
    ASSERT_TRUE(tiled.ok());
    EXPECT_TRUE(tiled->tiled);
}

TEST(ExrIo, StructureCheckCatchesEveryCut) {
    const std::string dir = test::scratch("exr_verify");
    const Image img = randomImage(64, 70, 3, 3);
    for (const char* name : {"none", "zip", "piz", "dwab"}) {
        SCOPED_TRACE(name);
        exr::WriteRequest r;
        r.width = img.width;
        r.height = img.height;
        r.channels = 3;
        r.compression = exr::compressionFromName(name);
        const std::string path = dir + "/" + name + ".exr";
        std::string error;
        ASSERT_TRUE(exr::writeExr(path, r, img.pixels.data(), &error)) << error;
        ASSERT_TRUE(exr::verifyExr(path, r, &error)) << error;
        const std::string whole = readBytes(path);
        std::vector<std::pair<std::string, std::string>> damaged;
        for (size_t keep : {size_t(20), whole.size() / 3, whole.size() / 2, whole.size() - 9, whole.size() - 1})
            damaged.push_back({"cut to " + std::to_string(keep) + " bytes", whole.substr(0, keep)});
        damaged.push_back({"a byte more", whole + "x"});
        // The offset table: the first entry is 8 bytes before the first chunk; find the table
        // by the first chunk's offset (its own value points just past the table).
        std::string table = whole;
        size_t tablePos = std::string::npos;
        for (size_t p = 8; p + 8 <= whole.size(); ++p) {
            uint64_t v = 0;
            for (int b = 7; b >= 0; --b) v = v << 8 | uint8_t(whole[p + b]);
            const int lines = std::string(name) == "none" ? 1 : std::string(name) == "zip" ? 16 : std::string(name) == "piz" ? 32 : 256;
            const size_t chunks = (70 + lines - 1) / lines;
            if (v == p + 8 * chunks) {
                tablePos = p;
                break;
            }
        }
        ASSERT_NE(tablePos, std::string::npos);
        table[tablePos] ^= 0x10;
        damaged.push_back({"an offset changed", table});
        std::string zero = whole;
        for (int b = 0; b < 8; ++b) zero[tablePos + b] = 0;
        damaged.push_back({"an offset zeroed (as an interrupted writer leaves it)", zero});
        uint64_t first = 0;
        for (int b = 7; b >= 0; --b) first = first << 8 | uint8_t(whole[tablePos + b]);
        std::string size = whole;
        size[first + 4] ^= 0x01;  // the first chunk's data size
        damaged.push_back({"a chunk's size changed", size});
        std::string line = whole;
        line[first] ^= 0x01;  // the first chunk's scanline number
        damaged.push_back({"a chunk's scanline changed", line});
        for (const auto& [what, bytes] : damaged) {
            writeBytes(path, bytes);
            std::string why;
            EXPECT_FALSE(exr::verifyExr(path, r, &why)) << what;
            EXPECT_FALSE(why.empty()) << what;
        }
    }
}

TEST(ExrIo, AFileSizeLimitPartWayFailsCleanlyForEveryFormat) {
    // A write that stops part-way (the file-size limit, as a full disk would): exit 1 naming the
    // output, no output, no temporary, an existing output left whole. SIGXFSZ is ignored so the
    // writes fail with EFBIG instead of killing the process.
    const std::string dir = test::scratch("exr_fsize");
    const std::string in = dir + "/in.exr";
    // Noise in [0, 1): it compresses badly in every format, 8-bit ones included.
    Image noise(512, 256, 3);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (float& v : noise.pixels) v = u(rng);
    ASSERT_TRUE(writeImage(in, noise).ok());
    const std::string keep = dir + "/kept.exr";
    ASSERT_TRUE(writeImage(keep, smoothImage(8, 8, 3)).ok());
    const std::string before = readBytes(keep);
    struct Case {
        std::string out, options;
    };
    const std::vector<Case> cases = {{dir + "/o.exr", ""},           {dir + "/o_none.exr", "--compression none"},
                                     {dir + "/o_piz.exr", "--compression piz"}, {dir + "/o_half.exr", "--half"},
                                     {keep, ""},                      {dir + "/o.png", ""},
                                     {dir + "/o.tif", ""},            {dir + "/o.hdr", ""}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.out);
        // 64 KiB (ulimit -f counts 1024-byte blocks); every output here is larger: 256² of noise.
        const auto r = test::run("bash -c \"trap '' XFSZ; ulimit -f 64; " + std::string(SPHMAP_BIN) + " convert " + in +
                                 " -o " + c.out + " --to sphere --size 256 -q " + c.options + "\"");
        EXPECT_EQ(r.exitCode, 1) << r.output;
        EXPECT_NE(r.output.find(c.out), std::string::npos) << r.output;
        if (c.out.ends_with(".exr")) EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
        if (c.out != keep) EXPECT_FALSE(fs::exists(c.out));
    }
    EXPECT_EQ(readBytes(keep), before);
    EXPECT_FALSE(hasTemporary(dir));
    // Without the limit the same commands succeed (the failures above were the limit's).
    const auto ok = test::sphmap("convert " + in + " -o " + dir + "/o.exr --to sphere --size 256 -q");
    EXPECT_EQ(ok.exitCode, 0) << ok.output;
}

TEST(ExrIo, ThreadCountChangesNothing) {
    const std::string dir = test::scratch("exr_threads");
    const Image img = randomImage(300, 200, 4, 11);
    for (const char* c : {"zip", "piz", "dwaa"}) {
        std::vector<std::string> bytes;
        for (int t : {1, 2, 5}) {
            WriteOptions wo;
            wo.compression = c;
            wo.threads = t;
            const std::string path = dir + "/" + c + std::to_string(t) + ".exr";
            ASSERT_TRUE(writeImage(path, img, wo).ok());
            bytes.push_back(readBytes(path));
            ReadOptions ro;
            ro.threads = t;
            auto a = readImage(path, ro);
            ro.threads = 1;
            auto b = readImage(path, ro);
            ASSERT_TRUE(a.ok() && b.ok());
            EXPECT_EQ(a->image.pixels, b->image.pixels) << c << " " << t;
        }
        EXPECT_EQ(bytes[0], bytes[1]) << c;
        EXPECT_EQ(bytes[0], bytes[2]) << c;
    }
}

TEST(ExrIo, CompressionOption) {
    const std::string dir = test::scratch("exr_option");
    const std::string in = dir + "/in.exr";
    ASSERT_TRUE(writeImage(in, smoothImage(64, 32, 3)).ok());
    auto r = test::sphmap("convert " + in + " -o " + dir + "/d.exr --to sphere --size 32 -q");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(readImageInfo(dir + "/d.exr")->compression, kDefaultExrCompression);
    r = test::sphmap("convert " + in + " -o " + dir + "/p.exr --to sphere --size 32 --compression piz -q");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(readImageInfo(dir + "/p.exr")->compression, "piz");
    r = test::sphmap("blur " + in + " -o " + dir + "/b.exr --sigma 20 --compression none -q");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(readImageInfo(dir + "/b.exr")->compression, "none");
    // A name it does not know: a usage error naming the option and the choices, nothing written.
    r = test::sphmap("convert " + in + " -o " + dir + "/x.exr --to sphere --compression lzw");
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("--compression"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("piz"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir + "/x.exr"));
    // Every command that writes a map has it.
    for (const char* cmd : {"convert", "blur", "crop", "merge"})
        EXPECT_NE(test::sphmap(std::string(cmd) + " --help").output.find("--compression"), std::string::npos) << cmd;
}
