#pragma once
// The dense baselines the sparse evaluator is measured against (names shared by morphrender and
// the benchmark):
//   dense-compute:   dense fp32 per-target deltas in a storage buffer; a compute pass over every
//                    vertex loops over the active targets (a list the host builds).
//   dense-attribute: the classic renderer's way; up to SM_DENSE_ATTRIBUTE_SLOTS (14) targets' dense
//                    deltas bound as vertex attributes and summed in the vertex shader. With more
//                    active targets it keeps the largest |w| (as three.js does) and says so.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <vulkan/vulkan.h>

#include "sparsemorph/morph_mesh.h"
#include "sparsemorph/vulkan_context.h"

namespace sparsemorph {

enum class MorphMethod { Sparse, DenseCompute, DenseAttribute };
const char* methodName(MorphMethod method);
std::optional<MorphMethod> parseMorphMethod(std::string_view name);

// Attribute slots of dense-attribute: 2 attributes per target beside position, normal and uv fit
// the guaranteed-on-lavapipe 32 vertex attributes (shaders/dense_interface.h, SM_DENSE_ATTRIBUTE_SLOTS).
inline constexpr int kDenseAttributeSlots = 14;

class DenseMorphTargets {
 public:
  // Uploads V x T dense deltas (24 bytes each). Throws Error naming the mesh and the limit when
  // they do not fit one storage-buffer binding or the device's memory.
  DenseMorphTargets(const GpuDevice& device, const MorphMesh& mesh);
  ~DenseMorphTargets();
  DenseMorphTargets(const DenseMorphTargets&) = delete;
  DenseMorphTargets& operator=(const DenseMorphTargets&) = delete;

  // Checked like MorphInstance::setWeights. Builds the active list (|w| > 0) on the host and
  // picks the dense-attribute slots. The previous evaluation must have finished.
  void setWeights(std::span<const float> weights);

  // dense-compute: writes outputVertexBuffer() (MorphVertex) and makes it visible to vertex input.
  void recordCompute(VkCommandBuffer cmd) const;
  VkBuffer outputVertexBuffer() const;

  // dense-attribute: the targets bound this frame, largest |w| first, and how many active ones
  // did not fit the vertex-input limit.
  std::span<const std::pair<std::uint32_t, float>> attributeSlots() const;
  std::uint32_t droppedTargets() const;
  VkBuffer deltaBuffer() const;                        // vertex buffer of all targets' deltas
  VkDeviceSize targetOffset(std::uint32_t target) const;  // offset of a target's deltas in it
  VkBuffer zeroBuffer() const;                         // bound with stride 0 for unused slots

  std::uint32_t vertexCount() const;
  std::uint64_t deviceBytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparsemorph
