// Colour transforms through OpenColorIO. The common spaces are built from OCIO's own
// transforms (no config file needed); any other name comes from the config $OCIO names.
#include "sphmap/color.h"

#include <OpenColorIO/OpenColorIO.h>

#include <array>
#include <mutex>

namespace OCIO = OCIO_NAMESPACE;

namespace sphmap {

namespace {

// encoded → linear
OCIO::ConstTransformRcPtr builtinDecode(const std::string& space) {
    if (space == "srgb" || space == "sRGB") {
        auto t = OCIO::ExponentWithLinearTransform::Create();
        t->setGamma({2.4, 2.4, 2.4, 1.0});
        t->setOffset({0.055, 0.055, 0.055, 0.0});
        t->setNegativeStyle(OCIO::NEGATIVE_LINEAR);
        return t;
    }
    if (space == "rec709") {
        auto t = OCIO::ExponentWithLinearTransform::Create();
        t->setGamma({1.0 / 0.45, 1.0 / 0.45, 1.0 / 0.45, 1.0});
        t->setOffset({0.099, 0.099, 0.099, 0.0});
        t->setNegativeStyle(OCIO::NEGATIVE_LINEAR);
        return t;
    }
    if (space == "gamma2.2") {
        auto t = OCIO::ExponentTransform::Create();
        t->setValue({2.2, 2.2, 2.2, 1.0});
        t->setNegativeStyle(OCIO::NEGATIVE_MIRROR);
        return t;
    }
    return nullptr;
}

Result<OCIO::ConstCPUProcessorRcPtr> processorFor(const std::string& space, bool toLinearDir) {
    try {
        if (auto t = builtinDecode(space)) {
            auto config = OCIO::Config::CreateRaw();
            auto proc = config->getProcessor(t, toLinearDir ? OCIO::TRANSFORM_DIR_FORWARD : OCIO::TRANSFORM_DIR_INVERSE);
            return proc->getDefaultCPUProcessor();
        }
        auto config = OCIO::GetCurrentConfig();
        if (!config || !config->getColorSpace(space.c_str())) {
            std::string names;
            for (const auto& n : colorSpaceNames()) names += (names.empty() ? "" : ", ") + n;
            return Status::error("unknown colour space '" + space + "' (built in: " + names +
                                 "; others from the OCIO config that $OCIO names)");
        }
        auto proc = toLinearDir ? config->getProcessor(space.c_str(), OCIO::ROLE_SCENE_LINEAR)
                                : config->getProcessor(OCIO::ROLE_SCENE_LINEAR, space.c_str());
        return proc->getDefaultCPUProcessor();
    } catch (const OCIO::Exception& e) {
        return Status::error(std::string("OpenColorIO: ") + e.what());
    }
}

Status apply(Image& image, const std::string& space, bool toLinearDir) {
    if (space == "linear" || space == "raw" || space.empty() || image.empty()) return {};
    auto proc = processorFor(space, toLinearDir);
    if (!proc) return proc.status();
    try {
        if (image.channels == 3 || image.channels == 4) {
            OCIO::PackedImageDesc desc(image.pixels.data(), image.width, image.height, image.channels);
            (*proc)->apply(desc);
        } else {
            const int nc = image.channels;
            for (size_t i = 0; i < image.pixelCount(); ++i) {
                float rgb[3] = {image.pixels[i * nc], image.pixels[i * nc], image.pixels[i * nc]};
                (*proc)->applyRGB(rgb);
                image.pixels[i * nc] = rgb[0];
            }
        }
    } catch (const OCIO::Exception& e) {
        return Status::error(std::string("OpenColorIO: ") + e.what());
    }
    return {};
}

} // namespace

std::vector<std::string> colorSpaceNames() { return {"srgb", "linear", "gamma2.2", "rec709"}; }

Status toLinear(Image& image, const std::string& space) { return apply(image, space, true); }
Status fromLinear(Image& image, const std::string& space) { return apply(image, space, false); }

} // namespace sphmap
