// KTX2 output for blur and convert (tools/chain_output.h).
#include "chain_output.h"

#include <algorithm>
#include <filesystem>

#include "sphmap/ktx2.h"

namespace sphmap::cli {

bool isKtx2Path(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext == ".ktx2";
}

void writeKtx2Output(const std::string& path, const std::vector<Image>& levels, const OutputOptions& options,
                     const std::vector<std::string>& inputs, const std::string& command,
                     const std::vector<std::pair<std::string, std::string>>& keyValues) {
    refuseOverwritingInputs(path, inputs);
    Ktx2Options ko;
    ko.half = options.half;
    ko.keyValues = keyValues;
    ko.reporter.warn = [command](const std::string& s) { warn(command, s); };
    if (Status s = writeKtx2Cube(path, levels, ko); !s) throw RuntimeError(s.message());
}

} // namespace sphmap::cli
