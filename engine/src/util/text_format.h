#pragma once
// Text helpers for messages and reports, shared by every layer (they use nothing of the library).
#include <cstdint>
#include <span>
#include <string>

namespace sparsemorph::util {

// "1.50 MiB", "512 bytes": binary units, two decimals.
std::string formatBytes(std::uint64_t bytes);
// printf-style formatting of up to three numbers into a std::string.
std::string formatNumbers(const char* format, double a, double b = 0.0, double c = 0.0);
// For "no target named 'jawOpn'": "; did you mean 'jawOpen'?" for the candidate within a few
// edits of `name` (case ignored), or "" when none is.
std::string didYouMean(const std::string& name, std::span<const std::string> candidates);
// "targets: a, b", or past `listed` of them "52 targets: a, b, ... and 44 more"; "no targets".
std::string listNames(std::span<const std::string> names, const char* what, std::size_t listed = 8);

}  // namespace sparsemorph::util
