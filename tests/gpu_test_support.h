#pragma once
// GPU test support: one Context per test process with the Khronos validation layer and
// synchronization validation on; every test fails on any error or warning it reports.
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sparsemorph/sparsemorph.h>

namespace sparsemorph::test {

Context& gpuContext();

class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;  // fails the test on validation messages
  Context& context() { return gpuContext(); }

  // Records one evaluation of `instance` and waits for it.
  void evaluate(const MorphInstance& instance, const RecordOptions& options = {});
};

struct Comparison {
  double maxPositionError = 0.0;
  double maxPositionDeltaError = 0.0;
  double maxNormalDeltaError = 0.0;
  double maxNormalError = 0.0;
  double maxTangentError = 0.0;
};

// Checks the finalized output, the decoded accumulator and the compaction state of `instance`
// (already evaluated with `weights`) against the CPU reference and the stated precision bound.
// Adds gtest failures; returns the largest errors seen. In gpu_sparse_checks.cpp (white-box:
// links sparsemorph_testing).
Comparison expectMatchesReference(const MorphMesh& mesh, const MorphInstance& instance, std::span<const float> weights,
                                  float threshold = 0.0f);

// Evaluates `a` and `b` (instances of two encodings of `mesh`) with `weights`: `a` matches the
// reference, and both have the same accumulator and finalized vertices, bit for bit.
void expectSameSums(const MorphMesh& mesh, MorphInstance& a, MorphInstance& b, std::span<const float> weights);

// A method's read-back (`got`, posed with `weights`) against the CPU reference: positions within
// the stated precision bound, normals within four times theirs; not every vertex exact.
void expectWithinBound(const MorphMesh& mesh, std::span<const float> weights, const std::vector<MorphVertex>& got,
                       const char* what);

// Under a device profile (SPARSEMORPH_DEVICE_PROFILE, the ctest label `profiles`) the device may
// lack what a test's method needs: the method is then refused by name, and the test skips with
// that refusal. Empty: the device has it all. `storageBuffersPerStage`: a method's
// MethodInfo::storageBuffersPerStage, the least it binds a stage.
std::string missingOnThisDevice(const DeviceFeatures& needs, std::uint32_t storageBuffersPerStage = 0);
#define SKIP_UNLESS_DEVICE_HAS(needs)                                              \
  do {                                                                             \
    const std::string missing_ = ::sparsemorph::test::missingOnThisDevice(needs);  \
    if (!missing_.empty()) GTEST_SKIP() << "the device lacks " << missing_;       \
  } while (0)
// The name of the device profile the tests run under, empty for none.
std::string deviceProfile();
// Under a profile: whether `message` is a refusal by name of a feature or limit the device lacks.
bool isProfileRefusal(const std::string& message);
#define SKIP_IF_THE_PROFILE_REFUSES(...)                                                   \
  try {                                                                                    \
    __VA_ARGS__;                                                                           \
  } catch (const ::sparsemorph::Error& e) {                                                \
    if (::sparsemorph::test::isProfileRefusal(e.what())) GTEST_SKIP() << "refused: " << e.what(); \
    throw;                                                                                 \
  }

}  // namespace sparsemorph::test
