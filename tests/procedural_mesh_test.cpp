#include <gtest/gtest.h>
#include <sparsemorph/morph/morph_mesh.h>
#include <sparsemorph/tools/procedural_mesh.h>

namespace sparsemorph {
namespace {

TEST(ProceduralMesh, HasTheRequestedShapeAndIsValid) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 1234, .targets = 7, .density = 0.1, .seed = 3});
  EXPECT_EQ(mesh.vertexCount(), 1234u);
  EXPECT_EQ(mesh.targetCount(), 7u);
  for (const auto& t : mesh.targets) EXPECT_EQ(t.deltas.size(), 123u);
  EXPECT_FALSE(mesh.indices.empty());
  EXPECT_NO_THROW(validate(mesh));
}

TEST(ProceduralMesh, SameParamsSameMeshDifferentSeedDifferentMesh) {
  const ProceduralParams p{.vertices = 500, .targets = 3, .density = 0.2, .seed = 9};
  const MorphMesh a = makeProceduralMesh(p);
  const MorphMesh b = makeProceduralMesh(p);
  ProceduralParams q = p;
  q.seed = 10;
  const MorphMesh c = makeProceduralMesh(q);
  ASSERT_EQ(a.targets[0].deltas.size(), b.targets[0].deltas.size());
  for (std::size_t i = 0; i < a.targets[0].deltas.size(); ++i) {
    EXPECT_EQ(a.targets[0].deltas[i].vertex, b.targets[0].deltas[i].vertex);
    EXPECT_EQ(a.targets[0].deltas[i].position, b.targets[0].deltas[i].position);
  }
  EXPECT_NE(a.targets[0].deltas[0].vertex == c.targets[0].deltas[0].vertex &&
                a.targets[0].deltas[0].position == c.targets[0].deltas[0].position,
            true);
}

TEST(ProceduralMesh, RandomWeightsActivateExactlyK) {
  const auto w = makeRandomWeights(100, 17, 4);
  int nonzero = 0;
  for (float x : w) {
    nonzero += x != 0.0f;
    EXPECT_LE(x, 1.5f);
    EXPECT_GE(x, -0.5f);
  }
  EXPECT_EQ(nonzero, 17);
}

}  // namespace
}  // namespace sparsemorph
