#pragma once
// Where the viewer tests find their meshes: the project's data/ folder (the README's sample)
// first, then the shared data the project was built from.
#include <filesystem>
#include <string>

namespace sphview::test {

/// data/<relative> if the project has it, else <shared data>/<relative>.
inline std::string dataFile(const std::string& relative)
{
    const std::filesystem::path local = std::filesystem::path(SPHMAP_SOURCE_DIR) / "data" / relative;
    std::error_code ec;
    if (std::filesystem::is_regular_file(local, ec)) return local.string();
    return (std::filesystem::path(SPHMAP_SHARED_DATA) / relative).string();
}

} // namespace sphview::test
