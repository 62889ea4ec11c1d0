// The bundled asset under assets/head: the generator reproduces it byte for byte, and it holds
// what the project promises (a 20-30k vertex head, >= 24 named localized targets with normal
// deltas, a looping weights animation, the same rig as an OBJ set).
#include <array>
#include <cstdlib>
#include <map>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <sparsemorph/assets/morph_asset.h>

#include "temp_dir.h"

namespace sparsemorph {
namespace {

const std::filesystem::path kAssets = SPARSEMORPH_ASSETS_DIR;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(BundledAsset, GeneratorReproducesTheCommittedFiles) {
  test::TempDir dir;
  const std::string cmd = std::string("'") + SPARSEMORPH_HEAD_GENERATOR + "' '" + dir.path().string() + "' > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::size_t compared = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir.path())) {
    if (!entry.is_regular_file()) continue;
    const auto relative = std::filesystem::relative(entry.path(), dir.path());
    const auto committed = kAssets / "head" / relative;
    ASSERT_TRUE(std::filesystem::exists(committed)) << committed << " is missing: run the update_assets target";
    EXPECT_TRUE(slurp(entry.path()) == slurp(committed))
        << committed << " differs from what the generator makes: run `cmake --build build --target update_assets`";
    ++compared;
  }
  std::size_t committedFiles = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(kAssets / "head")) {
    committedFiles += entry.is_regular_file();
  }
  EXPECT_EQ(compared, committedFiles) << "assets/head holds files the generator does not make";
  EXPECT_GE(compared, 26u);
}

TEST(BundledAsset, IsAHeadWithNamedLocalizedTargetsAndALoop) {
  const MorphAsset a = loadGltf(kAssets / "head" / "head.glb");
  ASSERT_EQ(a.meshes.size(), 1u);
  const AssetPrimitive& p = a.meshes[0].primitives.at(0);
  const MorphMesh& g = p.geometry;
  EXPECT_GE(g.vertexCount(), 20000u);
  EXPECT_LE(g.vertexCount(), 30000u);
  ASSERT_GE(g.targetCount(), 24u);
  EXPECT_EQ(a.meshes[0].targetNames[0], "blink_L");
  EXPECT_FALSE(p.normalsComputed);
  for (std::size_t t = 0; t < g.targetCount(); ++t) {
    SCOPED_TRACE(g.targets[t].name);
    const double density = static_cast<double>(g.targets[t].deltas.size()) / g.vertexCount();
    EXPECT_GT(density, 0.005);
    EXPECT_LE(density, 0.10);  // localized
    bool normals = false;
    for (const auto& d : g.targets[t].deltas) normals = normals || d.normal != glm::vec3(0.0f);
    EXPECT_TRUE(normals) << "no normal deltas";
    EXPECT_FALSE(p.normalDeltasDerived[t]);  // stored in the file
  }
  ASSERT_EQ(a.animations.size(), 1u);
  const WeightAnimation& loop = a.animations[0];
  EXPECT_EQ(loop.name, "loop");
  const WeightTrack& track = loop.tracks.at(0);
  EXPECT_EQ(sampleWeights(track, loop.start), sampleWeights(track, loop.end));  // it loops
  int animated = 0;
  for (std::size_t t = 0; t < track.targetCount; ++t) {
    bool moves = false;
    for (float time = loop.start; time < loop.end; time += 0.125f) moves = moves || sampleWeights(track, time)[t] != 0.0f;
    animated += moves;
  }
  EXPECT_GE(animated, 5);
}

TEST(BundledAsset, TheObjSetIsTheSameRig) {
  const MorphAsset glb = loadGltf(kAssets / "head" / "head.glb");
  const MorphAsset obj = loadObjTargetSet(kAssets / "head" / "head.obj", kAssets / "head" / "targets");
  const MorphMesh& a = glb.meshes[0].primitives[0].geometry;
  const MorphMesh& b = obj.meshes[0].primitives[0].geometry;
  ASSERT_EQ(b.vertexCount(), a.vertexCount());
  ASSERT_EQ(b.targetCount(), a.targetCount());
  // The loaders number vertices differently (OBJ: by first use in faces): match them by
  // position and uv, which identify a render vertex of this mesh.
  std::map<std::array<float, 5>, std::uint32_t> glbVertex;
  for (std::uint32_t v = 0; v < a.vertexCount(); ++v) {
    glbVertex[{a.positions[v].x, a.positions[v].y, a.positions[v].z, a.uvs[v].x, a.uvs[v].y}] = v;
  }
  std::vector<std::uint32_t> toGlb(b.vertexCount());
  for (std::uint32_t v = 0; v < b.vertexCount(); ++v) {
    const auto it = glbVertex.find({b.positions[v].x, b.positions[v].y, b.positions[v].z, b.uvs[v].x, b.uvs[v].y});
    ASSERT_NE(it, glbVertex.end()) << "OBJ vertex " << v << " has no twin in the .glb";
    toGlb[v] = it->second;
  }
  // Same target set (the directory lists them by name), each moving the same vertices alike.
  for (std::size_t t = 0; t < a.targetCount(); ++t) {
    const MorphTarget* match = nullptr;
    for (const auto& candidate : b.targets) if (candidate.name == a.targets[t].name) match = &candidate;
    ASSERT_NE(match, nullptr) << a.targets[t].name;
    std::vector<glm::vec3> dp(a.vertexCount(), glm::vec3(0.0f));
    for (const auto& d : a.targets[t].deltas) dp[d.vertex] = d.position;
    std::size_t moved = 0;
    for (const auto& d : match->deltas) {
      if (d.position == glm::vec3(0.0f)) continue;
      ++moved;
      // %.9g in the OBJ files round-trips every float: the two forms are the same rig exactly.
      ASSERT_EQ(d.position, dp[toGlb[d.vertex]]) << a.targets[t].name << " vertex " << d.vertex;
    }
    std::size_t movedGlb = 0;
    for (const auto& d : a.targets[t].deltas) movedGlb += d.position != glm::vec3(0.0f);
    EXPECT_EQ(moved, movedGlb) << a.targets[t].name;
  }
}

}  // namespace
}  // namespace sparsemorph
