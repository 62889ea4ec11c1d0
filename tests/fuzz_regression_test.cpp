// Every input kept under tests/fuzz/regressions/<target>/ (those that once crashed or broke an
// invariant of a fuzz target, and hand-made edge cases) replayed through the same entry the
// libFuzzer executable runs (fuzz/fuzz_entries.h), in the Release and the sanitizer builds.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "fuzz/fuzz_entries.h"

namespace sparsemorph {
namespace {

TEST(FuzzRegressions, EveryKeptInputRunsCleanly) {
  const std::filesystem::path root = SPARSEMORPH_FUZZ_REGRESSIONS;
  ASSERT_TRUE(std::filesystem::is_directory(root)) << root;
  std::size_t replayed = 0;
  for (const auto& target : std::filesystem::directory_iterator(root)) {
    const fuzz::Entry entry = fuzz::entryNamed(target.path().filename().string());
    ASSERT_NE(entry, nullptr) << "no fuzz target named " << target.path().filename();
    for (const auto& input : std::filesystem::directory_iterator(target.path())) {
      std::ifstream in(input.path(), std::ios::binary);
      const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
      EXPECT_TRUE(entry(bytes)) << input.path();
      ++replayed;
    }
  }
  EXPECT_GT(replayed, 0u);
}

}  // namespace
}  // namespace sparsemorph
