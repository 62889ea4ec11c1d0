#include "util/text_format.h"
#include "sparsemorph/methods/sparse/morph_evaluator.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "morph/delta_encoding.h"
#include "morph/target_encoding.h"
#include "methods/sparse/evaluator_shared.h"
#include "methods/sparse/morph_state_info.h"
#include "sparsemorph/methods/sparse/morph_batch.h"
#include "vulkan/gpu_buffer.h"
#include "morph_interface.h"
#include "sparsemorph/error.h"
#include "sparsemorph/vulkan/device_info.h"
#include "vulkan/vk_check.h"
#include "vulkan/vk_objects.h"
#include "morph/weights_check.h"

// SPIR-V compiled from shaders/ at build time (cmake/EmbedShaders.cmake).
#include "morph_accumulate.comp.basic.spv.h"
#include "morph_accumulate.comp.int32.spv.h"
#include "morph_accumulate.comp.spv.h"
#include "morph_accumulate_packed.comp.int32.spv.h"
#include "morph_accumulate_packed.comp.spv.h"
#include "morph_compact.comp.basic.spv.h"
#include "morph_compact.comp.int32.spv.h"
#include "morph_compact.comp.spv.h"
#include "morph_finalize.comp.int32.spv.h"
#include "morph_finalize.comp.spv.h"
#include "morph_accumulate.comp.basic.storage.spv.h"
#include "morph_accumulate.comp.int32.storage.spv.h"
#include "morph_accumulate.comp.storage.spv.h"
#include "morph_accumulate_packed.comp.int32.storage.spv.h"
#include "morph_accumulate_packed.comp.storage.spv.h"
#include "morph_finalize.comp.full.spv.h"
#include "morph_finalize.comp.int32.tangents.spv.h"
#include "morph_finalize.comp.tangents.spv.h"
#include "morph_finalize.comp.int32.skin.spv.h"
#include "morph_finalize.comp.int32.tangents.skin.spv.h"
#include "morph_finalize.comp.skin.spv.h"
#include "morph_finalize.comp.tangents.skin.spv.h"
#include "morph_accumulate.comp.basic.storage.one.spv.h"
#include "morph_accumulate.comp.int32.storage.one.spv.h"
#include "morph_accumulate.comp.storage.one.spv.h"
#include "morph_accumulate_packed.comp.int32.storage.one.spv.h"
#include "morph_accumulate_packed.comp.storage.one.spv.h"
#include "morph_finalize.comp.int32.full.spv.h"

namespace sparsemorph {
namespace {

// Specialization constants SM_SPEC_TANGENTS, SM_SPEC_SKINNED, SM_SPEC_DENSE_ROWS,
// SM_SPEC_PACKED_RECORDS and SM_SPEC_PACKED_RUN (shaders that do not declare one ignore it).
vk::Pipeline createComputePipeline(const GpuDevice& device, VkPipelineLayout layout, std::span<const std::uint32_t> spirv,
                                   bool tangents, bool skinned = false, bool denseRows = false, bool packed = false,
                                   std::uint32_t packedRun = 1, const ComputeSubgroupSize& subgroups = {}) {
  const std::uint32_t values[5] = {tangents, skinned, denseRows, packed, packedRun};
  constexpr std::uint32_t b = sizeof(std::uint32_t);  // a VkBool32 or a uint
  const VkSpecializationMapEntry entries[5] = {{SM_SPEC_TANGENTS, 0, b},
                                               {SM_SPEC_SKINNED, b, b},
                                               {SM_SPEC_DENSE_ROWS, 2 * b, b},
                                               {SM_SPEC_PACKED_RECORDS, 3 * b, b},
                                               {SM_SPEC_PACKED_RUN, 4 * b, b}};
  const VkSpecializationInfo specialization{5, entries, sizeof values, values};
  return vk::createComputePipeline(device, layout, spirv, &specialization, subgroups);
}


// Packed records by default on GPUs only: on lavapipe (AMD EPYC) their decode made the
// accumulate pass several times slower (benchmarks/RESULTS.md, "Packed records"): a CPU reads
// 16-byte records from its caches at little cost, where unpacking seven bit fields an entry runs
// as 8-wide vector code. On a GPU the pass is bound by memory traffic, which packing cuts to a
// third to a half, and the arithmetic is cheap; not measured here (no GPU was at hand):
// benchmarks/gpu_check.sh compares both.
bool packedRecordsOn(RecordEncoding choice, VkPhysicalDeviceType type) {
  if (choice == RecordEncoding::DeviceDefault) return type != VK_PHYSICAL_DEVICE_TYPE_CPU;
  return choice == RecordEncoding::Packed;
}

// The module of a pass in the build `k` (shaders/CMakeLists.txt compiles each variant).
std::span<const std::uint32_t> compactModule(SparseKernels k) {
  return k == SparseKernels::Basic ? std::span<const std::uint32_t>(k_morph_compact_comp_basic_spv)
         : k == SparseKernels::Int32 ? std::span<const std::uint32_t>(k_morph_compact_comp_int32_spv)
                                     : std::span<const std::uint32_t>(k_morph_compact_comp_spv);
}
// With the packed records' decoder only where some member is packed: a module that carries it
// ran SwiftShader's plain records 1.7x slower, unused (accumulate_pass.glsl). `records`: the
// build that reads one texel view, the storage segments, or one storage segment (declaring only that).
std::span<const std::uint32_t> accumulateModule(SparseKernels k, bool packed, SparsePass records) {
  using Module = std::span<const std::uint32_t>;
  const bool one = records == SparsePass::AccumulateOneSegment, storage = records == SparsePass::AccumulateStorage;
  const auto pick = [&](Module texels, Module segments, Module single) { return one ? single : storage ? segments : texels; };
  if (packed && k == SparseKernels::Int32) {
    return pick(k_morph_accumulate_packed_comp_int32_spv, k_morph_accumulate_packed_comp_int32_storage_spv,
                k_morph_accumulate_packed_comp_int32_storage_one_spv);
  }
  if (packed) {
    return pick(k_morph_accumulate_packed_comp_spv, k_morph_accumulate_packed_comp_storage_spv,
                k_morph_accumulate_packed_comp_storage_one_spv);
  }
  if (k == SparseKernels::Basic) {
    return pick(k_morph_accumulate_comp_basic_spv, k_morph_accumulate_comp_basic_storage_spv,
                k_morph_accumulate_comp_basic_storage_one_spv);
  }
  if (k == SparseKernels::Int32) {
    return pick(k_morph_accumulate_comp_int32_spv, k_morph_accumulate_comp_int32_storage_spv,
                k_morph_accumulate_comp_int32_storage_one_spv);
  }
  return pick(k_morph_accumulate_comp_spv, k_morph_accumulate_comp_storage_spv, k_morph_accumulate_comp_storage_one_spv);
}
// The build of each finalize pass (morph_finalize.comp).
std::span<const std::uint32_t> finalizeModule(SparseKernels k, SparsePass pass) {
  using Module = std::span<const std::uint32_t>;
  const bool wide = k == SparseKernels::Int64;
  if (pass == SparsePass::FinalizeFull) return wide ? Module(k_morph_finalize_comp_full_spv) : Module(k_morph_finalize_comp_int32_full_spv);
  if (pass == SparsePass::FinalizeTangents) {
    return wide ? Module(k_morph_finalize_comp_tangents_spv) : Module(k_morph_finalize_comp_int32_tangents_spv);
  }
  if (pass == SparsePass::FinalizeSkinned) return wide ? Module(k_morph_finalize_comp_skin_spv) : Module(k_morph_finalize_comp_int32_skin_spv);
  if (pass == SparsePass::FinalizeTangentsSkinned) {
    return wide ? Module(k_morph_finalize_comp_tangents_skin_spv) : Module(k_morph_finalize_comp_int32_tangents_skin_spv);
  }
  return wide ? Module(k_morph_finalize_comp_spv) : Module(k_morph_finalize_comp_int32_spv);
}

template <typename T>
std::span<const std::byte> bytesOf(const std::vector<T>& v) {
  return std::as_bytes(std::span<const T>(v));
}

}  // namespace

void MorphEvaluator::Shared::checkDevice(const MorphMesh& mesh) {
  const VkPhysicalDeviceProperties props = describeDevice(device).properties;
  limits = props.limits;
  deviceType = props.deviceType;
  const std::string where = name + " on '" + props.deviceName + "'";
  kernels = options.kernels == SparseKernels::DeviceDefault ? defaultSparseKernels(device) : options.kernels;
  requireFeatures(device, evaluatorFeatures(kernels),
                  where + ": the sparse evaluator's " + sparseKernelsName(kernels) + " build");
  requirePassFits(limits, SparsePass::Compact, where);  // the passes that depend on the mesh: createPipelines
  // The largest per-vertex binding is the finalized output (24 bytes a vertex).
  const std::uint64_t perVertex = std::uint64_t(mesh.vertexCount()) * sizeof(MorphVertex);
  if (perVertex > limits.maxStorageBufferRange) {
    throw Error(where + ": " + std::to_string(mesh.vertexCount()) + " vertices need " + util::formatBytes(perVertex) +
                " in one storage-buffer binding; the device's "
                "maxStorageBufferRange is " +
                util::formatBytes(limits.maxStorageBufferRange) + " (at most " +
                std::to_string(limits.maxStorageBufferRange / sizeof(MorphVertex)) + " vertices)");
  }
}

// By default, records that plain would not fit the bindings are packed instead (at about half
// the bytes or less, the same sums): a mesh is refused only where neither fits.
detail::EncodedDeltas MorphEvaluator::Shared::encodeRecords(const MorphMesh& mesh, VkDeviceSize segmentBytes,
                                                            double denseAbove) const {
  if (kernels == SparseKernels::Basic && options.records == RecordEncoding::Packed) {
    throw Error(name + ": packed records need subgroup arithmetic, which the basic build does without");
  }
  const bool packed = kernels != SparseKernels::Basic && packedRecordsOn(options.records, deviceType);
  try {
    return detail::encodeDeltas(mesh, segmentBytes, SM_MAX_SEGMENTS, denseAbove, packed);
  } catch (const Error&) {
    if (packed || options.records != RecordEncoding::DeviceDefault || !mesh.tangents.empty() ||
        kernels == SparseKernels::Basic) {
      throw;
    }
    try {
      return detail::encodeDeltas(mesh, segmentBytes, SM_MAX_SEGMENTS, denseAbove, true);
    } catch (const Error&) {
    }
    throw;  // the plain encoding's error, which names the limit
  }
}

// The records' encoding and segments, and whether accumulate reads them from one texel view.
detail::EncodedDeltas MorphEvaluator::Shared::planRecords(const MorphMesh& mesh) {
  // A segment is a storage-buffer binding and one allocation (maxMemoryAllocationSize: 2 GiB on an
  // RX 5700, 1 GiB on SwiftShader). Records that fit one texel view (maxTexelBufferElements: 2^27
  // on lavapipe, 65,536 on SwiftShader and in the spec's minimum) are one segment read as texels;
  // others are laid out for storage bindings alone, which the spec's minimum lets hold 128 MiB.
  VkDeviceSize segmentBytes = std::min<VkDeviceSize>(limits.maxStorageBufferRange, describeDevice(device).maxMemoryAllocationSize);
  if (options.maxSegmentBytes) segmentBytes = std::min(segmentBytes, options.maxSegmentBytes);
  segmentBytes -= segmentBytes % 32;
  if (segmentBytes < 32) throw Error(name + ": maxSegmentBytes must be at least 32");
  memory.segmentLimit = segmentBytes;
  texelBytes = std::min<VkDeviceSize>(segmentBytes, VkDeviceSize(limits.maxTexelBufferElements) * 16);
  texelBytes -= texelBytes % 32;
  const double denseAbove = options.denseAbove >= 0.0 ? options.denseAbove : detail::defaultDenseAbove(deviceType);
  detail::EncodedDeltas encoded = encodeRecords(mesh, segmentBytes, denseAbove);
  if (texelBytes < segmentBytes && encoded.segments.size() == 1 && encoded.segments[0].size() * 4 > texelBytes &&
      passFits(limits, SparsePass::AccumulateStorage)) {
    try {  // one view's worth in several segments, where that fits the bindings, the same encoding
      encoded = detail::encodeDeltas(mesh, texelBytes, SM_MAX_SEGMENTS, denseAbove, encoded.packed);
    } catch (const Error&) {
    }
  }
  texelRecords = encoded.segments.size() <= 1 &&
                 (encoded.segments.empty() || encoded.segments[0].size() * 4 <= texelBytes);
  // Where the device cannot bind the storage segments (4 storage buffers a stage), plain records
  // past one view are packed into it where they fit (the same sums, half the bytes or less).
  if (!texelRecords && !encoded.packed && !passFits(limits, accumulatePassFor(true, encoded.segments.size())) &&
      options.records == RecordEncoding::DeviceDefault && mesh.tangents.empty() && kernels != SparseKernels::Basic) {
    try {
      detail::EncodedDeltas packed = detail::encodeDeltas(mesh, texelBytes, 1, denseAbove, true);
      if (packed.segments.size() == 1) encoded = std::move(packed), texelRecords = true;
    } catch (const Error&) {
    }
  }
  return encoded;
}

void MorphEvaluator::Shared::upload(const MorphMesh& mesh) {
  const detail::EncodedDeltas encoded = planRecords(mesh);
  const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  // Texel reads, and copies into a batch's merged records (morph_batch.cpp).
  const VkBufferUsageFlags records =
      storage | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
  const bool staging = options.uploadThroughStaging;
  for (const gpu::TargetInfo& info : encoded.targets) storedDeltas.push_back(info.deltaCount);
  table = encoded.targets;
  std::vector<gpu::TargetInfo> uploaded = table;
  if (uploaded.empty()) uploaded.emplace_back();  // no zero-sized bindings
  targetTable = vk::GpuBuffer(device, uploaded.size() * sizeof(gpu::TargetInfo), storage | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT,
                              vk::MemoryUse::DeviceLocal, name + " target table");
  targetTable.upload(bytesOf(uploaded), staging);
  targetTexels = vk::createBufferView(device, targetTable, VK_FORMAT_R32G32B32A32_UINT);

  for (std::size_t s = 0; s < encoded.segments.size(); ++s) {
    const auto& words = encoded.segments[s];
    // A segment whose targets all quantized to zero holds no words: a placeholder keeps it bindable.
    segments.emplace_back(device, std::max<VkDeviceSize>(words.size() * sizeof(std::uint32_t), 16), records,
                          vk::MemoryUse::DeviceLocal, name + " delta segment " + std::to_string(s));
    if (!words.empty()) segments.back().upload(bytesOf(words), staging);
    memory.deltaBytes += words.size() * sizeof(std::uint32_t);
  }
  if (segments.empty()) {
    segments.emplace_back(device, 16, records, vk::MemoryUse::DeviceLocal, name + " empty delta segment");
  }
  // Bound where records are read as storage too (every descriptor must be valid), read only where
  // they are one view's worth.
  firstSegmentTexels = vk::createBufferView(device, segments[0], VK_FORMAT_R32G32B32A32_UINT,
                                            std::min<VkDeviceSize>(segments[0].size(), texelBytes));
  memory.targetTableBytes = targetTable.size();
  memory.baseBytes = VkDeviceSize(vertexCount) * (sizeof(MorphVertex) + (tangents ? sizeof(glm::vec4) : 0));
  memory.segments = static_cast<std::uint32_t>(encoded.segments.size());
  memory.zeroDeltas = encoded.zeroDeltas;
  memory.denseTargets = encoded.denseTargets;
  memory.sparseTargets = static_cast<std::uint32_t>(
      std::count_if(table.begin(), table.end(), [](const gpu::TargetInfo& i) { return i.deltaCount > 0 && !i.dense; }));
  memory.denseRecords = encoded.denseRecords;
  memory.storedDeltas = encoded.storedDeltas;
  memory.packed = encoded.packed;
  memory.denseBytes = encoded.denseBytes;
  memory.sparseBytes = encoded.sparseBytes;
  memory.kernels = kernels;
  // The most accumulate workgroups one member can take (every target active, dense rows through
  // the sparse workgroups or the dense pass, whichever is more): the 32-bit range counter's bound.
  maxWorkgroups = (std::uint64_t(vertexCount) + SM_DELTAS_PER_WORKGROUP - 1) / SM_DELTAS_PER_WORKGROUP;
  for (const gpu::TargetInfo& info : table) {
    maxWorkgroups += (std::uint64_t(info.deltaCount) + SM_DELTAS_PER_WORKGROUP - 1) / SM_DELTAS_PER_WORKGROUP;
  }
  const std::uint64_t t = std::max<std::uint32_t>(targetCount(), 1);
  // What a batch of one allocates (morph_batch.cpp): per-vertex regions rounded to 256 bytes.
  const auto region = [](std::uint64_t bytes) { return std::max<std::uint64_t>((bytes + 255) / 256 * 256, 256); };
  memory.instanceBytes = t * sizeof(float) + t * sizeof(gpu::ActiveTarget) + SM_STATE_SLOT_BYTES +
                         SM_RANGES_HEADER_BYTES + sizeof(gpu::WorkRange) + sizeof(gpu::BatchMember) +
                         region(std::uint64_t(vertexCount) * accumulatorStride() * accumulatorWordBytes()) +
                         region(std::uint64_t(vertexCount) * sizeof(MorphVertex)) +
                         (tangents ? region(std::uint64_t(vertexCount) * sizeof(glm::vec4)) : 16);
}

// The GpuMesh's buffers, or a placeholder where it has none: every binding is always valid.
void MorphEvaluator::Shared::bindBase() {
  placeholder = vk::GpuBuffer(device, 16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::DeviceLocal,
                              name + " placeholder");
  baseVertices = base.baseVertexBuffer();
  baseTangents = base.hasTangents() ? base.baseTangentBuffer() : placeholder.get();
  influences = base.skinBuffer() ? base.skinBuffer() : placeholder.get();
  influencesPerVertex = base.skinInfluences();
  skinJoints = base.skinJointCount();
  memory.skinBytes = base.skinBuffer() ? VkDeviceSize(influencesPerVertex) * 8 * vertexCount : 0;
  memory.instanceBytes += (jointBytes() + 255) / 256 * 256;
}

void MorphEvaluator::Shared::createPipelines() {
  const std::string where = name + " on '" + describeDevice(device).properties.deviceName + "'";
  requirePassFits(limits, accumulatePass(), where);
  finalizePasses = planFinalizePasses();
  const std::vector<SparsePass>& finals = finalizePasses;
  for (SparsePass pass : finals) requirePassFits(limits, pass, where);
  for (std::size_t p = 0; p < kSparsePassKinds; ++p) layouts[p] = createPassLayout(device.device, SparsePass(p));

  compact = createCompact(memory.denseTargets > 0);
  accumulate = createAccumulate(accumulatePass(), memory.denseTargets > 0, memory.packed);
  finalize = createComputePipeline(device, layout(finals[0]).pipeline.get(), finalizeModule(kernels, finals[0]),
                                   tangents, skinned());
  if (finals.size() > 1) {
    finalizeTangents = createComputePipeline(device, layout(finals[1]).pipeline.get(), finalizeModule(kernels, finals[1]),
                                             tangents, skinned());
  }
}

vk::Pipeline MorphEvaluator::Shared::createCompact(bool denseRows) const {
  // One subgroup wide (morph_compact.comp): the device's subgroup size, within the shader's bounds,
  // and at least 8: a 4-wide device (SwiftShader) runs two subgroups, combined through shared
  // memory (the path a GPU that splits the workgroup takes; the SwiftShader tests run it). The
  // basic build's shared-memory tree wants a power of two: 64, within the spec's minimum
  // maxComputeWorkGroupInvocations (128).
  const std::uint32_t width =
      kernels == SparseKernels::Basic
          ? 64u
          : std::clamp<std::uint32_t>(describeDevice(device).subgroup.subgroupSize, 8, SM_COMPACT_MAX_WG_SIZE);
  const std::uint32_t values[2] = {width, denseRows ? 1u : 0u};
  const VkSpecializationMapEntry entries[2] = {{SM_SPEC_COMPACT_WG_SIZE, 0, 4}, {SM_SPEC_DENSE_ROWS, 4, 4}};
  const VkSpecializationInfo spec{2, entries, sizeof values, values};
  // The size its scans are written for, in whole subgroups, where the device can be asked.
  const ComputeSubgroupSize subgroups = kernels == SparseKernels::Basic ? ComputeSubgroupSize{} : computeSubgroupSize(device, width);
  return vk::createComputePipeline(device, layout(SparsePass::Compact).pipeline.get(), compactModule(kernels), &spec, subgroups);
}

vk::Pipeline MorphEvaluator::Shared::createAccumulate(SparsePass records, bool denseRows, bool packed) const {
  // A packed batch's run per invocation: 64 entries over the subgroup (packed_records.glsl), by
  // the size the device states (through its profile: a subgroup that runs fewer invocations than
  // stated decodes the rest of its runs in chunks, which the profiles' runs on lavapipe exercise).
  const std::uint32_t subgroup = std::max<std::uint32_t>(describeDevice(device).subgroup.subgroupSize, 1);
  const std::uint32_t run = std::clamp<std::uint32_t>(SM_PACKED_BATCH / subgroup, 1, 16);
  // The packed decoder's runs are sized for the stated subgroup: ask for it (and whole subgroups)
  // where the device can be (Intel may otherwise compile 8 or 16 wide where it states 32).
  return createComputePipeline(device, layout(records).pipeline.get(), accumulateModule(kernels, packed, records), tangents, false, denseRows, packed, run,
                               computeSubgroupSize(device, SM_ACCUMULATE_WG_SIZE));
}

// A MorphInstance is a batch of one: its state slot 0 is both the batch's dispatch and its own.
struct MorphInstance::Impl {
  MorphBatch batch;
};

void detail::memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                           VkPipelineStageFlags dstStage, VkAccessFlags dstAccess) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, srcAccess, dstAccess};
  vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

// ---- MorphEvaluator ---------------------------------------------------------------------------

std::uint32_t deltaRecordBytes(const MorphMesh& mesh) {
  return mesh.tangents.empty() ? SM_RECORD_BYTES : SM_TANGENT_RECORD_BYTES;
}

DeviceFeatures evaluatorFeatures() { return evaluatorFeatures(SparseKernels::Basic); }

DeviceFeatures evaluatorFeatures(SparseKernels kernels) {
  switch (kernels) {
    case SparseKernels::Basic:
      return {.storageBufferArrayDynamicIndexing = true};
    case SparseKernels::Int32:
      return {.storageBufferArrayDynamicIndexing = true, .subgroupArithmetic = true};
    default:
      return {.shaderInt64 = true,
              .storageBufferArrayDynamicIndexing = true,
              .shaderBufferInt64Atomics = true,
              .subgroupArithmetic = true};
  }
}

// Int64 where it runs: one atomic a sum instead of three (on lavapipe the 64-bit build measured
// faster, benchmarks/RESULTS.md, "Without 64-bit integers").
SparseKernels defaultSparseKernels(const GpuDevice& device) {
  for (SparseKernels k : {SparseKernels::Int64, SparseKernels::Int32}) {
    if (missingFeatures(device, evaluatorFeatures(k)).empty()) return k;
  }
  return SparseKernels::Basic;
}

const char* sparseKernelsName(SparseKernels kernels) {
  switch (kernels) {
    case SparseKernels::Int64: return "int64";
    case SparseKernels::Int32: return "int32";
    case SparseKernels::Basic: return "basic";
    default: return "default";
  }
}

namespace {
std::string checkedName(const MorphMesh& mesh, const EvaluatorOptions& options) {
  std::string name = mesh.name.empty() ? std::string("mesh") : mesh.name;
  if (!(options.weightThreshold >= 0.0f) || !std::isfinite(options.weightThreshold)) {
    throw Error(name + ": the weight threshold must be finite and >= 0");
  }
  return name;
}

// The device first: a device without the evaluator's features gets that error, not a base upload.
GpuMesh ownBase(const GpuDevice& device, const MorphMesh& mesh, const EvaluatorOptions& options) {
  const SparseKernels k = options.kernels == SparseKernels::DeviceDefault ? defaultSparseKernels(device) : options.kernels;
  requireFeatures(device, evaluatorFeatures(k),
                  checkedName(mesh, options) + ": the sparse evaluator's " + sparseKernelsName(k) + " build");
  return GpuMesh(device, mesh, {.skin = options.skin, .uploadThroughStaging = options.uploadThroughStaging});
}
}  // namespace

MorphEvaluator::MorphEvaluator(const GpuDevice& device, const MorphMesh& mesh, const EvaluatorOptions& options)
    : MorphEvaluator(ownBase(device, mesh, options), mesh, options) {}

MorphEvaluator::MorphEvaluator(const GpuMesh& base, const MorphMesh& mesh, const EvaluatorOptions& options)
    : shared_(std::make_shared<Shared>(base)) {
  Shared& s = *shared_;
  s.name = checkedName(mesh, options);
  validate(mesh);
  if (mesh.vertexCount() != base.vertexCount() || mesh.targetCount() != base.targetCount() ||
      mesh.tangents.empty() == base.hasTangents()) {
    throw Error(s.name + ": the GpuMesh given to the evaluator was made from another mesh (" +
                std::to_string(base.vertexCount()) + " vertices, " + std::to_string(base.targetCount()) + " targets)");
  }
  s.device = base.device();
  s.options = options;
  s.vertexCount = mesh.vertexCount();
  s.tangents = !mesh.tangents.empty();
  s.targetNames.reserve(mesh.targets.size());
  for (const auto& t : mesh.targets) s.targetNames.push_back(t.name);
  s.options.skin = nullptr;  // the GpuMesh's influences are the skin
  s.checkDevice(mesh);
  s.upload(mesh);
  s.bindBase();
  s.createPipelines();
}

MorphEvaluator::~MorphEvaluator() = default;
MorphEvaluator::MorphEvaluator(MorphEvaluator&&) noexcept = default;
MorphEvaluator& MorphEvaluator::operator=(MorphEvaluator&&) noexcept = default;

MorphInstance MorphEvaluator::createInstance() const {
  const MorphEvaluator* self = this;
  // Braces: clang 14 has no parenthesized aggregate initialization (make_unique would need it).
  return MorphInstance(std::unique_ptr<MorphInstance::Impl>(new MorphInstance::Impl{MorphBatch(shared_->device, {&self, 1})}));
}
std::uint32_t MorphEvaluator::vertexCount() const { return shared_->vertexCount; }
std::uint32_t MorphEvaluator::targetCount() const { return shared_->targetCount(); }
std::uint32_t MorphEvaluator::skinJointCount() const { return shared_->skinJoints; }
VkBuffer MorphEvaluator::baseVertexBuffer() const { return shared_->baseVertices; }
VkBuffer MorphEvaluator::indexBuffer() const { return shared_->base.indexBuffer(); }
std::uint32_t MorphEvaluator::indexCount() const { return shared_->base.indexCount(); }
VkBuffer MorphEvaluator::uvBuffer() const { return shared_->base.uvBuffer(); }
EvaluatorMemory MorphEvaluator::memory() const { return shared_->memory; }
MeshGeometry MorphEvaluator::geometry() const { return shared_->base.geometry(); }
const GpuMesh& MorphEvaluator::gpuMesh() const { return shared_->base; }

MorphStateInfo describeState(const gpu::MorphState& s, std::span<const gpu::TargetInfo> table) {
  MorphStateInfo info;
  info.dispatch[0] = s.dispatchX;
  info.dispatch[1] = s.dispatchY;
  info.dispatch[2] = s.dispatchZ;
  info.activeCount = s.activeCount;
  info.workgroupCount = s.workgroupCount;
  info.activeDeltaCount = s.activeDeltaCount;
  info.positionUnit = s.positionUnit;
  info.normalUnit = s.normalUnit;
  info.tangentUnit = s.tangentUnit;
  for (const gpu::TargetInfo& t : table) info.targets.push_back({t.dense != 0, t.deltaCount, t.firstVertex});
  return info;
}

// ---- MorphInstance ----------------------------------------------------------------------------

MorphInstance::MorphInstance(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MorphInstance::~MorphInstance() = default;
MorphInstance::MorphInstance(MorphInstance&&) noexcept = default;
MorphInstance& MorphInstance::operator=(MorphInstance&&) noexcept = default;

void MorphInstance::setWeights(std::span<const float> weights) { impl_->batch.setWeights(0, weights); }
bool MorphInstance::idle() const { return impl_->batch.idle(0); }
void MorphInstance::setJointMatrices(std::span<const glm::mat4> joints) { impl_->batch.setJointMatrices(0, joints); }
bool MorphInstance::skinned() const { return impl_->batch.skinned(0); }
std::span<float> MorphInstance::mappedWeights() { return impl_->batch.mappedWeights(0); }
void MorphInstance::record(VkCommandBuffer cmd, const RecordOptions& options) const { impl_->batch.record(cmd, options); }
VkBuffer MorphInstance::outputVertexBuffer() const { return impl_->batch.outputVertexBuffer(); }
VkBuffer MorphInstance::accumulatorBuffer() const { return impl_->batch.accumulatorBuffer(); }
VkBuffer MorphInstance::stateBuffer() const { return impl_->batch.stateBuffer(); }
std::vector<MorphVertex> MorphInstance::readOutput() const { return impl_->batch.readOutput(0); }
std::vector<std::uint64_t> MorphInstance::readAccumulator() const { return impl_->batch.readAccumulator(0); }
std::vector<glm::vec4> MorphInstance::readOutputTangents() const { return impl_->batch.readOutputTangents(0); }
VkBuffer MorphInstance::outputTangentBuffer() const {
  return impl_->batch.accumulatorStride(0) == 3 ? impl_->batch.outputTangentBuffer() : VK_NULL_HANDLE;
}
std::uint32_t MorphInstance::accumulatorStride() const { return impl_->batch.accumulatorStride(0); }
MorphStateInfo MorphInstance::readState() const { return impl_->batch.readState(0); }

}  // namespace sparsemorph
