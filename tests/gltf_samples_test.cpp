// The third-party samples in ../shared/gltf-samples load and give the facts its README lists.
// Skipped, saying so, where that folder is absent.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <sparsemorph/assets/load_asset.h>

#include "sample_files.h"

namespace sparsemorph {
namespace {

std::filesystem::path sample(const char* relative) { return test::kSamples / relative; }

std::size_t movedVertices(const MorphTarget& t) {
  std::size_t n = 0;
  for (const auto& d : t.deltas) n += d.position != glm::vec3(0.0f);
  return n;
}

TEST(GltfSamples, SimpleMorph) {
  REQUIRE_SAMPLES();
  const MorphAsset a = loadGltf(sample("SimpleMorph/glTF/SimpleMorph.gltf"));
  ASSERT_EQ(a.meshes.size(), 1u);
  const AssetPrimitive& p = a.meshes[0].primitives.at(0);
  EXPECT_EQ(p.geometry.vertexCount(), 3u);
  EXPECT_EQ(p.geometry.targetCount(), 2u);
  EXPECT_EQ(a.meshes[0].defaultWeights, (std::vector<float>{0.5f, 0.5f}));
  EXPECT_EQ(a.meshes[0].targetNames, (std::vector<std::string>{"target_0", "target_1"}));  // the file names none
  ASSERT_EQ(a.nodes.size(), 1u);
  EXPECT_EQ(a.nodes[0].weights, (std::vector<float>{0.5f, 0.5f}));
  EXPECT_TRUE(p.normalsComputed);  // SimpleMorph has positions only
  ASSERT_EQ(a.animations.size(), 1u);
}

TEST(GltfSamples, SparseAccessorWithoutBufferView) {
  REQUIRE_SAMPLES();
  const MorphAsset a = loadGltf(sample("SparseMorphCube_tinygltf280/singleBlendshapeCube_sparse.glb"));
  const MorphMesh& g = a.meshes.at(0).primitives.at(0).geometry;
  EXPECT_EQ(g.vertexCount(), 24u);
  ASSERT_EQ(g.targetCount(), 1u);
  EXPECT_EQ(movedVertices(g.targets[0]), 12u);
}

TEST(GltfSamples, TwoPrimitivesShareOneWeightsArray) {
  REQUIRE_SAMPLES();
  const MorphAsset a = loadGltf(sample("MorphPrimitivesTest/glTF/MorphPrimitivesTest.gltf"));
  ASSERT_EQ(a.meshes.size(), 1u);
  const AssetMesh& m = a.meshes[0];
  ASSERT_EQ(m.primitives.size(), 2u);
  EXPECT_EQ(m.primitives[0].geometry.vertexCount(), 21u);
  EXPECT_EQ(m.primitives[1].geometry.vertexCount(), 9u);
  EXPECT_EQ(m.primitives[0].geometry.targetCount(), 1u);
  EXPECT_EQ(m.primitives[1].geometry.targetCount(), 1u);
  EXPECT_EQ(m.defaultWeights, (std::vector<float>{0.5f}));
  // Both materials use the base-colour texture uv_texture.jpg, decoded to RGBA8.
  ASSERT_EQ(a.textures.size(), 1u);
  EXPECT_TRUE(a.textures[0].error.empty()) << a.textures[0].error;
  EXPECT_GT(a.textures[0].width, 0u);
  EXPECT_EQ(a.textures[0].rgba.size(), std::size_t(a.textures[0].width) * a.textures[0].height * 4);
  EXPECT_EQ(m.primitives[0].baseColorTexture, 0);
  EXPECT_EQ(m.primitives[0].baseColor, glm::vec4(1, 0, 0, 1));
  EXPECT_EQ(m.primitives[1].baseColor, glm::vec4(0, 1, 0, 1));
}

TEST(GltfSamples, AnimatedMorphCube) {
  REQUIRE_SAMPLES();
  const MorphAsset a = loadGltf(sample("AnimatedMorphCube/glTF/AnimatedMorphCube.gltf"));
  const AssetPrimitive& p = a.meshes.at(0).primitives.at(0);
  EXPECT_EQ(p.geometry.vertexCount(), 24u);
  ASSERT_EQ(p.geometry.targetCount(), 2u);
  EXPECT_EQ(movedVertices(p.geometry.targets[0]), 12u);
  EXPECT_EQ(movedVertices(p.geometry.targets[1]), 6u);
  EXPECT_FALSE(p.normalsComputed);
  EXPECT_EQ(p.normalDeltasDerived, (std::vector<std::uint8_t>{0, 0}));  // the file has NORMAL deltas
  EXPECT_EQ(p.geometry.tangents.size(), 24u);
  // The file has TANGENT target accessors, but every value in them is (-)0.
  for (const auto& t : p.geometry.targets) {
    for (const auto& d : t.deltas) EXPECT_EQ(d.tangent, glm::vec3(0.0f));
  }
  ASSERT_EQ(a.animations.size(), 1u);
  const WeightTrack& track = a.animations[0].tracks.at(0);
  EXPECT_EQ(track.interpolation, Interpolation::Linear);
  // At keyframes the sampler returns the stored values; between them a straight line.
  const std::size_t k = track.times.size() / 2;
  const auto atKey = sampleWeights(track, track.times[k]);
  EXPECT_FLOAT_EQ(atKey[0], track.values[k * 2]);
  const float mid = 0.5f * (track.times[k] + track.times[k + 1]);
  EXPECT_NEAR(sampleWeights(track, mid)[1], 0.5f * (track.values[k * 2 + 1] + track.values[(k + 1) * 2 + 1]), 1e-6f);
  // Clamped outside the range.
  EXPECT_EQ(sampleWeights(track, track.times.front() - 10.0f), sampleWeights(track, track.times.front()));
  EXPECT_EQ(sampleWeights(track, track.times.back() + 10.0f), sampleWeights(track, track.times.back()));
}

TEST(GltfSamples, BlenderCubeHasTangentDeltas) {
  REQUIRE_SAMPLES();
  const MorphAsset a = loadGltf(sample("BlenderIO_01_morphed_cube/01_morphed_cube.gltf"));
  const MorphMesh& g = a.meshes.at(0).primitives.at(0).geometry;
  EXPECT_EQ(g.tangents.size(), g.vertexCount());
  ASSERT_EQ(g.targetCount(), 2u);
  for (const auto& t : g.targets) {
    std::size_t moved = 0;
    for (const auto& d : t.deltas) moved += d.tangent != glm::vec3(0.0f);
    EXPECT_GT(moved, 0u) << t.name;
  }
}

TEST(GltfSamples, AnimatedMorphSphere) {
  REQUIRE_SAMPLES();
  const MorphAsset a = loadGltf(sample("AnimatedMorphSphere/glTF/AnimatedMorphSphere.gltf"));
  EXPECT_EQ(a.meshes.at(0).primitives.at(0).geometry.vertexCount(), 1876u);
  EXPECT_EQ(a.meshes[0].primitives[0].geometry.targetCount(), 2u);
}

TEST(GltfSamples, BlenderCubicSplineWeights) {
  REQUIRE_SAMPLES();
  for (const char* file : {"BlenderIO_01_cs_morph/01_cs_morph.gltf", "BlenderIO_01_morphed_cube/01_morphed_cube.gltf"}) {
    SCOPED_TRACE(file);
    const MorphAsset a = loadGltf(sample(file));
    ASSERT_FALSE(a.animations.empty());
    const WeightTrack* cubic = nullptr;
    for (const auto& anim : a.animations) {
      for (const auto& t : anim.tracks) if (t.interpolation == Interpolation::CubicSpline) cubic = &t;
    }
    ASSERT_NE(cubic, nullptr) << "no CUBICSPLINE weights track";
    const std::size_t n = cubic->targetCount;
    ASSERT_EQ(cubic->values.size(), cubic->times.size() * 3 * n);
    // At a keyframe the spline passes through the value (the middle of in-tangent, value, out-tangent).
    for (std::size_t k = 0; k < cubic->times.size(); ++k) {
      const auto w = sampleWeights(*cubic, cubic->times[k]);
      for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(w[i], cubic->values[(3 * k + 1) * n + i], 1e-5f);
    }
  }
}

}  // namespace
}  // namespace sparsemorph
