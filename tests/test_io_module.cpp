// OpenImageIO lives in libsphmap_io.so, opened on the first read or write of a format other than
// EXR (lib/src/io/io_module.h; EXR goes through OpenEXR directly): the sphmap binary does not load
// it to start, and a missing or wrong module is a clear error naming it, never a crash.
#include <filesystem>
#include <fstream>
#include <string>

#include "sphmap/io.h"
#include "test_support.h"

using namespace sphmap;

namespace {

std::string bin() { return SPHMAP_BIN; }

/// The libraries the dynamic loader maps for the binary (what ldd prints, without ldd).
std::string loadedLibraries() { return test::run("LD_TRACE_LOADED_OBJECTS=1 " + bin()).output; }

} // namespace

TEST(IoModule, TheBinaryDoesNotLinkOpenImageIO) {
    const std::string libs = loadedLibraries();
    // The trace did list the libraries (libc at least), so an absence below means something.
    ASSERT_NE(libs.find("libc.so"), std::string::npos) << libs;
    EXPECT_EQ(libs.find("libOpenImageIO"), std::string::npos) << libs;
    EXPECT_EQ(libs.find("libsphmap_io"), std::string::npos) << libs;
    // ...and the module beside it does.
    const std::string module = std::filesystem::path(bin()).parent_path() / "libsphmap_io.so";
    ASSERT_TRUE(std::filesystem::exists(module)) << module;
    const std::string moduleLibs = test::run("ldd " + module).output;
    EXPECT_NE(moduleLibs.find("libOpenImageIO"), std::string::npos) << moduleLibs;
}

TEST(IoModule, MissingModuleIsAnErrorNamingIt) {
    const std::string missing = test::scratch("io_module") + "/no_such_libsphmap_io.so";
    const std::string env = "SPHMAP_IO_MODULE=" + missing + " ";
    // No image read or written: the module is not needed.
    const auto version = test::run(env + bin() + " --version");
    EXPECT_EQ(version.exitCode, 0) << version.output;
    // Reading a JPEG: exit 1 (a runtime failure), the message names the module, the path and the file.
    const std::string image = test::projectData("gene_miller.jpg");
    const auto info = test::run(env + bin() + " info " + image);
    EXPECT_EQ(info.exitCode, 1) << info.output;
    EXPECT_NE(info.output.find("cannot load the image I/O module"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find(missing + ": no such file"), std::string::npos) << info.output;
    EXPECT_NE(info.output.find("gene_miller.jpg"), std::string::npos) << info.output;
    EXPECT_EQ(info.output.find("AddressSanitizer"), std::string::npos) << info.output;
    // EXR in and out goes through OpenEXR itself (lib/src/io/exr_direct.h): no module needed...
    const std::string exr = test::projectData("courtyard.exr");
    const std::string out = test::scratch("io_module") + "/no_module.exr";
    std::filesystem::remove(out);
    const auto exrInfo = test::run(env + bin() + " info " + exr);
    EXPECT_EQ(exrInfo.exitCode, 0) << exrInfo.output;
    EXPECT_NE(exrInfo.output.find("openexr"), std::string::npos) << exrInfo.output;
    const auto exrConvert = test::run(env + bin() + " convert " + exr + " -o " + out + " --to latlong --size 64 -q");
    EXPECT_EQ(exrConvert.exitCode, 0) << exrConvert.output;
    EXPECT_TRUE(readImageInfo(out).ok());
    // ...but writing any other format does.
    const auto png = test::run(env + bin() + " convert " + exr + " -o " + out + ".png --to latlong --size 64 -q");
    EXPECT_EQ(png.exitCode, 1) << png.output;
    EXPECT_NE(png.output.find("cannot load the image I/O module"), std::string::npos) << png.output;
    EXPECT_FALSE(std::filesystem::exists(out + ".png"));
    // A file that does not exist is still reported as such, without the module.
    const auto absent = test::run(env + bin() + " info " + missing + ".exr");
    EXPECT_EQ(absent.exitCode, 1) << absent.output;
    EXPECT_NE(absent.output.find("no such file"), std::string::npos) << absent.output;
    EXPECT_EQ(absent.output.find("I/O module"), std::string::npos) << absent.output;
}

TEST(IoModule, OverrideWithARelativePathIsTheCurrentFolder) {
    // SPHMAP_IO_MODULE=libsphmap_io.so means ./libsphmap_io.so, as a path does, not a search.
    const std::string binDir = std::filesystem::path(bin()).parent_path();
    const auto r = test::run("cd " + binDir + " && SPHMAP_IO_MODULE=libsphmap_io.so " + bin() + " info " +
                             test::projectData("gene_miller.jpg"));
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("jpeg"), std::string::npos) << r.output;
    const std::string dir = test::scratch("io_module_rel");
    const auto elsewhere = test::run("cd " + dir + " && SPHMAP_IO_MODULE=libsphmap_io.so " + bin() + " info " +
                                     test::projectData("gene_miller.jpg"));
    EXPECT_EQ(elsewhere.exitCode, 1) << elsewhere.output;
    EXPECT_NE(elsewhere.output.find("./libsphmap_io.so: no such file"), std::string::npos) << elsewhere.output;
}

TEST(IoModule, AFileThatIsNotAModuleIsAnErrorWithTheLoadersReason) {
    const std::string dir = test::scratch("io_module_bad");
    const std::string fake = dir + "/libsphmap_io.so";
    std::ofstream(fake) << "not a shared object\n";
    const std::string out = dir + "/out.png";
    const auto r = test::run("SPHMAP_IO_MODULE=" + fake + " " + bin() + " convert " + test::projectData("courtyard.exr") +
                             " -o " + out + " --to sphere --size 32");
    EXPECT_EQ(r.exitCode, 1) << r.output;
    // dlerror() for a text file: "...: invalid ELF header" or "file too short" (glibc's words).
    EXPECT_NE(r.output.find(fake + ": "), std::string::npos) << r.output;
    EXPECT_TRUE(r.output.find("ELF") != std::string::npos || r.output.find("too short") != std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(IoModule, InProcessReadAndWriteGoThroughTheModule) {
    // The test program lives in build/tests: the module is found through its run path
    // (build/bin). A float TIFF goes through the module (OIIO), an EXR through OpenEXR directly;
    // both exact.
    Image img(8, 4, 3);
    for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(i) * 0.25f;
    for (const char* name : {"a.tif", "a.exr"}) {
        const std::string path = test::scratch("io_module_rw") + "/" + name;
        WriteOptions wo;
        wo.layout = Layout::LatLong;
        const Status s = writeImage(path, img, wo);
        ASSERT_TRUE(s.ok()) << s.message();
        auto r = readImage(path);
        ASSERT_TRUE(r.ok()) << r.message();
        EXPECT_EQ(r->info.format, std::string(name) == "a.tif" ? "tiff" : "openexr");
        if (std::string(name) == "a.exr") {
            ASSERT_TRUE(r->info.layoutAttribute.has_value());
            EXPECT_EQ(*r->info.layoutAttribute, Layout::LatLong);
        }
        ASSERT_EQ(r->image.pixels.size(), img.pixels.size());
        for (size_t i = 0; i < img.pixels.size(); ++i) EXPECT_EQ(r->image.pixels[i], img.pixels[i]) << name << " " << i;
    }
}
