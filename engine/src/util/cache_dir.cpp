#include "util/cache_dir.h"

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <system_error>

#include <unistd.h>

namespace sparsemorph::util {

std::filesystem::path cacheDirectory() {
  if (const char* d = std::getenv("SPARSEMORPH_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::filesystem::path(x) / "sparsemorph";
  const char* home = std::getenv("HOME");
  return std::filesystem::path(home && *home ? home : "/tmp") / ".cache" / "sparsemorph";
}

std::string cacheFileName(std::string_view name) {
  std::string out(name);
  for (char& c : out) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-') c = '_';
  }
  return out;
}

bool writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  // Unique per process and call: processes (and threads) writing at once never share a file.
  const std::filesystem::path temporary = path.string() + "." + std::to_string(::getpid()) + "." +
                                          std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()))) return false;
  }
  std::filesystem::rename(temporary, path, ec);
  if (ec) std::filesystem::remove(temporary, ec);
  return !ec;
}

}  // namespace sparsemorph::util
