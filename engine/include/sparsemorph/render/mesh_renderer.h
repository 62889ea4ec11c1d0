#pragma once
// The recording renderer: draws morphed meshes into the caller's command buffer, inside the
// caller's dynamic rendering, with no submit and no wait.
//
// Layer `render/` owns the draw: graphics pipelines (cached by PipelineKey), textures, the
// per-frame descriptor sets, the offscreen targets (offscreen_renderer.h) and the cost model's
// calibration (cost_calibration.h). It uses `methods/` (what each mesh's vertex stage binds),
// `morph/` and `vulkan/`; nothing above it, and nothing outside the library's core.
//
// One frame:  renderer.prepare(items);                     // pipelines, textures: once, ahead
//             MeshRenderer::recordMorphs(cmd, items);        // compute passes + barriers
//             vkCmdBeginRendering(cmd, ...);                 // the caller's targets
//             renderer.record(cmd, items, view, frameIndex); // the draws
//             vkCmdEndRendering(cmd);
#include <cstdint>
#include <memory>
#include <span>

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>
#include <vulkan/vulkan.h>

#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/morph/skin_weights.h"
#include "sparsemorph/render/camera.h"
#include "sparsemorph/render/image.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

// Lit; the normal as colour; or Heat: lit, coloured by how far the morph moved each vertex
// relative to the pose's largest possible move (the fused sparse path only; other inputs grey).
enum class Shading { Lit, Normals, Heat };

// The formats and sample count of the caller's rendering, which the pipelines are made for.
struct RenderTargetFormat {
  VkFormat color = VK_FORMAT_R16G16B16A16_SFLOAT;
  VkFormat depth = VK_FORMAT_D32_SFLOAT;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
};

struct MeshRendererOptions {
  RenderTargetFormat target;
  Shading shading = Shading::Lit;
  bool wireframe = false;  // dark triangle edges drawn over the shading (needs fillModeNonSolid)
  // Sets of per-frame descriptors and uniforms: record() with frame index f reuses set f, so the
  // GPU must have finished the frame that last used it (one per frame in flight).
  std::uint32_t framesInFlight = 1;
};

struct DrawItem {
  const MeshMorph* morph = nullptr;                // weights already set; draws its geometry
  glm::mat4 model{1.0f};                           // node transform
  glm::vec4 baseColor{0.8f, 0.78f, 0.75f, 1.0f};   // linear, glTF baseColorFactor
  const TextureImage* baseColorTexture = nullptr;  // sampled with the mesh's uvs; must outlive the renderer
  // glTF material doubleSided. Single-sided (the default, as in glTF) culls back faces: front
  // faces wind counter-clockwise, or clockwise under a model matrix with negative determinant.
  bool doubleSided = false;
  // Skinned (glTF skins): the primitive's joint influences (uploaded once per SkinWeights, which
  // must outlive the renderer) and this frame's joint matrices in world space (skinMatrices() in
  // scene/skinning.h), copied when the item is recorded. The vertex stage skins after the morph,
  // unless the morph skinned in its own pass (VertexInputs::skinned: the finalized sparse path,
  // given the same matrices by MeshMorph::setJoints, as PosedScene does); `model` should then be
  // the identity, as glTF ignores a skinned mesh's node transform. Null: not skinned.
  const SkinWeights* skin = nullptr;
  std::span<const glm::mat4> joints;
};

struct DrawView {
  CameraMatrices camera;
  VkViewport viewport{};
  VkRect2D scissor{};
};

class MeshRenderer {
 public:
  // Throws Error naming the device and the feature when it lacks dynamic rendering, the sample
  // count, or fillModeNonSolid for the wireframe.
  MeshRenderer(const GpuDevice& device, const MeshRendererOptions& options);
  ~MeshRenderer();
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;

  // Creates the pipelines these items need (with the plain-vertices ones an idle sparse morph
  // falls back to) and uploads their textures (blocking, on the device's queue). record() does it for anything missing; calling it first keeps that work out
  // of a frame.
  void prepare(std::span<const DrawItem> items);
  // The graphics pipelines made so far: after prepare(), record() makes no more for the same
  // items, whatever their weights (tests/gpu_recording_test.cpp counts them).
  std::size_t pipelineCount() const;

  // Outside any render pass, before the rendering that draws the items: every item's morph
  // passes, each ending in a barrier to the vertex stages; morphs of one pass group (a batch,
  // createMorphs()) once for the group.
  static void recordMorphs(VkCommandBuffer cmd, std::span<const DrawItem> items);

  // Inside the caller's vkCmdBeginRendering (formats of options().target): sets the viewport
  // and scissor and draws every item, then the wireframe overlay. `frame` < framesInFlight.
  void record(VkCommandBuffer cmd, std::span<const DrawItem> items, const DrawView& view, std::uint32_t frame = 0);

  const MeshRendererOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparsemorph
