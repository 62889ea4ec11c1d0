#pragma once
// Where the library keeps what it measures or compiles once per device (the cost model behind
// auto, the pipeline cache): SPARSEMORPH_CACHE_DIR, else $XDG_CACHE_HOME/sparsemorph, else
// ~/.cache/sparsemorph.
#include <filesystem>
#include <string>
#include <string_view>

namespace sparsemorph::util {

std::filesystem::path cacheDirectory();
// `name` with every character but letters, digits, '.' and '-' made '_': a file name from a
// device name and driver version.
std::string cacheFileName(std::string_view name);
// Writes `bytes` to `path` through a temporary file renamed over it (another process reading
// or writing it meanwhile sees the old file or the new, never half of one). False on failure.
bool writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace sparsemorph::util
