#pragma once
// Many evaluations in one: a crowd of instances of a mesh, every primitive of an asset, or both.
//
// A MorphBatch holds M members, each an instance of some evaluator's mesh with its own weights
// and results, and records ONE evaluation for all of them: one fill, one compaction dispatch (a
// workgroup per member) and one indirect accumulate dispatch over every member's active deltas,
// with the same barriers as a single MorphInstance. What a frame costs beyond the deltas then
// does not grow with the member count. Results are bit-identical to evaluating each member alone.
//
// Each member's results are regions of the batch's buffers: bind them at the offsets given
// (accumulatorOffset() as a vertex buffer offset, stateOffset() as a uniform-buffer offset; both
// are multiples of 256 bytes, which satisfies every device's alignment; accumulator regions are
// 768 bytes apart in the 32-bit builds).
//
// Limits (Error at construction): every evaluator on the same VkDevice and build (SparseKernels);
// in the 32-bit builds, the members' workgroups within the range counter; the distinct meshes' delta
// segments together at most SM_MAX_SEGMENTS (8) bindings (one per mesh below 128 MiB of deltas);
// at most maxComputeWorkGroupCount[0] members.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <vulkan/vulkan.h>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "sparsemorph/methods/sparse/morph_evaluator.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

struct BatchOptions {
  // The finalized vertices (24 bytes a vertex a member, and 16 more for tangents). A batch whose
  // members are only drawn fused (a vertex stage that adds the accumulator) does without:
  // record() with finalize and the output read-backs are then an Error.
  bool finalizedOutput = true;
};

class MorphBatch {
 public:
  // One member per entry, in order; an evaluator may appear any number of times. The evaluators
  // must outlive nothing: the batch keeps their shared data alive.
  MorphBatch(const GpuDevice& device, std::span<const MorphEvaluator* const> members, const BatchOptions& options = {});
  // The batch rule, the one the constructor enforces: how many of the leading `candidates` one
  // batch holds (at least one): their distinct meshes' delta segments within SM_MAX_SEGMENTS,
  // their accumulators within one storage-buffer binding, one compaction workgroup each within
  // maxComputeWorkGroupCount[0]. createMorphs("sparse", ...) cuts a crowd into batches by it.
  static std::size_t fittingMembers(std::span<const MorphEvaluator* const> candidates);
  ~MorphBatch();
  MorphBatch(MorphBatch&&) noexcept;
  MorphBatch& operator=(MorphBatch&&) noexcept;

  std::uint32_t memberCount() const;
  std::uint32_t vertexCount(std::uint32_t member) const;
  std::uint32_t targetCount(std::uint32_t member) const;

  // As MorphInstance::setWeights / mappedWeights / idle, for one member. Throws Error for a member
  // index out of range.
  void setWeights(std::uint32_t member, std::span<const float> weights);
  std::span<float> mappedWeights(std::uint32_t member);
  std::span<const float> weights(std::uint32_t member) const;  // as the next evaluation reads them
  bool idle(std::uint32_t member) const;
  bool idle() const;  // every member idle: record() would add nothing anywhere
  // As MorphInstance::setJointMatrices / skinned, for one member of a skinned mesh.
  void setJointMatrices(std::uint32_t member, std::span<const glm::mat4> joints);
  bool skinned(std::uint32_t member) const;

  // Records the evaluation of every member (always, like MorphInstance::record). Finalize, when
  // asked, runs one dispatch per member (the only part that grows with the member count).
  void record(VkCommandBuffer cmd, const RecordOptions& options = {}) const;

  // Per member: regions of shared buffers.
  // accumulatorStride(member) sums a vertex of accumulatorSumBytes() each: a uint64 (three 21-bit
  // fields) in the int64 build, three int32 step counts (x, y, z) in the 32-bit builds.
  VkBuffer accumulatorBuffer() const;
  VkDeviceSize accumulatorOffset(std::uint32_t member) const;
  std::uint32_t accumulatorStride(std::uint32_t member) const;  // 2, or 3 for meshes with tangents
  std::uint32_t accumulatorSumBytes() const;                     // 8, or 12 in the 32-bit builds
  SparseKernels kernels() const;                                  // the build every member runs
  VkBuffer stateBuffer() const;        // MorphState of each member, SM_STATE_SLOT_BYTES apart
  VkDeviceSize stateOffset(std::uint32_t member) const;
  VkBuffer outputVertexBuffer() const;  // MorphVertex per vertex, after a finalizing record(); VK_NULL_HANDLE without
  VkDeviceSize outputOffset(std::uint32_t member) const;
  VkBuffer outputTangentBuffer() const;  // vec4 per vertex of tangent meshes
  VkDeviceSize outputTangentOffset(std::uint32_t member) const;

  // Blocking read-backs of one member, for tests and tools (the evaluation must have completed).
  std::vector<MorphVertex> readOutput(std::uint32_t member) const;
  std::vector<glm::vec4> readOutputTangents(std::uint32_t member) const;  // empty without tangents

  // Device memory the batch allocates (weights, active lists, states, accumulators, outputs, joints).
  VkDeviceSize deviceBytes() const;

  struct Impl;

 private:
  friend struct SparseInspection;
  friend class MorphInstance;  // its read-backs are its one member's
  std::vector<std::uint64_t> readAccumulator(std::uint32_t member) const;
  MorphStateInfo readState(std::uint32_t member) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparsemorph
