#pragma once
// Text helpers for messages and reports, shared by every layer (they use nothing of the library).
#include <cstdint>
#include <string>

namespace sparsemorph::util {

// "1.50 MiB", "512 bytes": binary units, two decimals.
std::string formatBytes(std::uint64_t bytes);
// printf-style formatting of up to three numbers into a std::string.
std::string formatNumbers(const char* format, double a, double b = 0.0, double c = 0.0);

}  // namespace sparsemorph::util
