#pragma once
// The dense baselines' GPU data (the methods dense-compute and dense-attribute, morph_method.h):
//   dense-compute:   dense per-target deltas in storage buffers; a compute pass over every vertex
//                    loops over the active targets (a list the host builds, as such engines do).
//   dense-attribute: the classic renderer's way; up to SM_DENSE_ATTRIBUTE_SLOTS (14) targets' dense
//                    deltas bound as vertex attributes and summed in the vertex shader. With more
//                    targets than slots it binds the largest |w| (as three.js does) and says so.
// Both read one 16-byte record per (vertex, target), quantized like the sparse records
// (shaders/dense_interface.h): the strongest dense forms we found on lavapipe, and exactly as
// precise as the sparse path.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <vulkan/vulkan.h>

#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/morph/gpu_mesh.h"
#include "sparsemorph/morph/morph_mesh.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

// Attribute slots of dense-attribute: 2 attributes per target beside position, normal and uv fit
// the guaranteed-on-lavapipe 32 vertex attributes (shaders/dense_interface.h, SM_DENSE_ATTRIBUTE_SLOTS).
inline constexpr int kDenseAttributeSlots = 14;

// What the dense compute pass needs enabled (dense-compute, and dense-attribute's read-back).
DeviceFeatures denseFeatures();

enum class AttributeBinding {
  // The classic renderer: every target is bound, whatever its weight, when they all fit the slots.
  AllTargets,
  // Only targets with a nonzero weight are bound (three.js's choice): fewer fetches per vertex.
  ActiveTargets,
};

// How dense-attribute lays out one target's deltas in the vertex input.
enum class AttributeLayout {
  // Two R16G16B16A16_SNORM attributes per target, position then normal (the classic renderer's).
  Classic,
  // One R32G32B32A32_UINT attribute per target holding both, unpacked in the shader: half the
  // attributes, which matters on lavapipe, whose vertex fetch costs jump past about 12 attributes
  // (../shared/docs/LAVAPIPE.md).
  Packed,
};

// One dense-attribute slot: which target, its weight, and where its records are.
struct AttributeSlot {
  std::uint32_t target = 0;
  float weight = 0.0f;
  VkBuffer buffer = VK_NULL_HANDLE;  // vertex buffer holding the target's records
  VkDeviceSize offset = 0;           // of the target's record for vertex 0
  float positionScale = 0.0f;        // weight * step * 32767: the snorm16 attribute's factor
  float normalScale = 0.0f;
};

struct DenseOptions {
  AttributeBinding binding = AttributeBinding::AllTargets;
  // Vertex attributes a bound slot takes: 2 (two snorm16 vec4, the classic layout) or 1 (one
  // uvec4, the packed layout), which binds more slots where the device has few attributes.
  std::uint32_t attributesPerSlot = 2;
};

class DenseMorphTargets {
 public:
  // Uploads V x T dense records (16 bytes each) in up to SM_DENSE_MAX_SEGMENTS storage bindings of
  // whole targets, beside `base` (the mesh's GpuMesh, whose base vertices the compute pass reads;
  // kept alive). Throws Error naming the mesh, the bytes and the limit when they do not fit, or
  // when the device's memory cannot hold them.
  DenseMorphTargets(const GpuMesh& base, const MorphMesh& mesh, const DenseOptions& options = {});
  ~DenseMorphTargets();
  DenseMorphTargets(const DenseMorphTargets&) = delete;
  DenseMorphTargets& operator=(const DenseMorphTargets&) = delete;

  // Checked like MorphInstance::setWeights. Builds the active list (|w| > 0) on the host and
  // picks the dense-attribute slots. The previous evaluation must have finished.
  void setWeights(std::span<const float> weights);

  // dense-compute: writes outputVertexBuffer() (MorphVertex) and makes it visible to vertex input.
  void recordCompute(VkCommandBuffer cmd) const;
  VkBuffer outputVertexBuffer() const;
  // Blocking read-back of outputVertexBuffer() (tests and tools); the evaluation must have completed.
  std::vector<MorphVertex> readOutput() const;
  std::uint32_t activeCount() const;  // targets the last setWeights found active

  // dense-attribute: the targets bound this frame (largest |w| first, or every target in order for
  // AllTargets when they fit), and how many active ones did not fit the vertex-input limit.
  std::span<const AttributeSlot> attributeSlots() const;
  std::uint32_t droppedTargets() const;
  // Slots this device can bind: kDenseAttributeSlots, or fewer where maxVertexInputAttributes or
  // maxVertexInputBindings are smaller than lavapipe's 32.
  std::uint32_t attributeSlotLimit() const;

  std::uint32_t vertexCount() const;
  std::uint64_t deltaBytes() const;   // the dense records
  std::uint64_t deviceBytes() const;  // records, output and active list (the base is the GpuMesh's)

  // What the dense records of this mesh would take, and whether the device can hold them: empty
  // when it can, else the reason (the constructor throws it).
  static std::string refusal(const GpuDevice& device, const MorphMesh& mesh);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The dense-attribute slots `device`'s vertex attributes and bindings leave (at most
// kDenseAttributeSlots) at `attributesPerSlot` attributes a slot (DenseOptions): what a
// DenseMorphTargets on it binds at most.
std::uint32_t denseAttributeSlots(const GpuDevice& device, std::uint32_t attributesPerSlot = 2);

}  // namespace sparsemorph
