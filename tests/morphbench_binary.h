#pragma once
// The morphbench the tests run (SPARSEMORPH_MORPHBENCH, set where it is built) and its JSON.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace sparsemorph::test {

#ifdef SPARSEMORPH_MORPHBENCH
inline const std::string kMorphbench = SPARSEMORPH_MORPHBENCH;
#define REQUIRE_MORPHBENCH() (void)0
#else
inline const std::string kMorphbench;
#define REQUIRE_MORPHBENCH() GTEST_SKIP() << "morphbench is not built (SPARSEMORPH_BUILD_BENCHMARKS=OFF)"
#endif

inline nlohmann::json readJson(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

}  // namespace sparsemorph::test
