#pragma once
// Colour transforms (OpenColorIO underneath).
#include <string>
#include <vector>

#include "sphmap/image.h"
#include "sphmap/status.h"

namespace sphmap {

/// The colour spaces known without an OCIO config: "srgb", "linear", "gamma2.2", "rec709".
/// Any other name is looked up in the config that $OCIO names.
std::vector<std::string> colorSpaceNames();

/// Turns encoded values in `space` into scene-linear, in place (colour channels only).
Status toLinear(Image& image, const std::string& space);
/// Turns scene-linear into `space` for display, in place (colour channels only).
Status fromLinear(Image& image, const std::string& space);

} // namespace sphmap
