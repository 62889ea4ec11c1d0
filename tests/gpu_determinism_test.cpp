// The same inputs give bit-identical buffers: in one process, and in separate processes.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "determinism_workload.h"
#include "gpu_test_support.h"

namespace sparsemorph::test {
namespace {

std::vector<std::byte> readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  std::memcpy(bytes.data(), chars.data(), chars.size());
  return bytes;
}

TEST_F(GpuTest, RepeatedEvaluationsAreBitIdentical) {
  const MorphMesh mesh = determinismMesh();
  const auto weights = determinismWeights();
  const auto first = evaluationBytes(context(), mesh, weights);
  for (int run = 0; run < 3; ++run) {
    ASSERT_EQ(evaluationBytes(context(), mesh, weights), first) << "run " << run;
  }
  // And the result is right, not merely repeatable.
  MorphEvaluator evaluator(context().device(), mesh);
  MorphInstance instance = evaluator.createInstance();
  instance.setWeights(weights);
  evaluate(instance);
  expectMatchesReference(mesh, instance, weights);
}

TEST_F(GpuTest, SeparateProcessesGiveBitIdenticalBuffers) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sparsemorph-determinism-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string helper = SPARSEMORPH_DETERMINISM_HELPER;
  for (int i = 0; i < 2; ++i) {
    const std::string cmd = "'" + helper + "' '" + (dir / ("run" + std::to_string(i))).string() + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  const auto a = readFile(dir / "run0");
  const auto b = readFile(dir / "run1");
  std::filesystem::remove_all(dir);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, evaluationBytes(context(), determinismMesh(), determinismWeights()));
}

}  // namespace
}  // namespace sparsemorph::test
