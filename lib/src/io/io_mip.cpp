// The tiled, mip-mapped OpenEXR of a prefiltered chain (sphmap/mip_chain.h). The same policy as
// writeImage (io.cpp), through the same helpers (temp_files.h): checks first, a temporary file
// beside the target, every level read back, then a rename; OpenImageIO itself is reached through
// the module's table.
#include <filesystem>
#include <system_error>

#include "io/io_module.h"
#include "io/temp_files.h"
#include "sphmap/mip_chain.h"

namespace fs = std::filesystem;

namespace sphmap {

Status writeMipChainExr(const std::string& path, const std::vector<Image>& levels, const MipChainWriteOptions& options,
                        WriteStats* stats) {
    if (path.empty()) return Status::error("empty output path");
    const std::string ext = lowerExtension(path);
    if (ext != ".exr") return Status::error("a mip-mapped chain is written as OpenEXR (.exr) or KTX2 (.ktx2) (" + path + ")");
    if (levels.empty() || levels[0].empty()) return Status::error("nothing to write (" + path + ")");
    const glm::ivec2 base(levels[0].width, levels[0].height);
    if (Status s = checkMipBase(options.layout, base); !s) return Status::error(s.message() + " (" + path + ")");
    if (int(levels.size()) != fullMipCount(base))
        return Status::error("a mip-mapped OpenEXR holds every level down to 1×1: " + std::to_string(fullMipCount(base)) +
                             " for " + std::to_string(base.x) + "×" + std::to_string(base.y) + ", got " +
                             std::to_string(levels.size()) + " (" + path + ")");
    const int nc = levels[0].channels;
    if (nc < 1 || nc > 4) return Status::error("nothing to write (" + path + ")");
    for (size_t l = 0; l < levels.size(); ++l) {
        const glm::ivec2 want = mipSize(base, int(l));
        if (levels[l].width != want.x || levels[l].height != want.y || levels[l].channels != nc)
            return Status::error("mip level " + std::to_string(l) + " is " + std::to_string(levels[l].width) + "×" +
                                 std::to_string(levels[l].height) + ", expected " + std::to_string(want.x) + "×" +
                                 std::to_string(want.y) + " (" + path + ")");
    }

    auto target = checkOutputTarget(path, options.overwrite, "a mip-mapped file");
    if (!target) return target.status();

    std::string error;
    const iomod::Table* mod = iomod::ioModule(&error);
    if (!mod) return Status::error(error + " (" + path + ")");

    // Half: clamp to its range (never Inf), as writeImage does.
    WriteStats local;
    std::vector<PixelBuffer> clamped;
    iomod::MipWriteRequest request;
    request.channels = nc;
    request.type = options.half ? iomod::SampleType::Half : iomod::SampleType::Float;
    for (const Image& level : levels) {
        request.widths.push_back(level.width);
        request.heights.push_back(level.height);
        if (!options.half) {
            request.pixels.push_back(level.pixels.data());
            continue;
        }
        clamped.push_back(level.pixels);
        for (float& v : clamped.back()) v = clampToHalf(v, local.clampedHalf);
    }
    if (options.half)
        for (const auto& c : clamped) request.pixels.push_back(c.data());
    request.sphmapLayout = std::string(layoutName(options.layout));
    request.textureFormat = options.layout == Layout::CubeStrip ? "CubeFace Environment" : "LatLong Environment";
    request.attributes = options.attributes;

    OutputFile out(std::move(*target), ext);
    const std::string& writePath = out.path();
    switch (mod->writeMipmappedFile(writePath.c_str(), &request, &error)) {
    case iomod::WriteResult::Ok: break;
    case iomod::WriteResult::UnknownFormat: return Status::error("cannot write a mip-mapped file: " + error + " (" + path + ")");
    case iomod::WriteResult::OpenFailed: return Status::error("cannot write: " + error + " (" + path + ")");
    case iomod::WriteResult::WriteFailed: return Status::error("writing failed (disk full?): " + error + " (" + path + ")");
    }
    std::error_code ec;
    if (fs::file_size(writePath, ec) == 0 || ec) return Status::error("writing failed: the file came out empty (" + path + ")");
    if (!mod->verifyMipmappedFile(writePath.c_str(), &request, &error))
        return Status::error("writing failed (disk full?): " + error + " (" + path + ")");
    if (Status s = out.commit(); !s) return s;
    reportWrite(local, stats, options.reporter, ext, path);
    return {};
}

} // namespace sphmap
