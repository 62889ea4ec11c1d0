#pragma once
// Why a file could not be opened, for the error that names it: "<path>: cannot open the file (no
// such file)", "(a directory)", or the system's reason ("permission denied"). Call it right after
// the failed open, while errno still holds that open's reason.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

namespace sparsemorph::util {

// A directory opens as a stream on Linux and fails only when read: the loaders check for it.
inline bool isDirectory(const std::filesystem::path& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec);
}

inline std::string openFailure(const std::filesystem::path& path) {
  const int reason = errno;
  std::error_code ec;
  std::string why;
  if (!std::filesystem::exists(path, ec)) {
    why = "no such file";
  } else if (std::filesystem::is_directory(path, ec)) {
    why = "a directory, not a file";
  } else {
    why = reason != 0 ? std::strerror(reason) : "unknown reason";
  }
  return path.string() + ": cannot open the file (" + why + ")";
}

}  // namespace sparsemorph::util
