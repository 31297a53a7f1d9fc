#pragma once
// Writers the blur and convert commands share for engine formats: KTX2 cube maps and the
// mip-mapped OpenEXR of a prefiltered chain (docs/blur.md, "Prefiltered chains").
#include <string>
#include <utility>
#include <vector>

#include "command.h"

namespace sphmap::cli {

/// Does the path end in .ktx2 (any case)?
bool isKtx2Path(const std::string& path);

/// Writes cube levels (cube strips, level l of faces max(1, n >> l)) as KTX2, refusing to
/// overwrite an input; `--half` picks RGBA16F, else RGBA32F. Throws RuntimeError on failure.
void writeKtx2Output(const std::string& path, const std::vector<Image>& levels, const OutputOptions& options,
                     const std::vector<std::string>& inputs, const std::string& command,
                     const std::vector<std::pair<std::string, std::string>>& keyValues = {});

} // namespace sphmap::cli
