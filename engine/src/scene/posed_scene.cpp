#include "sparsemorph/scene/posed_scene.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <utility>

#include "sparsemorph/error.h"
#include "sparsemorph/render/cost_calibration.h"
#include "sparsemorph/scene/asset_renderer.h"
#include "sparsemorph/scene/framing.h"
#include "sparsemorph/vulkan/memory_budget.h"
#include "util/text_format.h"
#include "vulkan/gpu_buffer.h"

namespace sparsemorph {

// By name, or by index where no animation has that name (files often leave them unnamed).
std::size_t chosenAnimation(const MorphAsset& asset, const PoseRequest& request) {
  if (!request.time) return kNoAnimation;
  if (asset.animations.empty()) {
    throw RequestError(asset.source + ": an animation time was given but the asset has no animation");
  }
  if (!std::isfinite(*request.time)) throw RequestError(asset.source + ": the time must be finite");
  if (request.animation.empty()) return 0;
  std::vector<std::string> names;
  for (std::size_t a = 0; a < asset.animations.size(); ++a) {
    if (asset.animations[a].name == request.animation) return a;
    // Appended, not `"#" + ... + "..."`: GCC 12 warns falsely (-Wrestrict) on that chain inlined here.
    std::string name = asset.animations[a].name;
    if (name.empty()) name.append("#").append(std::to_string(a)).append(" (unnamed)");
    names.push_back(std::move(name));
  }
  const std::string& a = request.animation;
  if (!a.empty() && a.size() < 10 && std::all_of(a.begin(), a.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    if (const std::size_t index = std::stoul(a); index < asset.animations.size()) return index;
    throw RequestError(asset.source + ": no animation with index " + a + " (indices run 0 to " +
                       std::to_string(asset.animations.size() - 1) + ")");
  }
  throw RequestError(asset.source + ": no animation named '" + a + "'" + util::didYouMean(a, names) + " (" +
                     util::listNames(names, "animations") +
                     "; an index picks one too)");
}

std::vector<glm::mat4> resolveNodeWorlds(const MorphAsset& asset, const PoseRequest& request) {
  const std::size_t animation = chosenAnimation(asset, request);
  return poseNodes(asset, animation, request.time.value_or(0.0f));
}

namespace {

// "no target named 'jawOpn'; did you mean 'jawOpen'? (52 targets: ... and 44 more; expressions: ...)".
RequestError unknownTarget(const MorphAsset& asset, const std::string& name) {
  std::vector<std::string> targets, expressions;  // each name once, in file order
  for (const auto& mesh : asset.meshes) {
    for (const std::string& n : mesh.targetNames) {
      if (std::find(targets.begin(), targets.end(), n) == targets.end()) targets.push_back(n);
    }
  }
  for (const AssetExpression& e : asset.expressions) expressions.push_back(e.name);
  std::vector<std::string> all = targets;
  all.insert(all.end(), expressions.begin(), expressions.end());
  return RequestError(asset.source + ": no target named '" + name + "'" + util::didYouMean(name, all) + " (" +
                      util::listNames(targets, "targets") +
                      (expressions.empty() ? "" : "; " + util::listNames(expressions, "expressions")) + ")");
}

}  // namespace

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
    if (!std::isfinite(value)) throw RequestError(asset.source + ": weight for '" + name + "' is not finite");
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
    for (const AssetExpression& e : asset.expressions) {  // a VRM expression: its binds, added
      if (found || e.name != name) continue;
      for (const AssetExpression::Bind& b : e.binds) weights[b.mesh][b.target] += value * b.weight;
      found = true;
    }
    if (!found) throw unknownTarget(asset, name);
  }
  for (const auto& [index, value] : request.indexedWeights) {
    if (!std::isfinite(value)) {
      throw RequestError(asset.source + ": weight for index " + std::to_string(index) + " is not finite");
    }
    bool found = false;
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      if (index < weights[m].size()) {
        weights[m][index] = value;
        found = true;
      }
    }
    if (!found) {
      std::size_t most = 0;
      for (const auto& w : weights) most = std::max(most, w.size());
      throw RequestError(asset.source + ": no mesh has a target with index " + std::to_string(index) +
                         (most == 0 ? " (the asset has no targets)" : " (indices run 0 to " + std::to_string(most - 1) + ")"));
    }
  }
  return weights;
}

std::vector<std::vector<MorphVertex>> evaluateAssetPose(const GpuDevice& device, const MorphAsset& asset,
                                                        const std::vector<std::vector<float>>& meshWeights,
                                                        std::string_view method) {
  std::vector<std::vector<MorphVertex>> pose;
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    for (const AssetPrimitive& prim : asset.meshes[m].primitives) {
      const GpuMesh base(device, prim.geometry);
      const std::unique_ptr<MeshMorph> morph = createMorph(method, {prim.geometry, base});
      morph->setWeights(meshWeights.at(m));
      pose.push_back(morph->readBack());
    }
  }
  return pose;
}

Bounds skinnedBounds(const MorphMesh& g, const SkinWeights& skin, std::span<const float> weights,
                     std::span<const glm::mat4> joints) {
  const Bounds morphed = conservativeBounds(g, weights);
  std::vector<MorphVertex> base(g.vertexCount());
  Bounds rest;
  for (std::size_t v = 0; v < base.size(); ++v) {
    for (int c = 0; c < 3; ++c) base[v].position[c] = g.positions[v][c], base[v].normal[c] = g.normals[v][c];
    rest.add(g.positions[v]);
  }
  skinVertices(base, skin, joints);
  float scale = 1.0f;
  for (const glm::mat4& j : joints) {
    for (int c = 0; c < 3; ++c) scale = std::max(scale, glm::length(glm::vec3(j[c])));
  }
  const float reach = rest.empty() ? 0.0f
                                   : glm::length(glm::max(morphed.max - rest.max, rest.min - morphed.min)) * scale;
  Bounds out;
  for (const MorphVertex& v : base) {
    const glm::vec3 p(v.position[0], v.position[1], v.position[2]);
    out.add(p - glm::vec3(reach));
    out.add(p + glm::vec3(reach));
  }
  return out;
}

struct PosedScene::Impl {
  // One pose's draw: the items of every (node, primitive), their joint matrices and node worlds.
  struct Pose {
    std::vector<glm::mat4> nodeWorlds;             // every scene node (poseNodes)
    std::vector<std::vector<glm::mat4>> jointsOf;  // per drawn node: its skin's joint matrices
    std::vector<DrawItem> items;
    std::uint32_t dropped = 0;
  };
  std::unique_ptr<DeviceMemoryBudget> budget;  // first: outlives every buffer counted against it
  GpuDevice device;                            // the caller's, with the scene's budget
  const MorphAsset& asset;
  std::vector<AssetNode> nodes;
  std::vector<std::vector<GpuMesh>> gpuMeshes;     // per mesh and primitive
  std::vector<std::unique_ptr<MeshMorph>> morphs;  // per pose, then (node, primitive)
  std::unique_ptr<CostModel> costModel;            // auto without a model given: the device's
  std::string method;                              // the method's name (auto resolved)
  std::vector<std::string> refused;                // default: the candidates refused before it
  std::vector<Pose> poses;
  std::size_t perPose = 0;  // morphs (drawn primitives) of one pose

  Impl(const GpuDevice& d, const MorphAsset& a, const SceneOptions& options)
      : budget(!d.budget && options.deviceBytes ? std::make_unique<DeviceMemoryBudget>(options.deviceBytes) : nullptr),
        device(withBudget(d, budget.get())),
        asset(a),
        nodes(drawnNodes(a)) {
    if (!isMorphMethodName(options.method)) morphMethod(options.method);  // an unknown name fails before any upload
    if (options.poses == 0 || options.poses > kMaxScenePoses) {
      throw Error("SceneOptions::poses must be 1 to " + std::to_string(kMaxScenePoses) + ", not " +
                  std::to_string(options.poses));
    }
    gpuMeshes.resize(asset.meshes.size());
    for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
      for (const AssetPrimitive& prim : asset.meshes[m].primitives) {
        // With its skin: a finalizing method then skins in its own pass (MeshMorph::setJoints).
        gpuMeshes[m].emplace_back(device, prim.geometry, GpuMeshOptions{.skin = prim.skin.empty() ? nullptr : &prim.skin});
      }
    }
    MethodOptions methodOptions = options.methodOptions;
    // Settings written after the method's name ("dense-attribute:layout=packed") go with its options.
    const MethodSpec spec = parseMethodSpec(options.method);
    for (const auto& [key, value] : spec.settings) methodOptions.settings[spec.name][key] = value;
    if (spec.name == kAutoMethod && !methodOptions.costModel) {
      costModel = std::make_unique<CostModel>(loadOrCalibrateCostModel(device));
      methodOptions.costModel = costModel.get();
    }
    std::vector<MethodSetup> setups;
    for (const AssetNode& node : nodes) {
      const AssetMesh& mesh = asset.meshes.at(node.mesh);
      const std::span<const float> typical = node.mesh < options.typicalWeights.size()
                                                 ? std::span<const float>(options.typicalWeights[node.mesh])
                                                 : std::span<const float>();
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        setups.push_back({mesh.primitives[p].geometry, gpuMeshes[node.mesh][p], methodOptions, typical});
      }
    }
    // The method as for one pose (a scene of many poses draws each as a scene of one would), then
    // every pose's morphs made together: the sparse method evaluates them all in one batch.
    std::vector<MethodSetup> all;
    all.reserve(setups.size() * options.poses);
    for (std::uint32_t p = 0; p < options.poses; ++p) {
      for (const MethodSetup& setup : setups) all.push_back(setup);  // MethodSetup holds references: no insert
    }
    if (spec.name == kDefaultMethod) {
      morphs = createDefaultMorphs(all, &refused);
      method = morphs.empty() ? std::string(kDefaultCandidates[0]) : std::string(morphs[0]->name());
    } else {
      method = resolveMorphMethod(spec.name, setups);
      morphs = createMorphs(method, all);
    }
    perPose = setups.size();
    poses.resize(options.poses);
    for (std::uint32_t p = 0; p < options.poses; ++p) {
      std::size_t next = p * setups.size();
      for (const AssetNode& node : nodes) {
        for (const AssetPrimitive& prim : asset.meshes.at(node.mesh).primitives) {
          const int texture = prim.baseColorTexture;
          poses[p].items.push_back({morphs.at(next++).get(), node.world, prim.baseColor,
                                    texture >= 0 ? &asset.textures.at(static_cast<std::size_t>(texture)) : nullptr,
                                    prim.doubleSided});
          if (node.skin >= 0 && !prim.skin.empty()) poses[p].items.back().skin = &prim.skin;
        }
      }
      poses[p].jointsOf.resize(nodes.size());
      setNodeWorlds(poseNodes(asset), p);
    }
  }

  static GpuDevice withBudget(GpuDevice d, DeviceMemoryBudget* own) {
    if (own) d.budget = own;
    return d;
  }

  bool skinned(std::size_t n) const { return nodes[n].skin >= 0; }

  const Pose& pose(std::uint32_t p) const {
    if (p >= poses.size()) {
      throw Error("pose " + std::to_string(p) + " is out of range: the scene holds " + std::to_string(poses.size()) +
                  " (SceneOptions::poses)");
    }
    return poses[p];
  }
  Pose& pose(std::uint32_t p) { return const_cast<Pose&>(std::as_const(*this).pose(p)); }
  MeshMorph& morph(std::uint32_t p, std::size_t i) { return *morphs.at(p * perPose + i); }

  // Unskinned items follow their node's world transform; skinned ones take the joint matrices
  // (world space) and no model transform.
  void setNodeWorlds(std::vector<glm::mat4> worlds, std::uint32_t p) {
    Pose& at = pose(p);
    if (!asset.sceneNodes.empty() && worlds.size() != asset.sceneNodes.size()) {
      throw Error(asset.source + ": " + std::to_string(worlds.size()) + " node transforms for " +
                  std::to_string(asset.sceneNodes.size()) + " nodes");
    }
    at.nodeWorlds = std::move(worlds);
    std::size_t next = 0;
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      if (skinned(n)) at.jointsOf[n] = skinMatrices(asset, static_cast<std::size_t>(nodes[n].skin), at.nodeWorlds);
      const glm::mat4 world = nodes[n].node < at.nodeWorlds.size() ? at.nodeWorlds[nodes[n].node] : nodes[n].world;
      for (std::size_t i = 0; i < asset.meshes[nodes[n].mesh].primitives.size(); ++i) {
        DrawItem& item = at.items[next++];
        item.model = item.skin ? glm::mat4(1.0f) : world;
        item.joints = item.skin ? std::span<const glm::mat4>(at.jointsOf[n]) : std::span<const glm::mat4>();
        if (item.skin) morph(p, next - 1).setJoints(item.joints);
      }
    }
  }
};

PosedScene::PosedScene(const GpuDevice& device, const MorphAsset& asset, const SceneOptions& options)
    : impl_(std::make_unique<Impl>(device, asset, options)) {}
PosedScene::~PosedScene() = default;

void PosedScene::setWeights(const std::vector<std::vector<float>>& meshWeights, std::uint32_t pose) {
  Impl& s = *impl_;
  Impl::Pose& at = s.pose(pose);
  std::size_t next = 0;
  at.dropped = 0;
  for (const AssetNode& node : s.nodes) {
    for (std::size_t p = 0; p < s.asset.meshes[node.mesh].primitives.size(); ++p) {
      MeshMorph& morph = s.morph(pose, next++);
      morph.setWeights(meshWeights.at(node.mesh));
      at.dropped = std::max(at.dropped, morph.report().droppedTargets);
    }
  }
}

void PosedScene::setNodeWorlds(std::vector<glm::mat4> nodeWorlds, std::uint32_t pose) {
  impl_->setNodeWorlds(std::move(nodeWorlds), pose);
}

std::span<const DrawItem> PosedScene::drawItems(std::uint32_t pose) const { return impl_->pose(pose).items; }

Bounds PosedScene::bounds(const std::vector<std::vector<float>>& meshWeights, std::uint32_t pose) const {
  return assetBounds(impl_->asset, meshWeights, impl_->pose(pose).nodeWorlds);
}

std::uint32_t PosedScene::droppedTargets(std::uint32_t pose) const { return impl_->pose(pose).dropped; }
std::uint32_t PosedScene::poseCount() const { return static_cast<std::uint32_t>(impl_->poses.size()); }
const MorphAsset& PosedScene::asset() const { return impl_->asset; }
const std::string& PosedScene::method() const { return impl_->method; }
const std::vector<std::string>& PosedScene::refusedMethods() const { return impl_->refused; }

std::vector<MeshLoad> assetLoads(const MorphAsset& asset, const std::vector<std::vector<float>>& meshWeights) {
  std::vector<MeshLoad> loads;
  for (const AssetNode& node : drawnNodes(asset)) {
    for (const AssetPrimitive& prim : asset.meshes.at(node.mesh).primitives) {
      loads.push_back(meshLoad(prim.geometry, meshWeights.at(node.mesh)));
    }
  }
  return loads;
}

MethodChoice chooseAssetMethod(const GpuDevice& device, const CostModel& model, const MorphAsset& asset,
                               const std::vector<std::vector<float>>& meshWeights, const MethodOptions& options,
                               const RenderSettings& render) {
  std::vector<const MorphMesh*> meshes;
  std::vector<std::span<const float>> weights;
  for (const AssetNode& node : drawnNodes(asset)) {
    for (const AssetPrimitive& prim : asset.meshes.at(node.mesh).primitives) {
      meshes.push_back(&prim.geometry);
      weights.emplace_back(meshWeights.at(node.mesh));
    }
  }
  if (meshes.empty()) throw Error("choosing a method: the asset draws no mesh");
  std::map<const MorphMesh*, std::unique_ptr<GpuMesh>> uploaded;  // a primitive two nodes draw: once
  std::vector<MethodSetup> setups;
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    auto& gpu = uploaded[meshes[i]];
    if (!gpu) gpu = std::make_unique<GpuMesh>(device, *meshes[i]);
    setups.push_back({*meshes[i], *gpu, options, weights[i]});
  }
  TrialOptions trial;
  trial.render = render;
  return chooseMethodByTrial(device, model, setups, trial);
}

Image renderAssetPose(const GpuDevice& device, const MorphAsset& asset,
                      const std::vector<std::vector<float>>& meshWeights, const RenderSettings& settings,
                      const SceneOptions& options, std::uint32_t* droppedTargets, std::vector<glm::mat4> nodeWorlds,
                      std::vector<float>* depth, const Bounds* framing) {
  AssetRendererOptions rendererOptions{.render = settings, .scene = options};
  rendererOptions.render.batchFrames = 1;
  AssetRenderer renderer(device, rendererOptions);
  AssetFrame frame{meshWeights, std::move(nodeWorlds), settings.camera, {}};
  if (framing) {
    frame.framing = *framing;
  } else {  // the conservative bounds of this pose, as the scene poses it
    PosedScene scene(device, asset, options);
    scene.setWeights(meshWeights);
    if (!frame.nodeWorlds.empty()) scene.setNodeWorlds(frame.nodeWorlds);
    frame.framing = scene.bounds(meshWeights);
  }
  RenderedFrame out = renderer.render(asset, frame, depth != nullptr);
  if (droppedTargets) *droppedTargets = renderer.droppedTargets();
  if (depth) *depth = std::move(out.depth);
  return std::move(out.color);
}

}  // namespace sparsemorph
