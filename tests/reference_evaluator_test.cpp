// The CPU reference evaluator against hand-computed values.
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/error.h>
#include <sparsemorph/morph/reference_evaluator.h>

#include "test_meshes.h"

namespace sparsemorph {
namespace {

using ::testing::HasSubstr;

TEST(ReferenceEvaluator, AppliesTheBlendShapeFormula) {
  const MorphMesh mesh = test::makeTriangleMesh();
  const std::vector<float> w = {0.5f, -2.0f};
  const ReferencePose pose = evaluateReference(mesh, w);
  EXPECT_EQ(pose.positions[0], glm::dvec3(0, 0.5, 0));
  EXPECT_EQ(pose.positions[1], glm::dvec3(1, 0, 0));
  EXPECT_EQ(pose.positions[2], glm::dvec3(2 - 2.0, 1.0, 0));
  EXPECT_EQ(pose.positionDeltas[2], glm::dvec3(-2.0, 1.0, 0));
  // vertex 0: normal (0,0,1) + 0.5*(0,1,-1) = (0,0.5,0.5) -> renormalized
  EXPECT_NEAR(pose.normals[0].y, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(pose.normals[0].z, std::sqrt(0.5), 1e-12);
  EXPECT_EQ(pose.normals[1], glm::dvec3(0, 0, 1));  // untouched
  EXPECT_EQ(pose.normalTouched[1], 0);
}

TEST(ReferenceEvaluator, WeightsAboveOneExtrapolate) {
  const MorphMesh mesh = test::makeTriangleMesh();
  const ReferencePose pose = evaluateReference(mesh, std::vector<float>{3.0f, 0.0f});
  EXPECT_EQ(pose.positions[2], glm::dvec3(2, 6, 0));
}

TEST(ReferenceEvaluator, ZeroLengthNormalKeepsTheBaseNormal) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.targets[1].deltas[0].normal = {0, 0, -1};  // weight 1 cancels vertex 2's normal
  const ReferencePose pose = evaluateReference(mesh, std::vector<float>{0.0f, 1.0f});
  EXPECT_EQ(pose.normals[2], glm::dvec3(0, 0, 1));
}

TEST(ReferenceEvaluator, ThresholdDeactivatesSmallWeights) {
  const MorphMesh mesh = test::makeTriangleMesh();
  const ReferencePose pose = evaluateReference(mesh, std::vector<float>{0.05f, 1.0f}, 0.1f);
  EXPECT_EQ(pose.positions[0], glm::dvec3(0, 0, 0));
  EXPECT_EQ(pose.positions[2], glm::dvec3(3, 0, 0));
}

TEST(ReferenceEvaluator, RefusesTheWrongNumberOfWeights) {
  const MorphMesh mesh = test::makeTriangleMesh();
  EXPECT_THAT([&] { evaluateReference(mesh, std::vector<float>{1.0f}); },
              ::testing::ThrowsMessage<Error>(HasSubstr("got 1 weights for 2 targets")));
}

TEST(ReferenceEvaluator, RefusesNanWeights) {
  const MorphMesh mesh = test::makeTriangleMesh();
  const std::vector<float> w = {0.0f, std::numeric_limits<float>::quiet_NaN()};
  EXPECT_THAT([&] { evaluateReference(mesh, w); },
              ::testing::ThrowsMessage<Error>(HasSubstr("weight 1 ('push') is nan")));
}

TEST(PrecisionBound, GrowsWithWeightsAndActiveTargets) {
  const MorphMesh mesh = test::makeTriangleMesh();
  const PrecisionBound one = precisionBound(mesh, std::vector<float>{1.0f, 0.0f});
  const PrecisionBound two = precisionBound(mesh, std::vector<float>{2.0f, 0.0f});
  const PrecisionBound both = precisionBound(mesh, std::vector<float>{1.0f, 1.0f});
  EXPECT_DOUBLE_EQ(one.position, 2.0 * (std::ldexp(1.0, -15) + 2 * std::ldexp(1.0, -19)));
  EXPECT_DOUBLE_EQ(two.position, 2.0 * one.position);
  EXPECT_GT(both.position, one.position);
  EXPECT_EQ(precisionBound(mesh, std::vector<float>{0.0f, 0.0f}).position, 0.0);
}

}  // namespace
}  // namespace sparsemorph
