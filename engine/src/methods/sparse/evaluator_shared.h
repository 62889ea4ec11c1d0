#pragma once
// What a MorphEvaluator shares with every batch that evaluates its mesh (morph_evaluator.cpp,
// morph_batch.cpp): the uploaded deltas, the target table and the pipelines.
#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "methods/sparse/pass_layouts.h"
#include "morph/delta_encoding.h"
#include "morph_interface.h"
#include "skin_interface.h"
#include "sparsemorph/methods/sparse/morph_evaluator.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/vk_objects.h"

namespace sparsemorph {

struct MorphEvaluator::Shared {
  GpuDevice device{};
  EvaluatorOptions options{};
  std::string name;
  std::vector<std::string> targetNames;
  std::vector<std::uint32_t> storedDeltas;  // per target, the records uploaded
  std::uint32_t vertexCount = 0;
  bool tangents = false;  // the mesh has tangents: 32-byte records, three accumulator words
  std::uint32_t influencesPerVertex = 0;  // skinned meshes (EvaluatorOptions::skin); 0 otherwise
  std::uint32_t skinJoints = 0;           // matrices the influences name: maxJoint + 1
  VkPhysicalDeviceLimits limits{};
  VkPhysicalDeviceType deviceType = VK_PHYSICAL_DEVICE_TYPE_OTHER;  // the dense rows' default share
  EvaluatorMemory memory{};
  SparseKernels kernels = SparseKernels::Int64;  // the build that runs (options.kernels resolved)
  std::uint64_t maxWorkgroups = 0;  // the most accumulate workgroups one member can take

  std::vector<gpu::TargetInfo> table;  // the target table as uploaded (segments of this mesh)
  vk::GpuBuffer targetTable;
  GpuMesh base;                // the base vertices, tangents, influences, indices and uvs; kept alive
  VkBuffer baseVertices = VK_NULL_HANDLE;
  VkBuffer baseTangents = VK_NULL_HANDLE;  // vec4 per vertex, or the placeholder
  VkBuffer influences = VK_NULL_HANDLE;    // packed joint influences (skin_interface.h), or the placeholder
  vk::GpuBuffer placeholder;   // 16 bytes bound where the mesh has no tangents or no skin
  std::vector<vk::GpuBuffer> segments;  // at least one (a dummy when the mesh has no deltas)
  vk::BufferView firstSegmentTexels;    // segments[0] as R32G32B32A32_UINT texels, one a record (two with tangents; packed: uvec4 of the streams)
  vk::BufferView targetTexels;         // the target table as R32G32B32A32_UINT texels (compact reads it)
  std::array<PassLayout, kSparsePassKinds> layouts;  // one per kind of pass (pass_layouts.h)
  vk::Pipeline compact;     // lists dense rows apart where the mesh has them
  // Reads texels where the mesh has one segment, else the storage segments; with the dense pass
  // where the mesh has rows.
  vk::Pipeline accumulate;
  std::vector<SparsePass> finalizePasses;  // planFinalizePasses(), made once (record() reads it every frame)
  vk::Pipeline finalize;          // finalizePasses[0]
  vk::Pipeline finalizeTangents;  // finalizePasses[1], where there is one

  const PassLayout& layout(SparsePass pass) const { return layouts[static_cast<std::size_t>(pass)]; }
  // The finalize passes in order: plain where the mesh has neither tangents nor skin, else full.
  // On a device that cannot bind the full pass's 7 storage buffers: positions and normals, then
  // the tangents alone (3 each), skinned with the joints as a uniform block (4 each) where they
  // fit one (SM_UNIFORM_JOINTS, maxUniformBufferRange); the same arithmetic, the same bits.
  std::vector<SparsePass> planFinalizePasses() const {
    if (!tangents && !skinned()) return {SparsePass::FinalizePlain};
    if (passFits(limits, SparsePass::FinalizeFull)) return {SparsePass::FinalizeFull};
    if (!skinned()) return {SparsePass::FinalizePlain, SparsePass::FinalizeTangents};
    if (skinJoints > SM_UNIFORM_JOINTS || jointBytes() > limits.maxUniformBufferRange) return {SparsePass::FinalizeFull};
    if (!tangents) return {SparsePass::FinalizeSkinned};
    return {SparsePass::FinalizeSkinned, SparsePass::FinalizeTangentsSkinned};
  }
  // How its own accumulate reads the records (pass_layouts.h).
  SparsePass accumulatePass() const { return accumulatePassFor(!texelRecords, segments.size()); }
  std::uint32_t targetCount() const { return static_cast<std::uint32_t>(targetNames.size()); }
  std::uint32_t accumulatorStride() const { return tangents ? 3u : 2u; }
  // Bytes of one sum (accumulator_words.glsl): a uint64, or three uint32 in the 32-bit builds.
  std::uint32_t accumulatorWordBytes() const { return kernels == SparseKernels::Int64 ? 8u : 12u; }
  bool skinned() const { return influencesPerVertex > 0; }
  // A member's joint region: SkinHeader + skinJoints matrices (0 bytes for an unskinned mesh).
  VkDeviceSize jointBytes() const { return skinned() ? 16 + VkDeviceSize(skinJoints) * 64 : 0; }

  explicit Shared(GpuMesh mesh) : base(std::move(mesh)) {}
  void checkDevice(const MorphMesh& mesh);
  void upload(const MorphMesh& mesh);
  detail::EncodedDeltas planRecords(const MorphMesh& mesh);
  detail::EncodedDeltas encodeRecords(const MorphMesh& mesh, VkDeviceSize segmentBytes, double denseAbove) const;
  void bindBase();
  void createPipelines();
  // The compact pass; `denseRows`: it lists dense rows apart (some member has them).
  vk::Pipeline createCompact(bool denseRows) const;
  // The accumulate pass; `records`: how it reads them (accumulatePassFor); `denseRows`: with the
  // dense pass (some member has dense rows); `packed`: with the packed records' decoder (some
  // member has them).
  vk::Pipeline createAccumulate(SparsePass records, bool denseRows, bool packed) const;
  // The records span several segments, or one larger than a texel view: `accumulate` reads storage.
  bool recordsSpanSegments() const { return !texelRecords; }
  bool texelRecords = true;     // one segment within one texel view (firstSegmentTexels reads it)
  VkDeviceSize texelBytes = 0;  // the most bytes one texel view holds (a batch's merged copy too)
};

// A batch member's region of a shared buffer: a multiple of the state slot, which is at least
// every device's offset alignment (morph_batch.cpp lays them out, batch_rule.cpp plans by them).
constexpr VkDeviceSize kRegionAlignment = SM_STATE_SLOT_BYTES;
inline VkDeviceSize alignRegion(VkDeviceSize bytes) {
  return std::max<VkDeviceSize>((bytes + kRegionAlignment - 1) / kRegionAlignment * kRegionAlignment, kRegionAlignment);
}

// A member's accumulator region: a multiple of the region alignment and, in the 32-bit builds,
// of the 12-byte sum too (768 bytes), so that its first sum has a whole index (accumBase).
inline VkDeviceSize accumulatorRegion(const MorphEvaluator::Shared& mesh) {
  const VkDeviceSize bytes = VkDeviceSize(mesh.vertexCount) * mesh.accumulatorStride() * mesh.accumulatorWordBytes();
  const VkDeviceSize unit = mesh.accumulatorWordBytes() == 8 ? kRegionAlignment : 3 * kRegionAlignment;
  return std::max<VkDeviceSize>((bytes + unit - 1) / unit * unit, unit);
}

// The 32-bit builds' allocation counter (morph_compact.comp): the range index above the low
// `bits` that count workgroups; a batch's members' workgroups together must stay below 2^bits.
inline std::uint32_t rangeWorkgroupBits(std::size_t members) {
  std::uint32_t rangeBits = 1;
  while (rangeBits < 31 && (std::uint64_t(1) << rangeBits) < members) ++rangeBits;
  return 32 - rangeBits;
}
inline bool workgroupsFitCounter(const MorphEvaluator::Shared& mesh, std::uint64_t workgroups, std::size_t members) {
  return mesh.kernels == SparseKernels::Int64 || workgroups < (std::uint64_t(1) << rangeWorkgroupBits(members));
}

namespace detail {
void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                   VkPipelineStageFlags dstStage, VkAccessFlags dstAccess);
}  // namespace detail

}  // namespace sparsemorph
