#include "util/text_format.h"
#include "sparsemorph/morph/morph_evaluator.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "morph/delta_encoding.h"
#include "vulkan/gpu_buffer.h"
#include "morph_interface.h"
#include "sparsemorph/error.h"
#include "vulkan/vk_check.h"
#include "vulkan/vk_objects.h"
#include "morph/weights_check.h"

// SPIR-V compiled from shaders/ at build time (cmake/EmbedShaders.cmake).
#include "morph_accumulate.comp.spv.h"
#include "morph_compact.comp.spv.h"
#include "morph_finalize.comp.spv.h"

namespace sparsemorph {
namespace {

constexpr std::uint32_t kStorageBindings = SM_BINDING_COUNT - 1 + SM_MAX_SEGMENTS;

// `tangents` sets specialization constant SM_SPEC_TANGENTS (shaders that do not declare it ignore it).
vk::Pipeline createComputePipeline(VkDevice device, VkPipelineLayout layout, std::span<const std::uint32_t> spirv,
                                   bool tangents) {
  const VkBool32 value = tangents ? VK_TRUE : VK_FALSE;
  const VkSpecializationMapEntry entry{SM_SPEC_TANGENTS, 0, sizeof(VkBool32)};
  const VkSpecializationInfo specialization{1, &entry, sizeof value, &value};
  return vk::createComputePipeline(device, layout, spirv, &specialization);
}

void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags srcStage, VkAccessFlags srcAccess,
                   VkPipelineStageFlags dstStage, VkAccessFlags dstAccess) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, srcAccess, dstAccess};
  vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

template <typename T>
std::span<const std::byte> bytesOf(const std::vector<T>& v) {
  return std::as_bytes(std::span<const T>(v));
}

}  // namespace

struct MorphEvaluator::Shared {
  GpuDevice device{};
  EvaluatorOptions options{};
  std::string name;
  std::vector<std::string> targetNames;
  std::vector<std::uint32_t> storedDeltas;  // per target, the records uploaded
  std::uint32_t vertexCount = 0;
  bool tangents = false;  // the mesh has tangents: 32-byte records, three accumulator words
  VkPhysicalDeviceLimits limits{};
  EvaluatorMemory memory{};

  vk::GpuBuffer targetTable;
  vk::GpuBuffer baseVertices;
  vk::GpuBuffer baseTangents;  // vec4 per vertex, or a 16-byte placeholder
  vk::GpuBuffer indices;       // for renderers; empty for non-indexed meshes
  vk::GpuBuffer uvs;           // for renderers; empty without uvs
  std::uint32_t indexCount = 0;
  std::vector<vk::GpuBuffer> segments;  // at least one (a dummy when the mesh has no deltas)
  vk::DescriptorSetLayout setLayout;
  vk::PipelineLayout pipelineLayout;
  vk::Pipeline compact;
  vk::Pipeline accumulate;
  vk::Pipeline finalize;

  std::uint32_t targetCount() const { return static_cast<std::uint32_t>(targetNames.size()); }
  std::uint32_t accumulatorStride() const { return tangents ? 3u : 2u; }

  void checkDevice(const MorphMesh& mesh) {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(device.physicalDevice, &props);
    limits = props.limits;
    const std::string where = name + " on '" + props.deviceName + "'";
    const auto missing = missingDeviceFeatures(device.physicalDevice);
    if (!missing.empty()) {
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
      throw Error(where + ": the device lacks " + list);
    }
    if (limits.maxPerStageDescriptorStorageBuffers < kStorageBindings ||
        limits.maxDescriptorSetStorageBuffers < kStorageBindings) {
      throw Error(where + ": the evaluator binds " + std::to_string(kStorageBindings) +
                  " storage buffers, the device allows " + std::to_string(limits.maxPerStageDescriptorStorageBuffers) +
                  " per stage");
    }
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

  void upload(const MorphMesh& mesh) {
    VkDeviceSize segmentBytes = limits.maxStorageBufferRange;
    if (options.maxSegmentBytes) segmentBytes = std::min(segmentBytes, options.maxSegmentBytes);
    segmentBytes -= segmentBytes % 32;
    if (segmentBytes < 32) throw Error(name + ": maxSegmentBytes must be at least 32");
    const detail::EncodedDeltas encoded = detail::encodeDeltas(mesh, segmentBytes, SM_MAX_SEGMENTS);

    const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    const bool staging = options.uploadThroughStaging;
    for (const gpu::TargetInfo& info : encoded.targets) storedDeltas.push_back(info.deltaCount);
    std::vector<gpu::TargetInfo> table = encoded.targets;
    if (table.empty()) table.emplace_back();  // no zero-sized bindings
    targetTable = vk::GpuBuffer(device, table.size() * sizeof(gpu::TargetInfo), storage, vk::MemoryUse::DeviceLocal,
                                name + " target table");
    targetTable.upload(bytesOf(table), staging);

    std::vector<MorphVertex> base(mesh.vertexCount());
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
      std::memcpy(base[v].position, &mesh.positions[v], sizeof base[v].position);
      std::memcpy(base[v].normal, &mesh.normals[v], sizeof base[v].normal);
    }
    baseVertices = vk::GpuBuffer(device, base.size() * sizeof(MorphVertex),
                                 storage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                 vk::MemoryUse::DeviceLocal, name + " base vertices");
    baseVertices.upload(bytesOf(base), staging);
    baseTangents = vk::GpuBuffer(device, tangents ? mesh.tangents.size() * sizeof(glm::vec4) : 16, storage,
                                 vk::MemoryUse::DeviceLocal, name + " base tangents");
    if (tangents) baseTangents.upload(bytesOf(mesh.tangents), staging);
    if (!mesh.uvs.empty()) {
      uvs = vk::GpuBuffer(device, mesh.uvs.size() * sizeof(glm::vec2), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                          vk::MemoryUse::DeviceLocal, name + " uvs");
      uvs.upload(bytesOf(mesh.uvs), staging);
    }
    if (!mesh.indices.empty()) {
      indexCount = static_cast<std::uint32_t>(mesh.indices.size());
      indices = vk::GpuBuffer(device, mesh.indices.size() * sizeof(std::uint32_t),
                              VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                              vk::MemoryUse::DeviceLocal, name + " indices");
      indices.upload(bytesOf(mesh.indices), staging);
    }

    for (std::size_t s = 0; s < encoded.segments.size(); ++s) {
      const auto& words = encoded.segments[s];
      // A segment whose targets all quantized to zero holds no words: a placeholder keeps it bindable.
      segments.emplace_back(device, std::max<VkDeviceSize>(words.size() * sizeof(std::uint32_t), 16), storage,
                            vk::MemoryUse::DeviceLocal, name + " delta segment " + std::to_string(s));
      if (!words.empty()) segments.back().upload(bytesOf(words), staging);
      memory.deltaBytes += words.size() * sizeof(std::uint32_t);
    }
    if (segments.empty()) {
      segments.emplace_back(device, 16, storage, vk::MemoryUse::DeviceLocal, name + " empty delta segment");
    }
    memory.targetTableBytes = targetTable.size();
    memory.baseBytes = baseVertices.size() + (tangents ? baseTangents.size() : 0);
    memory.segments = static_cast<std::uint32_t>(encoded.segments.size());
    memory.zeroDeltas = encoded.zeroDeltas;
    memory.storedDeltas = memory.deltaBytes / (std::uint64_t(encoded.recordWords) * 4);
    memory.segmentLimit = segmentBytes;
    const std::uint64_t t = std::max<std::uint32_t>(targetCount(), 1);
    memory.instanceBytes = t * sizeof(float) + t * sizeof(gpu::ActiveTarget) + sizeof(gpu::MorphState) +
                           std::uint64_t(vertexCount) * (accumulatorStride() * sizeof(std::uint64_t) + sizeof(MorphVertex) +
                                                         (tangents ? sizeof(glm::vec4) : 0));
  }

  void createPipelines() {
    std::vector<VkDescriptorSetLayoutBinding> bindings;
    for (std::uint32_t b = 0; b < SM_BINDING_COUNT; ++b) {
      bindings.push_back({b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                          b == SM_BINDING_DELTAS ? std::uint32_t(SM_MAX_SEGMENTS) : 1u, VK_SHADER_STAGE_COMPUTE_BIT,
                          nullptr});
    }
    setLayout = vk::createDescriptorSetLayout(device.device, bindings);
    const VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(gpu::CompactParams)};
    static_assert(sizeof(gpu::CompactParams) == sizeof(gpu::FinalizeParams));
    pipelineLayout = vk::createPipelineLayout(device.device, setLayout.get(), push);
    const VkPipelineLayout rawLayout = pipelineLayout.get();

    // One subgroup wide (morph_compact.comp): the device's subgroup size, within the shader's bounds.
    const std::uint32_t width =
        std::clamp<std::uint32_t>(subgroupProperties(device.physicalDevice).subgroupSize, 4, SM_COMPACT_MAX_WG_SIZE);
    const VkSpecializationMapEntry entry{SM_SPEC_COMPACT_WG_SIZE, 0, sizeof width};
    const VkSpecializationInfo compactSpec{1, &entry, sizeof width, &width};
    compact = vk::createComputePipeline(device.device, rawLayout, k_morph_compact_comp_spv, &compactSpec);
    accumulate = createComputePipeline(device.device, rawLayout, k_morph_accumulate_comp_spv, tangents);
    finalize = createComputePipeline(device.device, rawLayout, k_morph_finalize_comp_spv, tangents);
  }
};

struct MorphInstance::Impl {
  std::shared_ptr<const MorphEvaluator::Shared> shared;
  vk::GpuBuffer weights;
  vk::GpuBuffer active;
  vk::GpuBuffer state;
  vk::GpuBuffer accumulator;
  vk::GpuBuffer output;
  vk::GpuBuffer outputTangents;  // vec4 per vertex, or a 16-byte placeholder
  vk::DescriptorPool pool;
  VkDescriptorSet set = VK_NULL_HANDLE;
  bool idle = true;  // the weights buffer starts zeroed

  explicit Impl(std::shared_ptr<const MorphEvaluator::Shared> evaluator) : shared(std::move(evaluator)) {
    const GpuDevice& device = shared->device;
    const std::string& name = shared->name;
    const std::uint64_t targets = std::max<std::uint32_t>(shared->targetCount(), 1);
    const std::uint64_t vertices = shared->vertexCount;
    const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    weights = vk::GpuBuffer(device, targets * sizeof(float), storage, vk::MemoryUse::HostVisible, name + " weights");
    if (!weights.hostVisible()) throw Error(name + ": the device offers no host-visible memory for weights");
    std::memset(weights.mapped(), 0, weights.size());
    active = vk::GpuBuffer(device, targets * sizeof(gpu::ActiveTarget), storage, vk::MemoryUse::DeviceLocal,
                           name + " active-target list");
    // Uniform usage too: the renderer's vertex shader reads the units as a uniform block, which
    // lavapipe reads far more cheaply per vertex than a storage buffer.
    state = vk::GpuBuffer(device, sizeof(gpu::MorphState),
                          storage | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                          vk::MemoryUse::DeviceLocal, name + " morph state");
    accumulator = vk::GpuBuffer(device, vertices * shared->accumulatorStride() * sizeof(std::uint64_t),
                                storage | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                                vk::MemoryUse::DeviceLocal, name + " accumulator");
    output = vk::GpuBuffer(device, vertices * sizeof(MorphVertex), storage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                           vk::MemoryUse::DeviceLocal, name + " finalized vertices");
    outputTangents = vk::GpuBuffer(device, shared->tangents ? vertices * sizeof(glm::vec4) : 16,
                                   storage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, vk::MemoryUse::DeviceLocal,
                                   name + " finalized tangents");

    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kStorageBindings};
    vk::SingleDescriptorSet allocated = vk::allocateSingleSet(device.device, shared->setLayout.get(), {&size, 1});
    pool = std::move(allocated.pool);
    set = allocated.set;

    // In binding order (morph_interface.h); the delta array is the last binding.
    static_assert(SM_BINDING_DELTAS == SM_BINDING_COUNT - 1 && SM_BINDING_OUTPUT_TANGENTS == SM_BINDING_DELTAS - 1);
    const vk::GpuBuffer* single[SM_BINDING_COUNT - 1] = {
        &weights, &shared->targetTable, &active, &state, &accumulator, &shared->baseVertices, &output,
        &shared->baseTangents, &outputTangents};
    std::vector<VkDescriptorBufferInfo> infos;
    infos.reserve(kStorageBindings);
    for (const vk::GpuBuffer* b : single) infos.push_back({b->get(), 0, VK_WHOLE_SIZE});
    for (std::uint32_t s = 0; s < SM_MAX_SEGMENTS; ++s) {
      // Unused slots repeat segment 0: every descriptor of the array must be valid.
      const auto& segment = shared->segments[s < shared->segments.size() ? s : 0];
      infos.push_back({segment.get(), 0, VK_WHOLE_SIZE});
    }
    std::vector<vk::DescriptorWrite> writes;
    for (std::uint32_t b = 0; b < SM_BINDING_COUNT; ++b) {
      // The delta array's infos follow those of the single bindings.
      const std::size_t count = b == SM_BINDING_DELTAS ? SM_MAX_SEGMENTS : 1;
      writes.push_back({b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, std::span(infos).subspan(b, count)});
    }
    vk::writeDescriptors(device.device, set, writes);
  }
};

// ---- MorphEvaluator ---------------------------------------------------------------------------

std::uint32_t deltaRecordBytes(const MorphMesh& mesh) {
  return mesh.tangents.empty() ? SM_RECORD_BYTES : SM_TANGENT_RECORD_BYTES;
}

MorphEvaluator::MorphEvaluator(const GpuDevice& device, const MorphMesh& mesh, const EvaluatorOptions& options)
    : shared_(std::make_shared<Shared>()) {
  validate(mesh);
  if (!(options.weightThreshold >= 0.0f) || !std::isfinite(options.weightThreshold)) {
    throw Error((mesh.name.empty() ? std::string("mesh") : mesh.name) +
                ": the weight threshold must be finite and >= 0");
  }
  Shared& s = *shared_;
  s.device = device;
  s.options = options;
  s.name = mesh.name.empty() ? std::string("mesh") : mesh.name;
  s.vertexCount = mesh.vertexCount();
  s.tangents = !mesh.tangents.empty();
  s.targetNames.reserve(mesh.targets.size());
  for (const auto& t : mesh.targets) s.targetNames.push_back(t.name);
  s.checkDevice(mesh);
  s.upload(mesh);
  s.createPipelines();
}

MorphEvaluator::~MorphEvaluator() = default;
MorphEvaluator::MorphEvaluator(MorphEvaluator&&) noexcept = default;
MorphEvaluator& MorphEvaluator::operator=(MorphEvaluator&&) noexcept = default;

MorphInstance MorphEvaluator::createInstance() const {
  return MorphInstance(std::make_unique<MorphInstance::Impl>(shared_));
}
std::uint32_t MorphEvaluator::vertexCount() const { return shared_->vertexCount; }
std::uint32_t MorphEvaluator::targetCount() const { return shared_->targetCount(); }
VkBuffer MorphEvaluator::baseVertexBuffer() const { return shared_->baseVertices.get(); }
VkBuffer MorphEvaluator::indexBuffer() const { return shared_->indexCount ? shared_->indices.get() : VK_NULL_HANDLE; }
std::uint32_t MorphEvaluator::indexCount() const { return shared_->indexCount; }
VkBuffer MorphEvaluator::uvBuffer() const { return shared_->uvs.get(); }  // null when never created
EvaluatorMemory MorphEvaluator::memory() const { return shared_->memory; }
MeshGeometry MorphEvaluator::geometry() const { return {indexBuffer(), indexCount(), vertexCount(), uvBuffer()}; }

// ---- MorphInstance ----------------------------------------------------------------------------

MorphInstance::MorphInstance(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MorphInstance::~MorphInstance() = default;
MorphInstance::MorphInstance(MorphInstance&&) noexcept = default;
MorphInstance& MorphInstance::operator=(MorphInstance&&) noexcept = default;

void MorphInstance::setWeights(std::span<const float> weights) {
  const auto& shared = *impl_->shared;
  detail::checkWeights(shared.name + ": setWeights", shared.targetCount(), weights,
                       [&](std::size_t i) { return shared.targetNames[i]; });
  if (!weights.empty()) std::memcpy(impl_->weights.mapped(), weights.data(), weights.size_bytes());
  // The compact pass's rule (morph_compact.comp activeWeight), on the host: O(targets), no GPU work.
  const float threshold = shared.options.weightThreshold;
  bool idle = true;
  for (std::size_t t = 0; t < weights.size() && idle; ++t) {
    idle = !(std::fabs(weights[t]) > threshold && shared.storedDeltas[t] > 0);
  }
  impl_->idle = idle;
}

bool MorphInstance::idle() const { return impl_->idle; }

std::span<float> MorphInstance::mappedWeights() {
  impl_->idle = false;
  return {static_cast<float*>(impl_->weights.mapped()), impl_->shared->targetCount()};
}

void MorphInstance::record(VkCommandBuffer cmd, const RecordOptions& options) const {
  const Impl& d = *impl_;
  const auto& shared = *d.shared;
  const VkPipelineLayout layout = shared.pipelineLayout.get();

  // Whoever used this instance's buffers before (the previous evaluation, the draw that read its
  // results) must be done before they are overwritten.
  memoryBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_WRITE_BIT,
                VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  vkCmdFillBuffer(cmd, d.accumulator.get(), 0, VK_WHOLE_SIZE, 0);

  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &d.set, 0, nullptr);
  const std::uint32_t deviceMaxX = shared.limits.maxComputeWorkGroupCount[0];
  const std::uint32_t maxX =
      shared.options.maxWorkgroupsX ? std::min(shared.options.maxWorkgroupsX, deviceMaxX) : deviceMaxX;
  const gpu::CompactParams compactParams{shared.targetCount(), shared.options.weightThreshold, maxX, 0};
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, shared.compact.get());
  vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof compactParams, &compactParams);
  vkCmdDispatch(cmd, 1, 1, 1);

  memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, shared.accumulate.get());
  vkCmdDispatchIndirect(cmd, d.state.get(), 0);

  if (options.finalize) {
    memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                  VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    const gpu::FinalizeParams finalizeParams{shared.vertexCount, 0, 0, 0};
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, shared.finalize.get());
    vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof finalizeParams, &finalizeParams);
    const std::uint32_t groups =
        std::clamp<std::uint32_t>((shared.vertexCount + SM_FINALIZE_WG_SIZE - 1) / SM_FINALIZE_WG_SIZE, 1,
                                  shared.limits.maxComputeWorkGroupCount[0]);
    vkCmdDispatch(cmd, groups, 1, 1);
  }
  memoryBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT, options.dstStageMask,
                options.dstAccessMask);
}

VkBuffer MorphInstance::outputVertexBuffer() const { return impl_->output.get(); }
VkBuffer MorphInstance::accumulatorBuffer() const { return impl_->accumulator.get(); }
VkBuffer MorphInstance::stateBuffer() const { return impl_->state.get(); }

std::vector<MorphVertex> MorphInstance::readOutput() const {
  const auto bytes = impl_->output.download(std::uint64_t(impl_->shared->vertexCount) * sizeof(MorphVertex));
  std::vector<MorphVertex> out(impl_->shared->vertexCount);
  std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

std::vector<std::uint64_t> MorphInstance::readAccumulator() const {
  const std::size_t words = std::size_t(impl_->shared->vertexCount) * impl_->shared->accumulatorStride();
  const auto bytes = impl_->accumulator.download(words * sizeof(std::uint64_t));
  std::vector<std::uint64_t> out(words);
  std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

std::vector<glm::vec4> MorphInstance::readOutputTangents() const {
  if (!impl_->shared->tangents) return {};
  const auto bytes = impl_->outputTangents.download(std::uint64_t(impl_->shared->vertexCount) * sizeof(glm::vec4));
  std::vector<glm::vec4> out(impl_->shared->vertexCount);
  std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

VkBuffer MorphInstance::outputTangentBuffer() const {
  return impl_->shared->tangents ? impl_->outputTangents.get() : VK_NULL_HANDLE;
}
std::uint32_t MorphInstance::accumulatorStride() const { return impl_->shared->accumulatorStride(); }

MorphStateInfo MorphInstance::readState() const {
  const auto bytes = impl_->state.download(sizeof(gpu::MorphState));
  gpu::MorphState s;
  std::memcpy(&s, bytes.data(), sizeof s);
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
  return info;
}

glm::dvec3 decodeAccumulated(std::uint64_t packed, float unit) {
  return glm::dvec3(static_cast<double>(gpu::sm_accum_field(packed, 0)),
                    static_cast<double>(gpu::sm_accum_field(packed, 1)),
                    static_cast<double>(gpu::sm_accum_field(packed, 2))) *
         static_cast<double>(unit);
}

}  // namespace sparsemorph
