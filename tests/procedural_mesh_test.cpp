#include <algorithm>

#include <gtest/gtest.h>
#include <sparsemorph/error.h>
#include <sparsemorph/morph/morph_mesh.h>
#include <sparsemorph/morph/procedural_mesh.h>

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

// The scan preset's shape: every target's density drawn from [density, densityMax].
TEST(ProceduralMesh, ADensityRangeGivesEachTargetItsOwnDensity) {
  const MorphMesh m = makeProceduralMesh({.vertices = 5000, .targets = 40, .density = 0.2, .densityMax = 0.6, .seed = 3});
  validate(m);
  std::size_t smallest = m.vertexCount(), largest = 0;
  for (const MorphTarget& t : m.targets) {
    EXPECT_GE(t.deltas.size(), 1000u);  // 0.2 x 5000
    EXPECT_LE(t.deltas.size(), 3000u);
    smallest = std::min(smallest, t.deltas.size());
    largest = std::max(largest, t.deltas.size());
  }
  EXPECT_GT(largest - smallest, 1000u) << "40 draws from [1000, 3000] spread out";
  const MorphMesh fixed = makeProceduralMesh({.vertices = 5000, .targets = 40, .density = 0.2, .seed = 3});
  for (const MorphTarget& t : fixed.targets) EXPECT_EQ(t.deltas.size(), 1000u);
  EXPECT_THROW(makeProceduralMesh({.vertices = 100, .targets = 2, .density = 0.5, .densityMax = 0.3}), Error);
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
