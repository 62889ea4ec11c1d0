// Dense target data -> sparse targets.
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/error.h>
#include <sparsemorph/morph/morph_mesh.h>

#include "test_meshes.h"

namespace sparsemorph {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(SparseBuilder, KeepsExactlyTheVerticesThatMoveByDefault) {
  const std::vector<glm::vec3> dp = {{0, 0, 0}, {1e-30f, 0, 0}, {0, 0, 0}, {0, -2, 0}};
  const std::vector<glm::vec3> dn = {{0, 0, 0}, {0, 0, 0}, {0, 0.5f, 0}, {0, 0, 0}};
  const MorphTarget t = sparseTargetFromDeltas("blink", 4, dp, dn);
  EXPECT_EQ(t.name, "blink");
  ASSERT_EQ(t.deltas.size(), 3u);  // vertex 0 does not move; a tiny or normal-only change counts
  EXPECT_EQ(t.deltas[0].vertex, 1u);
  EXPECT_EQ(t.deltas[1].vertex, 2u);
  EXPECT_EQ(t.deltas[1].normal, glm::vec3(0, 0.5f, 0));
  EXPECT_EQ(t.deltas[2].vertex, 3u);
  EXPECT_EQ(t.deltas[2].position, glm::vec3(0, -2, 0));
}

TEST(SparseBuilder, ThresholdDropsSmallDeltas) {
  const std::vector<glm::vec3> dp = {{0.001f, 0, 0}, {0, 0.02f, 0}, {0, 0, -0.011f}};
  SparseBuildOptions options;
  options.threshold = 0.01f;
  const MorphTarget t = sparseTargetFromDeltas("t", 3, dp, {}, options);
  ASSERT_EQ(t.deltas.size(), 2u);
  EXPECT_EQ(t.deltas[0].vertex, 1u);
  EXPECT_EQ(t.deltas[1].vertex, 2u);
  EXPECT_EQ(t.deltas[1].normal, glm::vec3(0.0f));
}

TEST(SparseBuilder, FromAbsoluteShapeStoresOffsets) {
  const MorphMesh base = test::makeTriangleMesh();
  const std::vector<glm::vec3> shape = {{0, 0, 0}, {1, 0.5f, 0}, {2, 0, 0}};
  const std::vector<glm::vec3> normals = {{0, 0, 1}, {0, 0.6f, 0.8f}, {0, 0, 1}};
  const MorphTarget t = sparseTargetFromShape("smile", base, shape, normals);
  ASSERT_EQ(t.deltas.size(), 1u);
  EXPECT_EQ(t.deltas[0].vertex, 1u);
  EXPECT_EQ(t.deltas[0].position, glm::vec3(0, 0.5f, 0));
  EXPECT_NEAR(t.deltas[0].normal.y, 0.6f, 1e-7f);
  EXPECT_NEAR(t.deltas[0].normal.z, -0.2f, 1e-7f);
}

TEST(SparseBuilder, TargetWithADifferentVertexCountNamesBothCounts) {
  const MorphMesh base = test::makeTriangleMesh();
  const std::vector<glm::vec3> shape(4);
  SparseBuildOptions options;
  options.source = "smile.obj";
  EXPECT_THAT([&] { sparseTargetFromShape("smile", base, shape, {}, options); },
              ::testing::ThrowsMessage<Error>(AllOf(HasSubstr("smile.obj"), HasSubstr("target 'smile'"),
                                                    HasSubstr("has 4 vertices"), HasSubstr("base mesh has 3"))));
}

TEST(SparseBuilder, DenseNormalsOfTheWrongCount) {
  const std::vector<glm::vec3> dp(3);
  const std::vector<glm::vec3> dn(2);
  EXPECT_THAT([&] { sparseTargetFromDeltas("t", 3, dp, dn); },
              ::testing::ThrowsMessage<Error>(HasSubstr("has 2 normals but the base mesh has 3 vertices")));
}

TEST(SparseBuilder, NanInDenseDeltas) {
  std::vector<glm::vec3> dp(3);
  dp[2].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT([&] { sparseTargetFromDeltas("jaw", 3, dp, {}); },
              ::testing::ThrowsMessage<Error>(AllOf(HasSubstr("'jaw'"), HasSubstr("vertex 2"))));
}

}  // namespace
}  // namespace sparsemorph
