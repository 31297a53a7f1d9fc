#pragma once
// Where the viewer tests find their meshes: the project's data/ folder.
#include <filesystem>
#include <string>

namespace sphview::test {

/// data/<relative>.
inline std::string dataFile(const std::string& relative)
{
    return (std::filesystem::path(SPHMAP_SOURCE_DIR) / "data" / relative).string();
}

} // namespace sphview::test
