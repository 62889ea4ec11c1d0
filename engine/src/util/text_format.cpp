#include "util/text_format.h"

#include <cstdio>

namespace sparsemorph::util {

std::string formatBytes(std::uint64_t bytes) {
  const char* units[] = {"KiB", "MiB", "GiB", "TiB"};
  char text[64];
  if (bytes < 1024) {
    std::snprintf(text, sizeof text, "%llu bytes", static_cast<unsigned long long>(bytes));
    return text;
  }
  int unit = 0;
  double value = static_cast<double>(bytes) / 1024.0;
  while (unit < 3 && value >= 1024.0) {
    value /= 1024.0;
    ++unit;
  }
  std::snprintf(text, sizeof text, "%.2f %s", value, units[unit]);
  return text;
}

std::string formatNumbers(const char* format, double a, double b, double c) {
  char text[160];
  std::snprintf(text, sizeof text, format, a, b, c);
  return text;
}

}  // namespace sparsemorph::util
