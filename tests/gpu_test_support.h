#pragma once
// GPU test support: one Context per test process with the Khronos validation layer and
// synchronization validation on; every test fails on any error or warning it reports.
#include <span>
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
// Adds gtest failures; returns the largest errors seen.
Comparison expectMatchesReference(const MorphMesh& mesh, const MorphInstance& instance, std::span<const float> weights,
                                  float threshold = 0.0f);

// A method's read-back (`got`, posed with `weights`) against the CPU reference: positions within
// the stated precision bound, normals within four times theirs; not every vertex exact.
void expectWithinBound(const MorphMesh& mesh, std::span<const float> weights, const std::vector<MorphVertex>& got,
                       const char* what);

}  // namespace sparsemorph::test
