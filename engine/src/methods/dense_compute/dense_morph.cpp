#include "util/text_format.h"
#include "sparsemorph/methods/dense_compute/dense_morph.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "morph/delta_encoding.h"
#include "dense_interface.h"
#include "vulkan/gpu_buffer.h"
#include "sparsemorph/error.h"
#include "sparsemorph/methods/sparse/morph_evaluator.h"
#include "sparsemorph/vulkan/device_info.h"
#include "vulkan/vk_check.h"
#include "vulkan/vk_objects.h"
#include "morph/weights_check.h"

#include "dense_compute.comp.few.spv.h"
#include "dense_compute.comp.spv.h"

namespace sparsemorph {

static_assert(kDenseAttributeSlots == SM_DENSE_ATTRIBUTE_SLOTS);

namespace {

struct DenseLayout {
  std::uint64_t recordsPerTarget = 0;  // = vertex count
  std::uint32_t targetsPerSegment = 0;
  std::uint32_t segments = 0;
  std::uint32_t bindings = SM_DENSE_MAX_SEGMENTS;  // the segments' array in the pipeline layout
  std::uint64_t bytes = 0;
  std::string refusal;  // empty: fits
};

DenseLayout planDense(const GpuDevice& device, const MorphMesh& mesh) {
  const VkPhysicalDeviceProperties props = describeDevice(device).properties;
  const std::string name = mesh.name.empty() ? std::string("mesh") : mesh.name;
  DenseLayout out;
  out.recordsPerTarget = mesh.vertexCount();
  const std::uint64_t targetBytes = std::max<std::uint64_t>(out.recordsPerTarget, 1) * SM_DENSE_RECORD_BYTES;
  const std::uint64_t targets = std::max<std::size_t>(mesh.targets.size(), 1);
  out.bytes = targetBytes * mesh.targets.size();
  const std::uint64_t range = props.limits.maxStorageBufferRange;
  const std::uint64_t perSegment = std::min<std::uint64_t>(range / targetBytes, targets);
  const std::string what = name + ": dense storage of " + std::to_string(mesh.targets.size()) + " targets x " +
                           std::to_string(mesh.vertexCount()) + " vertices needs " + util::formatBytes(out.bytes);
  if (perSegment == 0) {
    out.refusal = what + "; one target (" + util::formatBytes(targetBytes) +
                  ") is more than one storage-buffer binding holds (" + util::formatBytes(range) +
                  "); the dense baselines cannot run this workload";
    return out;
  }
  // The compute pass binds the base, the output and SM_DENSE_MAX_SEGMENTS delta segments, or
  // SM_DENSE_FEW_SEGMENTS where the device allows fewer storage buffers a stage.
  const std::uint32_t allowed =
      std::min(props.limits.maxPerStageDescriptorStorageBuffers, props.limits.maxDescriptorSetStorageBuffers);
  out.bindings = allowed >= 2 + SM_DENSE_MAX_SEGMENTS ? SM_DENSE_MAX_SEGMENTS : SM_DENSE_FEW_SEGMENTS;
  const std::uint32_t bindings = 2 + out.bindings;
  if (allowed < bindings) {
    out.refusal = name + ": the dense baselines (dense-compute, dense-attribute) bind " + std::to_string(bindings) +
                  " storage buffers in their compute pass; the device allows " + std::to_string(allowed) +
                  " (maxPerStageDescriptorStorageBuffers " + std::to_string(props.limits.maxPerStageDescriptorStorageBuffers) +
                  ") on '" + props.deviceName + "'";
    return out;
  }
  out.targetsPerSegment = static_cast<std::uint32_t>(perSegment);
  out.segments = static_cast<std::uint32_t>((targets + perSegment - 1) / perSegment);
  if (out.segments > out.bindings) {
    out.refusal = what + ", more than " + std::to_string(out.bindings) + " storage-buffer bindings of " +
                  util::formatBytes(range) + " hold" +
                  (out.bindings < SM_DENSE_MAX_SEGMENTS ? " (the device allows " + std::to_string(allowed) +
                                                              " storage buffers a stage: the base, the output and " +
                                                              std::to_string(out.bindings) + " segments)"
                                                        : std::string()) +
                  "; the dense baselines cannot run this workload";
  }
  return out;
}

}  // namespace

struct DenseMorphTargets::Impl {
  GpuDevice device;
  DenseOptions options;
  std::string name;
  std::vector<std::string> targetNames;
  std::vector<float> positionSteps;
  std::vector<float> normalSteps;
  std::vector<std::uint8_t> moves;  // per target: it has a delta (an empty one is never listed or bound as active)
  std::uint32_t vertexCount = 0;
  std::uint32_t maxGroupsX = 65535;
  DenseLayout plan;
  std::optional<GpuMesh> base;  // the mesh's shared base, read by the compute pass
  std::vector<vk::GpuBuffer> segments;
  vk::GpuBuffer active;  // host-visible uniform DenseActiveList
  vk::GpuBuffer output;
  vk::DescriptorSetLayout setLayout;
  vk::PipelineLayout layout;
  vk::Pipeline pipeline;
  vk::DescriptorPool pool;
  VkDescriptorSet set = VK_NULL_HANDLE;
  std::uint32_t activeCount = 0;
  std::vector<AttributeSlot> slots;
  std::uint32_t dropped = 0;
  std::uint32_t slotLimit = SM_DENSE_ATTRIBUTE_SLOTS;

  void uploadRecords(const GpuDevice& gpu, const MorphMesh& mesh);

  AttributeSlot slot(std::uint32_t target, float weight) const {
    AttributeSlot s;
    s.target = target;
    s.weight = weight;
    s.buffer = segments[target / plan.targetsPerSegment].get();
    s.offset = VkDeviceSize(target % plan.targetsPerSegment) * plan.recordsPerTarget * SM_DENSE_RECORD_BYTES;
    s.positionScale = weight * positionSteps[target] * float(SM_QUANT_MAX);
    s.normalScale = weight * normalSteps[target] * float(SM_QUANT_MAX);
    return s;
  }
};

// An array of storage buffers for the segments; the records decode in 32-bit words (no shaderInt64).
DeviceFeatures denseFeatures() { return {.storageBufferArrayDynamicIndexing = true}; }

std::string DenseMorphTargets::refusal(const GpuDevice& device, const MorphMesh& mesh) {
  return planDense(device, mesh).refusal;
}

// The dense records of every target, V per target, in segments of whole targets; the steps and
// names are kept for the slots.
void DenseMorphTargets::Impl::uploadRecords(const GpuDevice& gpu, const MorphMesh& mesh) {
  Impl& d = *this;
  const VkBufferUsageFlags usage =
      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  const std::size_t targetWords = std::size_t(d.plan.recordsPerTarget) * 4;
  for (std::uint32_t seg = 0; seg < d.plan.segments; ++seg) {
    const std::uint32_t first = seg * d.plan.targetsPerSegment;
    const std::uint32_t last = std::min<std::uint32_t>(first + d.plan.targetsPerSegment, mesh.targetCount());
    // At least one record, so that an empty target set still has a valid binding.
    std::vector<std::uint32_t> words(std::max<std::size_t>(targetWords * (last - first), 4), 0u);
    for (std::uint32_t t = first; t < last; ++t) {
      const MorphTarget& target = mesh.targets[t];
      const detail::Quantizer qp(detail::maxAbsComponent(target, &SparseDelta::position));
      const detail::Quantizer qn(detail::maxAbsComponent(target, &SparseDelta::normal));
      d.targetNames.push_back(target.name);
      d.positionSteps.push_back(qp.step);
      d.normalSteps.push_back(qn.step);
      std::uint32_t* records = words.data() + std::size_t(t - first) * targetWords;
      for (const SparseDelta& delta : target.deltas) {
        std::uint32_t* r = records + std::size_t(delta.vertex) * 4;
        r[0] = (qp.quantize(delta.position.x) & 0xFFFFu) | (qp.quantize(delta.position.y) << 16);
        r[1] = qp.quantize(delta.position.z) & 0xFFFFu;
        r[2] = (qn.quantize(delta.normal.x) & 0xFFFFu) | (qn.quantize(delta.normal.y) << 16);
        r[3] = qn.quantize(delta.normal.z) & 0xFFFFu;
      }
    }
    d.segments.emplace_back(gpu, words.size() * 4, usage, vk::MemoryUse::DeviceLocal,
                            d.name + " dense records (binding " + std::to_string(seg) + ")");
    d.segments.back().upload(std::as_bytes(std::span<const std::uint32_t>(words)));
  }
}

DenseMorphTargets::DenseMorphTargets(const GpuMesh& base, const MorphMesh& mesh, const DenseOptions& options)
    : impl_(std::make_unique<Impl>()) {
  validate(mesh);
  const GpuDevice& device = base.device();
  Impl& d = *impl_;
  d.device = device;
  d.options = options;
  d.name = mesh.name.empty() ? std::string("mesh") : mesh.name;
  d.vertexCount = mesh.vertexCount();
  for (const MorphTarget& t : mesh.targets) d.moves.push_back(t.deltas.empty() ? 0 : 1);
  d.plan = planDense(device, mesh);
  if (!d.plan.refusal.empty()) throw Error(d.plan.refusal);
  const VkPhysicalDeviceProperties props = describeDevice(device).properties;
  d.maxGroupsX = props.limits.maxComputeWorkGroupCount[0];
  d.slotLimit = denseAttributeSlots(device, options.attributesPerSlot);

  d.uploadRecords(device, mesh);

  d.base = base;  // MorphVertex: the vec2 triples the compute pass reads
  d.active = vk::GpuBuffer(device, sizeof(gpu::DenseActiveList), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                           vk::MemoryUse::PerFrame, d.name + " dense active list");
  std::memset(d.active.mapped(), 0, d.active.size());
  d.output = vk::GpuBuffer(
      device, std::max<std::uint64_t>(d.vertexCount, 1) * 24,
      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
      vk::MemoryUse::DeviceLocal, d.name + " dense output");

  const VkDescriptorSetLayoutBinding bindings[4] = {
      {SM_DENSE_BINDING_BASE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
      {SM_DENSE_BINDING_ACTIVE, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
      {SM_DENSE_BINDING_OUTPUT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
      {SM_DENSE_BINDING_DELTAS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, d.plan.bindings, VK_SHADER_STAGE_COMPUTE_BIT,
       nullptr}};
  d.setLayout = vk::createDescriptorSetLayout(device.device, bindings);
  d.layout = vk::createPipelineLayout(device.device, d.setLayout.get(),
                                      {VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(gpu::DenseParams)});
  const bool few = d.plan.bindings == SM_DENSE_FEW_SEGMENTS;
  d.pipeline = vk::createComputePipeline(device, d.layout.get(),
                                         few ? std::span<const std::uint32_t>(k_dense_compute_comp_few_spv)
                                             : std::span<const std::uint32_t>(k_dense_compute_comp_spv));
  const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 + d.plan.bindings},
                                         {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1}};
  vk::SingleDescriptorSet single = vk::allocateSingleSet(device.device, d.setLayout.get(), sizes);
  d.pool = std::move(single.pool);
  d.set = single.set;
  VkDescriptorBufferInfo infos[3 + SM_DENSE_MAX_SEGMENTS];
  infos[0] = {d.base->baseVertexBuffer(), 0, VK_WHOLE_SIZE};
  infos[1] = vk::wholeRange(d.active);
  infos[2] = vk::wholeRange(d.output);
  for (std::uint32_t i = 0; i < d.plan.bindings; ++i) {  // unused array elements repeat segment 0
    infos[3 + i] = vk::wholeRange(d.segments[i < d.segments.size() ? i : 0]);
  }
  const vk::DescriptorWrite writes[4] = {
      {SM_DENSE_BINDING_BASE, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&infos[0], 1}},
      {SM_DENSE_BINDING_ACTIVE, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, {&infos[1], 1}},
      {SM_DENSE_BINDING_OUTPUT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&infos[2], 1}},
      {SM_DENSE_BINDING_DELTAS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&infos[3], d.plan.bindings}}};
  vk::writeDescriptors(device, d.set, writes);
}

DenseMorphTargets::~DenseMorphTargets() = default;

void DenseMorphTargets::setWeights(std::span<const float> weights) {
  Impl& d = *impl_;
  detail::checkWeights(d.name + ": setWeights", d.targetNames.size(), weights,
                       [&](std::size_t i) { return d.targetNames[i]; });
  auto* list = static_cast<gpu::DenseActiveList*>(d.active.mapped());
  std::vector<std::pair<std::uint32_t, float>> active;
  // A target that moves nothing (a viseme on an eye mesh) costs a fetch per vertex for zeros:
  // never active, so the baseline binds and sums only what moves.
  for (std::uint32_t t = 0; t < weights.size(); ++t) {
    if (weights[t] != 0.0f && d.moves[t]) active.emplace_back(t, weights[t]);
  }
  if (active.size() > SM_DENSE_MAX_ACTIVE) {
    throw Error(d.name + ": " + std::to_string(active.size()) + " active targets exceed the dense baseline's list of " +
                std::to_string(SM_DENSE_MAX_ACTIVE));
  }
  d.activeCount = static_cast<std::uint32_t>(active.size());
  for (std::size_t i = 0; i < active.size(); ++i) {
    const AttributeSlot s = d.slot(active[i].first, active[i].second);
    const auto [t, w] = active[i];
    list->entries[i] = {t / d.plan.targetsPerSegment, static_cast<std::uint32_t>(s.offset / SM_DENSE_RECORD_BYTES),
                        w * d.positionSteps[t], w * d.normalSteps[t]};
  }
  d.slots.clear();
  d.dropped = 0;
  if (d.options.binding == AttributeBinding::AllTargets && weights.size() <= d.slotLimit) {
    for (std::uint32_t t = 0; t < weights.size(); ++t) d.slots.push_back(d.slot(t, weights[t]));
    return;
  }
  // The largest |w| (ties by index, so the choice is deterministic).
  std::stable_sort(active.begin(), active.end(),
                   [](const auto& a, const auto& b) { return std::fabs(a.second) > std::fabs(b.second); });
  if (active.size() > d.slotLimit) {
    d.dropped = static_cast<std::uint32_t>(active.size() - d.slotLimit);
    active.resize(d.slotLimit);
  }
  for (const auto& [t, w] : active) d.slots.push_back(d.slot(t, w));
}

void DenseMorphTargets::recordCompute(VkCommandBuffer cmd) const {
  const Impl& d = *impl_;
  // Only who touched the output before: the previous pass's writes, the draws and copies that
  // read it (an execution dependency); never ALL_COMMANDS (docs/embedding.md, "Barriers").
  VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_SHADER_WRITE_BIT,
                         VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT};
  vkCmdPipelineBarrier(cmd,
                       VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT |
                           VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &before, 0, nullptr, 0, nullptr);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d.pipeline.get());
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d.layout.get(), 0, 1, &d.set, 0, nullptr);
  const gpu::DenseParams params{d.vertexCount, d.activeCount, 0, 0};
  vkCmdPushConstants(cmd, d.layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof params, &params);
  vkCmdDispatch(
      cmd, std::clamp<std::uint32_t>((d.vertexCount + SM_DENSE_WG_SIZE - 1) / SM_DENSE_WG_SIZE, 1, d.maxGroupsX), 1, 1);
  VkMemoryBarrier after{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_SHADER_WRITE_BIT,
                        VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &after, 0, nullptr, 0,
                       nullptr);
}

VkBuffer DenseMorphTargets::outputVertexBuffer() const { return impl_->output.get(); }
std::vector<MorphVertex> DenseMorphTargets::readOutput() const {
  const auto bytes = impl_->output.download(std::uint64_t(impl_->vertexCount) * sizeof(MorphVertex));
  std::vector<MorphVertex> out(impl_->vertexCount);
  std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}
std::uint32_t DenseMorphTargets::activeCount() const { return impl_->activeCount; }
std::span<const AttributeSlot> DenseMorphTargets::attributeSlots() const { return impl_->slots; }
std::uint32_t DenseMorphTargets::droppedTargets() const { return impl_->dropped; }
std::uint32_t DenseMorphTargets::attributeSlotLimit() const { return impl_->slotLimit; }

// Two attributes and one binding per slot after position, normal, uv (and the fused path's
// accumulator): 14 on lavapipe's 32 attributes, 6 on SwiftShader's and the spec's minimum 16.
std::uint32_t denseAttributeSlots(const GpuDevice& device, std::uint32_t attributesPerSlot) {
  const VkPhysicalDeviceLimits limits = describeDevice(device).properties.limits;
  const std::uint32_t attributes = limits.maxVertexInputAttributes, bindings = limits.maxVertexInputBindings;
  const std::uint32_t per = std::max<std::uint32_t>(attributesPerSlot, 1);
  return std::min<std::uint32_t>(
      {SM_DENSE_ATTRIBUTE_SLOTS,
       attributes > SM_DENSE_ATTRIBUTE_FIRST_LOCATION ? (attributes - SM_DENSE_ATTRIBUTE_FIRST_LOCATION) / per : 0u,
       bindings > SM_DENSE_ATTRIBUTE_FIRST_BINDING ? bindings - SM_DENSE_ATTRIBUTE_FIRST_BINDING : 0u});
}
std::uint32_t DenseMorphTargets::vertexCount() const { return impl_->vertexCount; }
std::uint64_t DenseMorphTargets::deltaBytes() const { return impl_->plan.bytes; }
std::uint64_t DenseMorphTargets::deviceBytes() const {
  std::uint64_t bytes = impl_->output.size() + impl_->active.size();
  for (const auto& s : impl_->segments) bytes += s.size();
  return bytes;
}

}  // namespace sparsemorph
