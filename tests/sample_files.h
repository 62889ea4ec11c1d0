#pragma once
// Where the third-party glTF samples are (../shared/gltf-samples, never copied here), and the
// skip every test that uses them starts with.
#include <filesystem>

#include <gtest/gtest.h>

namespace sparsemorph::test {

inline const std::filesystem::path kSamples = SPARSEMORPH_GLTF_SAMPLES;

}  // namespace sparsemorph::test

#define REQUIRE_SAMPLES()                                          \
  if (!std::filesystem::is_directory(::sparsemorph::test::kSamples)) \
  GTEST_SKIP() << ::sparsemorph::test::kSamples << " is absent: sample tests skipped"
