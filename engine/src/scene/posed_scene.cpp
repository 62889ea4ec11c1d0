#include "sparsemorph/scene/posed_scene.h"

#include <algorithm>
#include <cmath>

#include "sparsemorph/error.h"
#include "vulkan/gpu_buffer.h"

namespace sparsemorph {

std::size_t chosenAnimation(const MorphAsset& asset, const PoseRequest& request) {
  if (!request.time) return kNoAnimation;
  if (asset.animations.empty()) throw Error(asset.source + ": an animation time was given but the asset has no animation");
  if (!std::isfinite(*request.time)) throw Error(asset.source + ": the time must be finite");
  if (request.animation.empty()) return 0;
  std::string names;
  for (std::size_t a = 0; a < asset.animations.size(); ++a) {
    if (asset.animations[a].name == request.animation) return a;
    names += (names.empty() ? "" : ", ") + asset.animations[a].name;
  }
  throw Error(asset.source + ": no animation named '" + request.animation + "'; animations: " + names);
}

std::vector<glm::mat4> resolveNodeWorlds(const MorphAsset& asset, const PoseRequest& request) {
  const std::size_t animation = chosenAnimation(asset, request);
  return poseNodes(asset, animation, request.time.value_or(0.0f));
}

std::vector<std::vector<float>> resolveMeshWeights(const MorphAsset& asset, const PoseRequest& request) {
  std::vector<std::vector<float>> weights(asset.meshes.size());
  std::vector<int> nodeOf(asset.meshes.size(), -1);
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) weights[m] = asset.meshes[m].defaultWeights;
  for (std::size_t n = asset.nodes.size(); n-- > 0;) nodeOf[asset.nodes[n].mesh] = static_cast<int>(n);
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    if (nodeOf[m] >= 0) weights[m] = asset.nodes[static_cast<std::size_t>(nodeOf[m])].weights;
  }
  if (request.time) {
    const std::size_t chosen = chosenAnimation(asset, request);
    const auto perNode = sampleAnimation(asset, chosen, *request.time);
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      if (nodeOf[m] >= 0) weights[m] = perNode[static_cast<std::size_t>(nodeOf[m])];
    }
  }
  for (const auto& [name, value] : request.namedWeights) {
    if (!std::isfinite(value)) throw Error(asset.source + ": weight for '" + name + "' is not finite");
    bool found = false;
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      const auto& names = asset.meshes[m].targetNames;
      for (std::size_t t = 0; t < names.size(); ++t) {
        if (names[t] == name) {
          weights[m][t] = value;
          found = true;
        }
      }
    }
    if (!found) {
      std::string valid;
      for (const auto& mesh : asset.meshes) {
        for (const auto& n : mesh.targetNames) valid += (valid.empty() ? "" : ", ") + n;
      }
      throw Error(asset.source + ": no target named '" + name + "'; targets: " + (valid.empty() ? "(none)" : valid));
    }
  }
  for (const auto& [index, value] : request.indexedWeights) {
    if (!std::isfinite(value))
      throw Error(asset.source + ": weight for index " + std::to_string(index) + " is not finite");
    bool found = false;
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      if (index < weights[m].size()) {
        weights[m][index] = value;
        found = true;
      }
    }
    if (!found) throw Error(asset.source + ": no mesh has a target with index " + std::to_string(index));
  }
  return weights;
}

std::vector<std::vector<MorphVertex>> evaluateAssetPose(const GpuDevice& device, const MorphAsset& asset,
                                                        const std::vector<std::vector<float>>& meshWeights) {
  std::vector<std::vector<MorphVertex>> pose;
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    for (const AssetPrimitive& prim : asset.meshes[m].primitives) {
      MorphEvaluator evaluator(device, prim.geometry);
      MorphInstance instance = evaluator.createInstance();
      instance.setWeights(meshWeights.at(m));
      vk::submitOneShot(device, [&](VkCommandBuffer cmd) { instance.record(cmd); });
      pose.push_back(instance.readOutput());
    }
  }
  return pose;
}

struct PosedScene::Impl {
  const MorphAsset& asset;
  std::vector<AssetNode> nodes;
  std::vector<std::vector<std::unique_ptr<MorphEvaluator>>> evaluators;  // per mesh and primitive
  std::vector<std::unique_ptr<MeshMorph>> morphs;                        // per (node, primitive)
  std::vector<DrawItem> items;
  std::uint32_t dropped = 0;

  Impl(const GpuDevice& device, const MorphAsset& a, const SceneOptions& options) : asset(a), nodes(drawnNodes(a)) {
    const MethodInfo& method = morphMethod(options.method);  // an unknown name fails before any upload
    evaluators.resize(asset.meshes.size());
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      for (const AssetPrimitive& prim : asset.meshes[m].primitives) {
        evaluators[m].push_back(std::make_unique<MorphEvaluator>(device, prim.geometry));
      }
    }
    // Every drawn primitive's morph made together: the sparse method evaluates them in one batch.
    std::vector<MethodSetup> setups;
    for (const AssetNode& node : nodes) {
      const AssetMesh& mesh = asset.meshes.at(node.mesh);
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        setups.push_back({device, mesh.primitives[p].geometry, *evaluators[node.mesh][p], options.methodOptions});
      }
    }
    morphs = createMorphs(method.name, setups);
    std::size_t next = 0;
    for (const AssetNode& node : nodes) {
      for (const AssetPrimitive& prim : asset.meshes.at(node.mesh).primitives) {
        const int texture = prim.baseColorTexture;
        items.push_back({morphs.at(next++).get(), node.world, prim.baseColor,
                         texture >= 0 ? &asset.textures.at(static_cast<std::size_t>(texture)) : nullptr,
                         prim.doubleSided});
      }
    }
  }
};

PosedScene::PosedScene(const GpuDevice& device, const MorphAsset& asset, const SceneOptions& options)
    : impl_(std::make_unique<Impl>(device, asset, options)) {}
PosedScene::~PosedScene() = default;

void PosedScene::setWeights(const std::vector<std::vector<float>>& meshWeights) {
  Impl& s = *impl_;
  std::size_t next = 0;
  s.dropped = 0;
  for (const AssetNode& node : s.nodes) {
    for (std::size_t p = 0; p < s.asset.meshes[node.mesh].primitives.size(); ++p) {
      MeshMorph& morph = *s.morphs[next++];
      morph.setWeights(meshWeights.at(node.mesh));
      s.dropped = std::max(s.dropped, morph.report().droppedTargets);
    }
  }
}

std::span<const DrawItem> PosedScene::drawItems() const { return impl_->items; }

Bounds PosedScene::bounds(const std::vector<std::vector<float>>& meshWeights) const {
  Bounds b;
  for (const AssetNode& node : impl_->nodes) {
    for (const AssetPrimitive& prim : impl_->asset.meshes[node.mesh].primitives) {
      b.add(conservativeBounds(prim.geometry, meshWeights.at(node.mesh)).transformed(node.world));
    }
  }
  return b;
}

std::uint32_t PosedScene::droppedTargets() const { return impl_->dropped; }
const MorphAsset& PosedScene::asset() const { return impl_->asset; }

Image renderAssetPose(const GpuDevice& device, const MorphAsset& asset,
                      const std::vector<std::vector<float>>& meshWeights, const RenderSettings& settings,
                      const SceneOptions& options, std::uint32_t* droppedTargets) {
  PosedScene scene(device, asset, options);
  OffscreenRenderer renderer(device, settings);
  scene.setWeights(meshWeights);
  Image image = renderer.render(scene.drawItems(), scene.bounds(meshWeights));
  if (droppedTargets) *droppedTargets = scene.droppedTargets();
  return image;
}

}  // namespace sparsemorph
