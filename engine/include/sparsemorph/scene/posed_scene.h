#pragma once
// An asset posed and drawn: weights from defaults, an animation time and overrides; one morph
// per drawn primitive of the chosen method; the draw items a renderer takes.
//
// Layer `scene/` owns what a tool needs to show an asset: the GpuMesh of each primitive, the
// morphs of its nodes and their draw items. It uses `assets/`, `methods/` and `render/`; the
// tools, morphrender, morphbench and the viewer use it alike.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "sparsemorph/scene/asset.h"
#include "sparsemorph/scene/skinning.h"
#include "sparsemorph/methods/cost_model.h"
#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/methods/sparse/morph_evaluator.h"
#include "sparsemorph/render/camera.h"
#include "sparsemorph/render/mesh_renderer.h"
#include "sparsemorph/render/offscreen_renderer.h"

namespace sparsemorph {

struct PoseRequest {
  std::vector<std::pair<std::string, float>> namedWeights;      // target name = weight
  std::vector<std::pair<std::uint32_t, float>> indexedWeights;  // target index = weight
  std::optional<float> time;                                    // animation time in seconds
  std::string animation;                                        // the animation's name (empty: the first)
};

// One weights array per asset mesh: the weights of the first node that draws it (else the mesh's
// defaults), then the animation sampled at `time`, then the overrides, which apply to every mesh
// with such a target. Throws Error for a target name no mesh has (listing the valid ones), an
// index no mesh has, an unknown animation (listing them), a time without animations, or
// non-finite values.
std::vector<std::vector<float>> resolveMeshWeights(const MorphAsset& asset, const PoseRequest& request);

// The animation a request poses: kNoAnimation without a time, else the named one (the first
// when unnamed). Throws Error as resolveMeshWeights does.
std::size_t chosenAnimation(const MorphAsset& asset, const PoseRequest& request);

// Every scene node's world transform for the request: the chosen animation's node channels at
// its time, or the static transforms (poseNodes in scene/skinning.h).
std::vector<glm::mat4> resolveNodeWorlds(const MorphAsset& asset, const PoseRequest& request);

struct SceneOptions {
  // A name from morphMethods(), or auto: the cheapest for typicalWeights by methodOptions.costModel,
  // else by this device's cost model (loadOrCalibrateCostModel: measured once, a few seconds); or
  // default: the first of kDefaultCandidates the device and the asset take (refusedMethods() says
  // why each before it was not).
  std::string method = std::string(kDefaultMethod);
  MethodOptions methodOptions;
  // auto: per asset mesh, the weights the scene will mostly be drawn with (resolveMeshWeights);
  // a mesh without them counts every target at weight 1.
  std::vector<std::vector<float>> typicalWeights;
  // The device memory the scene may hold (its evaluators and morphs), counted by a
  // DeviceMemoryBudget of its own: an asset past it is refused with an Error naming the buffer
  // being created, its size and the budget, and nothing stays allocated. 0: none of its own (a
  // budget on the GpuDevice passed in applies either way).
  std::uint64_t deviceBytes = 4ull << 30;
  // How many poses the scene holds at once, 1 to kMaxScenePoses: every drawn primitive's morph
  // made once per pose, all of them together (createMorphs: the sparse method evaluates every
  // pose in one MorphBatch), so that a batch of images costs one evaluation and is drawn by
  // OffscreenRenderer::renderBatch in as few submissions as its settings allow. Each pose is
  // posed and drawn as a scene of one pose would be, with the same method: the same pixels.
  std::uint32_t poses = 1;
};

inline constexpr std::uint32_t kMaxScenePoses = 4096;

class PosedScene {
 public:
  // One GpuMesh per primitive, one morph per (node, primitive): nodes that share a mesh pose
  // it independently. An asset without nodes draws each mesh once, untransformed. Throws Error
  // for an unknown method or when the method cannot hold a primitive.
  PosedScene(const GpuDevice& device, const MorphAsset& asset, const SceneOptions& options = {});
  ~PosedScene();
  PosedScene(const PosedScene&) = delete;
  PosedScene& operator=(const PosedScene&) = delete;

  // One weights array per asset mesh (resolveMeshWeights), for pose `pose`. The previous frame
  // that drew the scene must have finished. Every pose-taking call throws Error for a pose past
  // poseCount().
  void setWeights(const std::vector<std::vector<float>>& meshWeights, std::uint32_t pose = 0);
  // Every scene node's world transform (resolveNodeWorlds, poseNodes): unskinned primitives
  // follow their node, skinned ones their skin's joints. The constructor sets the file's static
  // pose. The previous frame that drew the scene must have finished.
  void setNodeWorlds(std::vector<glm::mat4> nodeWorlds, std::uint32_t pose = 0);
  // Every node's primitives with the node's world transform (identity for skinned ones, which
  // carry their joint matrices) and the material's base colour.
  std::span<const DrawItem> drawItems(std::uint32_t pose = 0) const;
  // Conservative world-space bounds of the scene posed with these weights and the last node
  // transforms. Skinned primitives: a posed evaluation of their base on the host, grown by the
  // morph's reach times the largest joint scale.
  Bounds bounds(const std::vector<std::vector<float>>& meshWeights, std::uint32_t pose = 0) const;
  // After setWeights: the most active targets any primitive's morph left out (dense-attribute).
  std::uint32_t droppedTargets(std::uint32_t pose = 0) const;
  std::uint32_t poseCount() const;
  const MorphAsset& asset() const;
  const std::string& method() const;  // the method drawing it (auto and default resolved)
  // With method default: why each candidate before method() was refused ("sparse: ..."); else empty.
  const std::vector<std::string>& refusedMethods() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One load per drawn (node, primitive) of an asset posed with resolveMeshWeights()' weights: what
// chooseMethod() (methods/cost_model.h) weighs for auto.
std::vector<MeshLoad> assetLoads(const MorphAsset& asset, const std::vector<std::vector<float>>& meshWeights);
// auto for an asset in this pose: chooseMethodByTrial() (render/cost_calibration.h) over its drawn
// primitives, each uploaded for the trial and gone after it, drawn with `render`'s settings.
MethodChoice chooseAssetMethod(const GpuDevice& device, const CostModel& model, const MorphAsset& asset,
                               const std::vector<std::vector<float>>& meshWeights, const MethodOptions& options = {},
                               const RenderSettings& render = {});

// Bounds of a skinned mesh posed with these weights and joint matrices, from a posed evaluation:
// its base vertices skinned on the host, grown by how far the morph reaches beyond the base (the
// margin of its conservative bounds) times the largest scale of any joint matrix.
Bounds skinnedBounds(const MorphMesh& mesh, const SkinWeights& skin, std::span<const float> weights,
                     std::span<const glm::mat4> joints);

// Evaluates every primitive with its mesh's weights by `method` (createMorph, its read-back; by
// default the first of kDefaultCandidates the device takes); returns the vertices per primitive,
// meshes and primitives in file order.
std::vector<std::vector<MorphVertex>> evaluateAssetPose(const GpuDevice& device, const MorphAsset& asset,
                                                        const std::vector<std::vector<float>>& meshWeights,
                                                        std::string_view method = kDefaultMethod);

// Renders the posed asset offscreen, framed on `framing` (framingBounds in scene/framing.h; null:
// the conservative bounds of this pose). With dense-attribute, `droppedTargets` (optional)
// receives how many active targets did not fit. `nodeWorlds` (resolveNodeWorlds): the scene's
// node transforms; empty, the static pose. `depth` (optional) receives the image's depth
// (RenderedFrame::depth).
Image renderAssetPose(const GpuDevice& device, const MorphAsset& asset, const std::vector<std::vector<float>>& meshWeights,
                      const RenderSettings& settings, const SceneOptions& options = {},
                      std::uint32_t* droppedTargets = nullptr, std::vector<glm::mat4> nodeWorlds = {},
                      std::vector<float>* depth = nullptr, const Bounds* framing = nullptr);

}  // namespace sparsemorph
