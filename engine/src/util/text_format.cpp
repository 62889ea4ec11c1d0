#include "util/text_format.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <vector>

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

namespace sparsemorph::util {
namespace {

// Edits (insert, delete, replace) from a to b, case ignored.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) == std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string didYouMean(const std::string& name, std::span<const std::string> candidates) {
  std::size_t best = std::max<std::size_t>(2, name.size() / 3) + 1;
  std::string nearest;
  for (const std::string& c : candidates) {
    const std::size_t d = editDistance(name, c);
    if (d < best) best = d, nearest = c;
  }
  return nearest.empty() ? "" : "; did you mean '" + nearest + "'?";
}

std::string listNames(std::span<const std::string> names, const char* what, std::size_t listed) {
  if (names.empty()) return std::string("no ") + what;
  std::string out = (names.size() > listed ? std::to_string(names.size()) + " " : std::string()) + what + ": ";
  for (std::size_t i = 0; i < names.size() && i < listed; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > listed) out += " and " + std::to_string(names.size() - listed) + " more";
  return out;
}

}  // namespace sparsemorph::util
