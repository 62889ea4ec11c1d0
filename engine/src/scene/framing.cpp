#include "sparsemorph/scene/framing.h"

#include <algorithm>
#include <cmath>

#include <glm/trigonometric.hpp>

#include "sparsemorph/scene/skinning.h"
#include "sparsemorph/error.h"
#include "util/text_format.h"

namespace sparsemorph {

namespace {

// Poses of an animation the rest framing samples: its keys are rarely further apart than a
// thirty-second of a clip, and the bounds are conservative between samples anyway.
constexpr int kAnimationSamples = 32;

bool named(const MorphAsset& asset, const AssetNode& node, const std::string& name) {
  return (node.node < asset.sceneNodes.size() && asset.sceneNodes[node.node].name == name) ||
         asset.meshes.at(node.mesh).name == name;
}

// Every node and mesh name, each once, for the error that lists them.
std::vector<std::string> nodeAndMeshNames(const MorphAsset& asset) {
  std::vector<std::string> names;
  const auto add = [&](const std::string& n) {
    if (!n.empty() && std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  };
  for (const SceneNode& n : asset.sceneNodes) add(n.name);
  for (const AssetMesh& m : asset.meshes) add(m.name);
  return names;
}

}  // namespace

std::optional<FrameMode> frameModeNamed(const std::string& name) {
  if (name == "rest") return FrameMode::Rest;
  if (name == "pose") return FrameMode::Pose;
  return std::nullopt;
}

Bounds assetBounds(const MorphAsset& asset, const std::vector<std::vector<float>>& meshWeights,
                   std::span<const glm::mat4> nodeWorlds, const std::string& only) {
  std::vector<glm::mat4> staticWorlds;
  if (nodeWorlds.empty() && !asset.sceneNodes.empty()) nodeWorlds = staticWorlds = poseNodes(asset);
  Bounds b;
  bool any = false;
  for (const AssetNode& node : drawnNodes(asset)) {
    if (!only.empty() && !named(asset, node, only)) continue;
    any = true;
    const std::vector<float>& weights = meshWeights.at(node.mesh);
    const glm::mat4 world = node.node < nodeWorlds.size() ? nodeWorlds[node.node] : node.world;
    std::vector<glm::mat4> joints;
    for (const AssetPrimitive& prim : asset.meshes.at(node.mesh).primitives) {
      if (node.skin >= 0 && !prim.skin.empty()) {
        if (joints.empty()) joints = skinMatrices(asset, static_cast<std::size_t>(node.skin), nodeWorlds);
        b.add(skinnedBounds(prim.geometry, prim.skin, weights, joints));
      } else {
        b.add(conservativeBounds(prim.geometry, weights).transformed(world));
      }
    }
  }
  if (!only.empty() && !any) {
    const std::vector<std::string> names = nodeAndMeshNames(asset);
    throw RequestError(asset.source + ": no drawn node or mesh named '" + only + "'" + util::didYouMean(only, names) +
                       " (" + util::listNames(names, "names") + ")");
  }
  return b;
}

Bounds framingBounds(const MorphAsset& asset, const PoseRequest& request, const Framing& framing) {
  // A joint or empty node named lookAt: aimed at, the whole asset framed around it.
  std::string only = framing.lookAt;
  std::optional<glm::vec3> aim = framing.point;
  if (!only.empty()) {
    const auto drawn = drawnNodes(asset);
    const bool draws = std::any_of(drawn.begin(), drawn.end(), [&](const AssetNode& n) { return named(asset, n, only); });
    const auto node = std::find_if(asset.sceneNodes.begin(), asset.sceneNodes.end(),
                                   [&](const SceneNode& n) { return n.name == only; });
    if (!draws && node != asset.sceneNodes.end() && !aim) {
      const std::vector<glm::mat4> worlds = resolveNodeWorlds(asset, framing.mode == FrameMode::Pose ? request : PoseRequest{});
      aim = glm::vec3(worlds.at(static_cast<std::size_t>(node - asset.sceneNodes.begin()))[3]);
      only.clear();
    }
  }
  Bounds b;
  if (framing.mode == FrameMode::Pose) {
    b = assetBounds(asset, resolveMeshWeights(asset, request), resolveNodeWorlds(asset, request), only);
  } else if (!request.time) {
    const PoseRequest rest;
    b = assetBounds(asset, resolveMeshWeights(asset, rest), resolveNodeWorlds(asset, rest), only);
  } else {
    const WeightAnimation& clip = asset.animations.at(chosenAnimation(asset, request));
    for (int i = 0; i <= kAnimationSamples; ++i) {
      PoseRequest at;
      at.animation = request.animation;
      at.time = clip.start + (clip.end - clip.start) * float(i) / float(kAnimationSamples);
      b.add(assetBounds(asset, resolveMeshWeights(asset, at), resolveNodeWorlds(asset, at), only));
    }
  }
  if (aim && !b.empty()) {
    const glm::vec3 half = 0.5f * (b.max - b.min);
    b.min = *aim - half;
    b.max = *aim + half;
  } else if (aim) {
    b.min = *aim - glm::vec3(0.5f);
    b.max = *aim + glm::vec3(0.5f);
  }
  return b;
}

Camera facingFront(const MorphAsset& asset, Camera camera) {
  if (asset.front.x != 0.0f || asset.front.z != 0.0f) {
    camera.yawDegrees += glm::degrees(std::atan2(asset.front.x, asset.front.z));
  }
  return camera;
}

}  // namespace sparsemorph
