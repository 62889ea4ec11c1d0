// Skinning on the GPU: every method's draw of a skinned (and morphed) character equals the draw
// of the same pose baked on the host (the reference morph, then skinVertices) and drawn
// unskinned, with the same camera.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "gpu_test_support.h"
#include "sample_files.h"

namespace sparsemorph::test {
namespace {

// The asset with every skinned primitive replaced by its pose computed on the host: the
// reference morph with the mesh's weights, then the skin; no targets, no skin, world space.
MorphAsset bakedOnTheHost(const MorphAsset& asset, const std::vector<std::vector<float>>& weights,
                          const std::vector<glm::mat4>& worlds) {
  MorphAsset out = asset;
  for (AssetNode& node : out.nodes) {
    if (node.skin < 0) continue;
    const std::vector<glm::mat4> joints = skinMatrices(asset, static_cast<std::size_t>(node.skin), worlds);
    for (AssetPrimitive& p : out.meshes[node.mesh].primitives) {
      const ReferencePose posed = evaluateReference(p.geometry, weights[node.mesh]);
      std::vector<MorphVertex> v(p.geometry.vertexCount());
      for (std::size_t i = 0; i < v.size(); ++i) {
        for (int c = 0; c < 3; ++c) v[i].position[c] = posed.positions[i][c], v[i].normal[c] = posed.normals[i][c];
      }
      skinVertices(v, p.skin, joints);
      for (std::size_t i = 0; i < v.size(); ++i) {
        p.geometry.positions[i] = {v[i].position[0], v[i].position[1], v[i].position[2]};
        p.geometry.normals[i] = {v[i].normal[0], v[i].normal[1], v[i].normal[2]};
      }
      p.geometry.targets.clear();
      p.geometry.tangents.clear();
      p.skin = {};
    }
    node.skin = -1;
    node.world = glm::mat4(1.0f);
  }
  // A mesh drawn by a skinned node and by an unskinned one would be baked for both: none of the
  // samples does that.
  for (auto& mesh : out.meshes) {
    if (!mesh.primitives.empty() && mesh.primitives[0].geometry.targets.empty()) {
      mesh.targetNames.clear();
      mesh.defaultWeights.clear();
    }
  }
  for (AssetNode& node : out.nodes) {
    if (out.meshes[node.mesh].targetNames.empty()) node.weights.clear();
  }
  out.animations.clear();
  out.sceneNodes.clear();  // the baked nodes keep their (identity) world
  return out;
}

// `skinnedByMorph`, when given: how many items the morph skinned in its own pass.
Image draw(Context& context, const MorphAsset& asset, const std::string& method, const std::vector<std::vector<float>>& w,
           const std::vector<glm::mat4>& worlds, const Bounds& framing, bool fused = true,
           std::size_t* skinnedByMorph = nullptr) {
  SceneOptions options{.method = method};
  for (const char* m : {"sparse", "sparse-vertex"}) options.methodOptions.settings[m]["path"] = fused ? "fused" : "finalized";
  PosedScene scene(context.device(), asset, options);
  scene.setWeights(w);
  if (!worlds.empty()) scene.setNodeWorlds(worlds);
  OffscreenRenderer renderer(context.device(), RenderSettings{.width = 192, .height = 192});
  if (skinnedByMorph) {
    *skinnedByMorph = 0;
    for (const DrawItem& item : scene.drawItems()) *skinnedByMorph += item.morph->vertexInputs().skinned;
  }
  return renderer.render(scene.drawItems(), framing);
}

// The share of pixels whose largest channel differs by more than 2/255.
double differing(const Image& a, const Image& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.rgba.size(); i += 4) {
    float d = 0.0f;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::fabs(a.rgba[i + c] - b.rgba[i + c]));
    n += d > 2.0f / 255.0f;
  }
  return static_cast<double>(n) / (a.rgba.size() / 4);
}

struct Character {
  const char* file;
  const char* animation;  // nullptr: the static pose
  float time;
  std::vector<std::pair<std::string, float>> weights;
};

TEST_F(GpuTest, EveryMethodSkinsAfterTheMorphAsTheHostDoes) {
  REQUIRE_SAMPLES();
  const Character characters[] = {
      {"Godette_VRM/Godette_vrm_v4.vrm", nullptr, 0.0f, {{"blink_left", 1.0f}, {"ah", 0.8f}, {"look_up", 0.5f}}},
      {"CesiumMan/glTF-Binary/CesiumMan.glb", "", 1.3f, {}},
      {"Fox/glTF-Binary/Fox.glb", "Run", 0.35f, {}},
  };
  for (const Character& c : characters) {
    SCOPED_TRACE(c.file);
    const MorphAsset asset = loadGltf(kSamples / c.file);
    PoseRequest request;
    request.namedWeights = c.weights;
    if (c.animation) request.time = c.time, request.animation = c.animation;
    const auto weights = resolveMeshWeights(asset, request);
    const auto worlds = resolveNodeWorlds(asset, request);
    const MorphAsset baked = bakedOnTheHost(asset, weights, worlds);
    const auto bakedWeights = resolveMeshWeights(baked, {});
    PosedScene framingScene(context().device(), baked, {.method = "none"});
    const Bounds framing = framingScene.bounds(bakedWeights);
    const Image expected = draw(context(), baked, "none", bakedWeights, {}, framing);
    const Image bindPose = draw(context(), asset, "none", weights, poseNodes(asset), framing);
    for (const char* method : {"sparse", "sparse-vertex", "dense-compute", "dense-attribute", "cpu"}) {
      SCOPED_TRACE(method);
      const Image actual = draw(context(), asset, method, weights, worlds, framing);
      EXPECT_LT(differing(actual, expected), 0.003);
      if (c.animation) EXPECT_GT(differing(bindPose, expected), 0.01) << "the pose should move the character";
    }
    // The finalized sparse path skins in its finalize pass where the morph is active (Godette's
    // face), and in the vertex stage where the weights leave it idle (no targets: CesiumMan, Fox).
    std::size_t byMorph = 0;
    const Image finalized = draw(context(), asset, "sparse", weights, worlds, framing, false, &byMorph);
    EXPECT_LT(differing(finalized, expected), 0.003);
    if (c.weights.empty()) EXPECT_EQ(byMorph, 0u);
    else EXPECT_GT(byMorph, 0u);
  }
}

}  // namespace
}  // namespace sparsemorph::test
