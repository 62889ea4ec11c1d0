// The bundled asset under assets/head: the generator reproduces it byte for byte, and it holds
// what the project promises (a 20-30k vertex textured head with the 52 ARKit targets, lids that
// close and lips that part, a looping weights animation, the same rig as an OBJ set).
#include <array>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <sparsemorph/assets/load_asset.h>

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
  EXPECT_GE(compared, 54u);  // head.glb, head.obj, 52 targets
}

// Apple ARKit's 52 face blend shapes, in the order of its documentation
// (ARFaceAnchor.BlendShapeLocation).
const char* const kArkitNames[] = {
    "eyeBlinkLeft", "eyeLookDownLeft", "eyeLookInLeft", "eyeLookOutLeft", "eyeLookUpLeft", "eyeSquintLeft",
    "eyeWideLeft", "eyeBlinkRight", "eyeLookDownRight", "eyeLookInRight", "eyeLookOutRight", "eyeLookUpRight",
    "eyeSquintRight", "eyeWideRight", "jawForward", "jawLeft", "jawRight", "jawOpen", "mouthClose", "mouthFunnel",
    "mouthPucker", "mouthLeft", "mouthRight", "mouthSmileLeft", "mouthSmileRight", "mouthFrownLeft",
    "mouthFrownRight", "mouthDimpleLeft", "mouthDimpleRight", "mouthStretchLeft", "mouthStretchRight",
    "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper", "mouthPressLeft", "mouthPressRight",
    "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft", "mouthUpperUpRight", "browDownLeft",
    "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight", "cheekPuff", "cheekSquintLeft",
    "cheekSquintRight", "noseSneerLeft", "noseSneerRight", "tongueOut"};

const MorphTarget& target(const MorphMesh& g, const std::string& name) {
  for (const auto& t : g.targets) if (t.name == name) return t;
  throw std::runtime_error("no target " + name);
}

double density(const MorphMesh& g, const std::string& name) {
  return static_cast<double>(target(g, name).deltas.size()) / g.vertexCount();
}

std::vector<glm::vec3> posed(const MorphMesh& g, const std::string& name) {
  std::vector<glm::vec3> p = g.positions;
  for (const auto& d : target(g, name).deltas) p[d.vertex] += d.position;
  return p;
}

// Vertices the target brings onto another vertex (within 0.05 mm) that was over 1 mm away at
// rest: closed lids put the edges on one another.
std::size_t meetings(const MorphMesh& g, const std::string& name) {
  const std::vector<glm::vec3> p = posed(g, name);
  std::size_t count = 0;
  for (const auto& d : target(g, name).deltas) {
    for (std::uint32_t u = 0; u < g.vertexCount(); ++u) {
      if (u != d.vertex && glm::distance(p[u], p[d.vertex]) < 5e-5f && glm::distance(g.positions[u], g.positions[d.vertex]) > 1e-3f) {
        ++count;
        break;
      }
    }
  }
  return count;
}

// Vertices that share their position at rest and end over 3 mm apart: parted lips.
std::size_t partings(const MorphMesh& g, const std::string& name) {
  const std::vector<glm::vec3> p = posed(g, name);
  std::map<std::array<float, 3>, std::vector<std::uint32_t>> twins;
  for (std::uint32_t v = 0; v < g.vertexCount(); ++v) twins[{g.positions[v].x, g.positions[v].y, g.positions[v].z}].push_back(v);
  std::size_t count = 0;
  for (const auto& [position, vertices] : twins) {
    for (std::size_t i = 1; i < vertices.size(); ++i) count += glm::distance(p[vertices[0]], p[vertices[i]]) > 3e-3f;
  }
  return count;
}

TEST(BundledAsset, IsAHeadWithTheArkitTargetsATextureAndALoop) {
  const MorphAsset a = loadGltf(kAssets / "head" / "head.glb");
  ASSERT_EQ(a.meshes.size(), 1u);
  const AssetPrimitive& p = a.meshes[0].primitives.at(0);
  const MorphMesh& g = p.geometry;
  EXPECT_GE(g.vertexCount(), 20000u);
  EXPECT_LE(g.vertexCount(), 30000u);
  ASSERT_EQ(g.targetCount(), std::size(kArkitNames));
  for (std::size_t t = 0; t < g.targetCount(); ++t) EXPECT_EQ(a.meshes[0].targetNames[t], kArkitNames[t]);
  EXPECT_FALSE(p.normalsComputed);
  ASSERT_EQ(a.textures.size(), 1u);
  EXPECT_EQ(p.baseColorTexture, 0);
  EXPECT_EQ(a.textures[0].error, "");
  EXPECT_EQ(a.textures[0].width, 512u);
  for (std::size_t t = 0; t < g.targetCount(); ++t) {
    SCOPED_TRACE(g.targets[t].name);
    const double d = static_cast<double>(g.targets[t].deltas.size()) / g.vertexCount();
    EXPECT_GT(d, 0.004);
    EXPECT_LE(d, 0.35);
    bool normals = false;
    for (const auto& delta : g.targets[t].deltas) normals = normals || delta.normal != glm::vec3(0.0f);
    EXPECT_TRUE(normals) << "no normal deltas";
    EXPECT_FALSE(p.normalDeltasDerived[t]);  // stored in the file
  }
  // Densities like real ARKit rigs: blinks and brows a few percent, the jaw and the cheek puff
  // a fifth to a third of the head.
  for (const char* local : {"eyeBlinkLeft", "eyeBlinkRight", "browDownLeft", "browInnerUp", "browOuterUpRight"}) {
    EXPECT_GE(density(g, local), 0.01) << local;
    EXPECT_LE(density(g, local), 0.06) << local;
  }
  for (const char* wide : {"jawOpen", "cheekPuff"}) {
    EXPECT_GE(density(g, wide), 0.20) << wide;
    EXPECT_LE(density(g, wide), 0.35) << wide;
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

TEST(BundledAsset, LidsCloseAndLipsPartOverTheMouth) {
  const MorphAsset a = loadGltf(kAssets / "head" / "head.glb");
  const MorphMesh& g = a.meshes[0].primitives.at(0).geometry;
  // At rest the closed lips' upper and lower vertices coincide; the eyes are open.
  for (const char* blink : {"eyeBlinkLeft", "eyeBlinkRight"}) {
    EXPECT_GE(meetings(g, blink), 20u) << blink << ": the lid edges should meet";
  }
  EXPECT_EQ(meetings(g, "jawOpen"), 0u);
  EXPECT_GE(partings(g, "jawOpen"), 20u) << "the lips should part";
  EXPECT_GE(partings(g, "mouthFunnel"), 10u) << "the lips should part";
  EXPECT_EQ(partings(g, "eyeBlinkLeft"), 0u);
  // The open jaw drops the chin about 3 cm, the blink moves the lid about 1 cm: faces, not noise.
  auto largest = [&](const char* name) {
    float most = 0.0f;
    for (const auto& d : target(g, name).deltas) most = std::max(most, glm::length(d.position));
    return most;
  };
  EXPECT_GT(largest("jawOpen"), 0.025f);
  EXPECT_GT(largest("eyeBlinkLeft"), 0.006f);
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
