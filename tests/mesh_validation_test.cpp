// validate() and checkMeshCounts(): one test per kind of bad input, each checking the message.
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

std::string errorOf(const MorphMesh& mesh) {
  try {
    validate(mesh);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MeshValidation, AcceptsAValidMesh) { EXPECT_NO_THROW(validate(test::makeTriangleMesh())); }

TEST(MeshValidation, NoVertices) {
  MorphMesh mesh;
  mesh.name = "empty.obj";
  EXPECT_THAT(errorOf(mesh), AllOf(HasSubstr("empty.obj"), HasSubstr("no vertices")));
}

TEST(MeshValidation, NormalCountDiffersFromPositions) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.normals.pop_back();
  EXPECT_THAT(errorOf(mesh), AllOf(HasSubstr("triangle.test"), HasSubstr("3 positions but 2 normals")));
}

TEST(MeshValidation, UvCountDiffersFromPositions) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.uvs = {{0, 0}};
  EXPECT_THAT(errorOf(mesh), HasSubstr("3 positions but 1 uvs"));
}

TEST(MeshValidation, NanInBasePosition) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.positions[1].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT(errorOf(mesh), AllOf(HasSubstr("position of vertex 1"), HasSubstr("component 1 = nan")));
}

TEST(MeshValidation, InfInBaseNormal) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.normals[2].z = std::numeric_limits<float>::infinity();
  EXPECT_THAT(errorOf(mesh), AllOf(HasSubstr("normal of vertex 2"), HasSubstr("inf")));
}

TEST(MeshValidation, IndexOutOfRange) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.indices = {0, 1, 3};
  EXPECT_THAT(errorOf(mesh), AllOf(HasSubstr("index 2 is 3"), HasSubstr("3 vertices")));
}

TEST(MeshValidation, IndicesNotWholeTriangles) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.indices = {0, 1};
  EXPECT_THAT(errorOf(mesh), HasSubstr("not a whole number of triangles"));
}

TEST(MeshValidation, DeltaVertexOutOfRange) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.targets[1].deltas[0].vertex = 3;
  EXPECT_THAT(errorOf(mesh),
              AllOf(HasSubstr("target 1 'push'"), HasSubstr("vertex index 3"), HasSubstr("base mesh has 3 vertices")));
}

TEST(MeshValidation, DuplicatedVertexInTarget) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.targets[0].deltas[1].vertex = 0;
  EXPECT_THAT(errorOf(mesh), AllOf(HasSubstr("target 0 'lift'"), HasSubstr("vertex 0 appears twice")));
}

TEST(MeshValidation, UnsortedTarget) {
  MorphMesh mesh = test::makeTriangleMesh();
  std::swap(mesh.targets[0].deltas[0], mesh.targets[0].deltas[1]);
  EXPECT_THAT(errorOf(mesh), AllOf(HasSubstr("not sorted"), HasSubstr("vertex 0 after vertex 2")));
}

TEST(MeshValidation, MoreDeltasThanVertices) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.targets[1].deltas.resize(4);
  EXPECT_THAT(errorOf(mesh), AllOf(HasSubstr("'push'"), HasSubstr("4 deltas"), HasSubstr("only 3 vertices")));
}

TEST(MeshValidation, NanInPositionDelta) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.targets[0].deltas[1].position.x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT(errorOf(mesh),
              AllOf(HasSubstr("'lift'"), HasSubstr("delta 1 (vertex 2)"), HasSubstr("position component 0")));
}

TEST(MeshValidation, InfInNormalDelta) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.targets[1].deltas[0].normal.y = -std::numeric_limits<float>::infinity();
  EXPECT_THAT(errorOf(mesh), AllOf(HasSubstr("'push'"), HasSubstr("normal component 1 = -inf")));
}

TEST(MeshValidation, AbsurdlyLargeDelta) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.targets[0].deltas[0].position.z = 1e30f;
  EXPECT_THAT(errorOf(mesh), HasSubstr("|value| > 1e+15"));
}

TEST(MeshValidation, TooManyTargets) {
  MorphMesh mesh = test::makeTriangleMesh();
  mesh.targets.resize(MeshLimits::maxTargets + 1);
  EXPECT_THAT(errorOf(mesh), AllOf(HasSubstr("262145 targets"), HasSubstr("limit of 262144")));
}

TEST(MeshCounts, VertexCountPastTheLimit) {
  EXPECT_THAT([] { checkMeshCounts("huge.glb", 1ull << 32, 1, 1); },
              ::testing::ThrowsMessage<Error>(
                  AllOf(HasSubstr("huge.glb"), HasSubstr("4294967296 vertices"), HasSubstr("limit of 16777216"))));
}

TEST(MeshCounts, DeltaCountThatWouldOverflow32BitSizes) {
  EXPECT_THAT([] { checkMeshCounts("huge.glb", 1000, 10, (1ull << 28) + 1); },
              ::testing::ThrowsMessage<Error>(AllOf(HasSubstr("268435457 deltas"), HasSubstr("32 bits"))));
}

TEST(MeshCounts, TargetCountPastTheLimit) {
  EXPECT_THAT([] { checkMeshCounts("many.glb", 1000, 1ull << 40, 0); },
              ::testing::ThrowsMessage<Error>(HasSubstr("1099511627776 targets")));
}

TEST(MeshCounts, AcceptsCountsAtTheLimits) {
  EXPECT_NO_THROW(checkMeshCounts("ok", MeshLimits::maxVertices, MeshLimits::maxTargets, MeshLimits::maxTotalDeltas));
}

}  // namespace
}  // namespace sparsemorph
