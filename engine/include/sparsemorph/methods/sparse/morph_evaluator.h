#pragma once
// The GPU-driven sparse morph evaluator.
//
// MorphEvaluator holds what one mesh shares between all its instances: the quantized sparse
// deltas, the target table, the base vertices and the pipelines. MorphInstance holds one set of
// weights and its results (a character in a crowd, or one frame in flight). Per evaluation,
// MorphInstance::record() puts into the caller's command buffer:
//   1. compact (one workgroup): weights -> active-target list + indirect dispatch arguments
//   2. fill of the accumulator, then accumulate via vkCmdDispatchIndirect over active deltas only
//   3. optionally finalize: base + accumulated deltas -> morphed vertex buffer, then skinned by
//      the instance's joint matrices where the mesh has a skin (EvaluatorOptions::skin)
// The CPU does no per-target work per frame, and the result is bit-identical on every run.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <vulkan/vulkan.h>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "sparsemorph/morph/gpu_mesh.h"
#include "sparsemorph/morph/morph_mesh.h"
#include "sparsemorph/morph/skin_weights.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

// How the delta records are stored (EvaluatorOptions::records).
enum class RecordEncoding {
  DeviceDefault,  // packed on GPUs, plain on CPU devices (benchmarks/RESULTS.md, "Packed records"),
                  // and packed wherever plain would not fit the bindings
  Plain,          // 16 bytes a record (32 with tangents)
  Packed,         // batches of 64 at the bits each needs (shaders/morph_interface.h), lossless
};

// Which build of the evaluator's passes runs (EvaluatorOptions::kernels; shaders/methods/sparse/
// sparse_variant.glsl). Every one gives the same integer sums and so the same vertices bit for bit.
enum class SparseKernels {
  DeviceDefault,  // Int64 where the device has (and enabled) shaderInt64, shaderBufferInt64Atomics
                  // and subgroup arithmetic; else Int32 where it has subgroup arithmetic; else Basic
  Int64,          // one 64-bit atomic a sum (three 21-bit fields): the fewest atomics
  Int32,          // three 32-bit atomics a sum, a component a word: no 64-bit integers at all
  Basic,          // Int32 with no subgroup arithmetic (compact's scans in shared memory); plain records
};
// "int64", "int32" or "basic": what `--info` and morphbench print.
const char* sparseKernelsName(SparseKernels kernels);

// The sparse method's settings (`sparse:threshold=...,segment-bytes=...,workgroups=...,staging=1,dense-above=...,
// records=...,kernels=...` through createMorph), for an evaluator made directly.
struct EvaluatorOptions {
  float weightThreshold = 0.0f;       // a target is active when |weight| > threshold
  // Per delta binding; 0: the device's maxStorageBufferRange. Lower for a driver whose stated
  // range is more than it handles well (the tests use it to spread deltas over segments).
  VkDeviceSize maxSegmentBytes = 0;
  // A staging copy even where memory is host-visible: device-local host-visible memory (BAR) is
  // written over the bus at a fraction of a copy's speed on some systems.
  bool uploadThroughStaging = false;
  // Workgroups per dispatch row of the accumulate pass; more spill into Y. 0: the device's
  // maxComputeWorkGroupCount[0] (the tests lower it to exercise the spill path).
  std::uint32_t maxWorkgroupsX = 0;
  // Targets that move more than this share of the vertices are dense rows, summed per vertex
  // with one atomic for all of them (morph_interface.h, TargetInfo); 1: none. Below 0: the
  // crossover measured for the device's type (benchmarks/RESULTS.md).
  double denseAbove = -1.0;
  // Packed: records in batches of 64 at the bits each 16 of them need (shaders/morph_interface.h,
  // "packed records"), decoded in the accumulate pass: the same sums bit for bit in 40-80% of the
  // memory, for a decode (a subgroup scan a batch, bit arithmetic per entry) that costs lavapipe
  // several times the pass's time (benchmarks/RESULTS.md, "Packed records").
  // A mesh with tangents keeps 32-byte records either way.
  RecordEncoding records = RecordEncoding::DeviceDefault;
  // The passes' build; one the device lacks a feature for is refused by name. Basic stores plain
  // records (the packed decoder is a subgroup scan).
  SparseKernels kernels = SparseKernels::DeviceDefault;
  // A skinned mesh's joint influences, for the constructor that uploads its own GpuMesh (the
  // other takes the GpuMesh's). The finalize pass skins each instance whose joint matrices were
  // set (setJointMatrices) after the morph, as glTF orders it: position, normal and tangent. The
  // accumulator, and so a renderer's fused path, stays unskinned.
  const SkinWeights* skin = nullptr;
};

struct MorphStateInfo;     // what the compact pass decided: read back by the tests' SparseInspection
struct SparseInspection;

struct RecordOptions {
  bool finalize = true;  // write outputVertexBuffer(); off when a vertex shader adds the deltas
  bool skin = true;      // finalize skins the instances whose joints were set; off: the morph alone
  // Who reads the results after record(); a barrier from the morph passes to these is recorded.
  // The renderer's vertex stage reads MorphState as a uniform block: UNIFORM_READ, which
  // SHADER_READ does not cover (it covers storage and sampled reads).
  VkPipelineStageFlags dstStageMask = VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT |
                                      VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  VkAccessFlags dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_SHADER_READ_BIT |
                                VK_ACCESS_UNIFORM_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT;
};

// Bytes of one plain sparse delta record on the GPU: 16, or 32 for a mesh with tangents.
std::uint32_t deltaRecordBytes(const MorphMesh& mesh);

struct EvaluatorMemory {
  VkDeviceSize deltaBytes = 0;  // all delta records (deltaRecordBytes() each, or packed)
  VkDeviceSize targetTableBytes = 0;
  VkDeviceSize baseBytes = 0;
  VkDeviceSize skinBytes = 0;      // the joint influences of a skinned mesh
  VkDeviceSize instanceBytes = 0;  // per instance: weights, active list, state, accumulator, output, joints
  std::uint32_t segments = 0;      // delta bindings in use
  VkDeviceSize segmentLimit = 0;   // bytes per binding
  std::uint64_t storedDeltas = 0;  // delta records uploaded
  std::uint64_t zeroDeltas = 0;    // deltas not stored: every component quantizes to 0 (delta_pruning.h)
  std::uint32_t denseTargets = 0;  // targets stored as dense rows (EvaluatorOptions::denseAbove)
  std::uint32_t sparseTargets = 0; // targets stored as sparse records (one that moves nothing is neither)
  std::uint64_t denseRecords = 0;  // their records, of storedDeltas (zero where a row's vertex does not move)
  bool packed = false;             // the records are packed batches (EvaluatorOptions::records)
  VkDeviceSize denseBytes = 0;     // the dense rows' share of deltaBytes
  VkDeviceSize sparseBytes = 0;    // the sparse records' (the rest is the segments' tails)
  SparseKernels kernels = SparseKernels::Int64;  // the build that runs (never DeviceDefault)
};

// What the evaluator's shaders need enabled on the device (checked by both constructors): the
// least, that of SparseKernels::Basic; each build's own through the second.
DeviceFeatures evaluatorFeatures();
DeviceFeatures evaluatorFeatures(SparseKernels kernels);
// The build DeviceDefault picks on `device` (the fastest whose features it has).
SparseKernels defaultSparseKernels(const GpuDevice& device);

class MorphInstance;

class MorphEvaluator {
 public:
  // Validates the mesh, checks the device (features, limits, memory) and uploads. Throws Error
  // naming the mesh and the limit on any problem; nothing is half-created. The first uploads the
  // mesh's base as a GpuMesh of its own (with options.skin); the second builds on `base`, the
  // same mesh's GpuMesh, which it keeps alive, and skins with its influences.
  MorphEvaluator(const GpuDevice& device, const MorphMesh& mesh, const EvaluatorOptions& options = {});
  MorphEvaluator(const GpuMesh& base, const MorphMesh& mesh, const EvaluatorOptions& options = {});
  ~MorphEvaluator();
  MorphEvaluator(MorphEvaluator&&) noexcept;
  MorphEvaluator& operator=(MorphEvaluator&&) noexcept;

  MorphInstance createInstance() const;

  std::uint32_t vertexCount() const;
  std::uint32_t targetCount() const;
  // The joints a skinned mesh's influences name (its largest joint + 1); 0 without a skin.
  std::uint32_t skinJointCount() const;
  VkBuffer baseVertexBuffer() const;  // MorphVertex[vertexCount], vertex + storage usage
  VkBuffer indexBuffer() const;       // uint32 triangle indices, or VK_NULL_HANDLE (non-indexed)
  std::uint32_t indexCount() const;   // 0 for a non-indexed mesh
  VkBuffer uvBuffer() const;          // vec2 per vertex (TEXCOORD_0), or VK_NULL_HANDLE
  EvaluatorMemory memory() const;
  MeshGeometry geometry() const;
  const GpuMesh& gpuMesh() const;  // the base it evaluates on

  struct Shared;

 private:
  friend class MorphBatch;
  std::shared_ptr<Shared> shared_;
};

class MorphInstance {
 public:
  ~MorphInstance();
  MorphInstance(MorphInstance&&) noexcept;
  MorphInstance& operator=(MorphInstance&&) noexcept;

  // Copies the weights into the instance's host-visible buffer; they take effect in evaluations
  // submitted afterwards. Throws when the count differs from the target count or a weight is
  // NaN/Inf. The previous evaluation of this instance must have finished on the GPU.
  void setWeights(std::span<const float> weights);

  // The instance's weight buffer itself (host-visible, coherent), for engines that write weights
  // straight from their animation system with no per-target CPU pass. Unchecked: the compact pass
  // treats NaN/Inf as zero. Same rule as setWeights about the previous evaluation.
  std::span<float> mappedWeights();

  // True when the weights last given to setWeights() activate no target (every |w| at or below
  // the threshold, or on targets with no stored delta): the evaluation would add nothing, and a
  // renderer may draw the base and skip record() (the sparse method does; a frame then costs
  // what an unmorphed one does). False after mappedWeights(): the host no longer knows them.
  // record() itself always evaluates, so the accumulator and state stay valid for own shaders.
  bool idle() const;

  // A skinned mesh's joint matrices (world space: glTF's world(joint) * inverseBindMatrix; at
  // least skinJointCount() of them, the rest ignored), copied for the finalize pass. Throws when
  // the mesh has no skin, there are too few, or one is not finite. Until the first call the
  // finalize pass does not skin. Same rule as setWeights about the previous evaluation.
  void setJointMatrices(std::span<const glm::mat4> joints);
  bool skinned() const;  // joints were set: a finalizing record() skins

  // Records one evaluation. Everything it writes is made visible to options.dstStageMask.
  void record(VkCommandBuffer cmd, const RecordOptions& options = {}) const;

  VkBuffer outputVertexBuffer() const;  // MorphVertex[vertexCount], after a finalizing record()
  // stride * vertexCount sums (position, normal and, for meshes with tangents, tangent): a uint64
  // each (three 21-bit fields), or three uint32 each in the 32-bit builds (memory().kernels)
  VkBuffer accumulatorBuffer() const;
  std::uint32_t accumulatorStride() const;  // 2, or 3 for meshes with tangents
  // vec4[vertexCount]: morphed tangent (xyz renormalized, w kept); VK_NULL_HANDLE without tangents
  VkBuffer outputTangentBuffer() const;
  VkBuffer stateBuffer() const;         // MorphState: positionUnit/normalUnit decode the sums

  // Blocking read-backs through GpuDevice::queue, for tests and tools. The evaluation must have
  // completed (e.g. after Context::submitAndWait).
  std::vector<MorphVertex> readOutput() const;
  std::vector<glm::vec4> readOutputTangents() const;  // empty for meshes without tangents

 private:
  friend class MorphEvaluator;
  friend struct SparseInspection;
  std::vector<std::uint64_t> readAccumulator() const;
  MorphStateInfo readState() const;
  struct Impl;
  explicit MorphInstance(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparsemorph
