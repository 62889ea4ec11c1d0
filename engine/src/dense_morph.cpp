#include "sparsemorph/dense_morph.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "dense_interface.h"
#include "gpu_buffer.h"
#include "sparsemorph/error.h"
#include "sparsemorph/morph_evaluator.h"
#include "vk_check.h"
#include "vk_objects.h"
#include "weights_check.h"

#include "dense_compute.comp.spv.h"

namespace sparsemorph {

static_assert(kDenseAttributeSlots == SM_DENSE_ATTRIBUTE_SLOTS);

const char* methodName(MorphMethod method) {
  switch (method) {
    case MorphMethod::Sparse: return "sparse";
    case MorphMethod::DenseCompute: return "dense-compute";
    case MorphMethod::DenseAttribute: return "dense-attribute";
  }
  return "?";
}

std::optional<MorphMethod> parseMorphMethod(std::string_view name) {
  for (MorphMethod m : {MorphMethod::Sparse, MorphMethod::DenseCompute, MorphMethod::DenseAttribute}) {
    if (name == methodName(m)) return m;
  }
  return std::nullopt;
}

struct DenseMorphTargets::Impl {
  GpuDevice device;
  std::string name;
  std::vector<std::string> targetNames;
  std::uint32_t vertexCount = 0;
  std::uint32_t maxGroupsX = 65535;
  vk::GpuBuffer base;
  vk::GpuBuffer deltas;
  vk::GpuBuffer active;  // host-visible DenseActiveList
  vk::GpuBuffer output;
  vk::GpuBuffer zero;
  vk::DescriptorSetLayout setLayout;
  vk::PipelineLayout layout;
  vk::Pipeline pipeline;
  vk::DescriptorPool pool;
  VkDescriptorSet set = VK_NULL_HANDLE;
  std::vector<std::pair<std::uint32_t, float>> slots;
  std::uint32_t dropped = 0;
};

DenseMorphTargets::DenseMorphTargets(const GpuDevice& device, const MorphMesh& mesh) : impl_(std::make_unique<Impl>()) {
  validate(mesh);
  Impl& d = *impl_;
  d.device = device;
  d.name = mesh.name.empty() ? std::string("mesh") : mesh.name;
  d.vertexCount = mesh.vertexCount();
  for (const auto& t : mesh.targets) d.targetNames.push_back(t.name);
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(device.physicalDevice, &props);
  d.maxGroupsX = props.limits.maxComputeWorkGroupCount[0];
  const std::uint64_t bytes = std::uint64_t(d.vertexCount) * std::max<std::size_t>(mesh.targets.size(), 1) * 24;
  if (bytes > props.limits.maxStorageBufferRange) {
    throw Error(d.name + ": dense storage of " + std::to_string(mesh.targets.size()) + " targets x " +
                std::to_string(d.vertexCount) + " vertices needs " + vk::formatBytes(bytes) +
                ", more than one storage-buffer binding holds (" + vk::formatBytes(props.limits.maxStorageBufferRange) +
                "); the dense baselines cannot run this workload");
  }
  std::vector<float> dense(bytes / 4, 0.0f);
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    for (const SparseDelta& delta : mesh.targets[t].deltas) {
      float* o = &dense[(t * d.vertexCount + delta.vertex) * 6];
      std::memcpy(o, &delta.position, 12);
      std::memcpy(o + 3, &delta.normal, 12);
    }
  }
  std::vector<float> baseData(std::size_t(d.vertexCount) * 6);
  for (std::uint32_t v = 0; v < d.vertexCount; ++v) {
    std::memcpy(&baseData[v * 6], &mesh.positions[v], 12);
    std::memcpy(&baseData[v * 6 + 3], &mesh.normals[v], 12);
  }
  const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  d.base = vk::GpuBuffer(device, baseData.size() * 4, storage, vk::MemoryUse::DeviceLocal, d.name + " dense base");
  d.base.upload(std::as_bytes(std::span<const float>(baseData)));
  d.deltas = vk::GpuBuffer(device, bytes, storage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, vk::MemoryUse::DeviceLocal,
                           d.name + " dense deltas");
  d.deltas.upload(std::as_bytes(std::span<const float>(dense)));
  d.active = vk::GpuBuffer(device, sizeof(gpu::DenseActiveList), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                           vk::MemoryUse::HostVisible, d.name + " dense active list");
  std::memset(d.active.mapped(), 0, d.active.size());
  d.output = vk::GpuBuffer(device, std::uint64_t(d.vertexCount) * 24,
                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                           vk::MemoryUse::DeviceLocal, d.name + " dense output");
  d.zero = vk::GpuBuffer(device, 32, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                         vk::MemoryUse::DeviceLocal, "the zero-delta buffer");
  const std::vector<std::byte> zeros(32, std::byte{0});
  d.zero.upload(zeros);

  std::vector<VkDescriptorSetLayoutBinding> bindings;
  for (std::uint32_t b = 0; b < 4; ++b) bindings.push_back({b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
  d.setLayout = vk::createDescriptorSetLayout(device.device, bindings);
  d.layout = vk::createPipelineLayout(device.device, d.setLayout.get(),
                                      {VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(gpu::DenseParams)});
  d.pipeline = vk::createComputePipeline(device.device, d.layout.get(), k_dense_compute_comp_spv);
  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4};
  vk::SingleDescriptorSet single = vk::allocateSingleSet(device.device, d.setLayout.get(), {&size, 1});
  d.pool = std::move(single.pool);
  d.set = single.set;
  const vk::GpuBuffer* buffers[4] = {&d.base, &d.deltas, &d.active, &d.output};
  VkDescriptorBufferInfo infos[4];
  VkWriteDescriptorSet writes[4];
  for (std::uint32_t b = 0; b < 4; ++b) {
    infos[b] = {buffers[b]->get(), 0, VK_WHOLE_SIZE};
    writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[b].dstSet = d.set;
    writes[b].dstBinding = b;
    writes[b].descriptorCount = 1;
    writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[b].pBufferInfo = &infos[b];
  }
  vkUpdateDescriptorSets(device.device, 4, writes, 0, nullptr);
}

DenseMorphTargets::~DenseMorphTargets() = default;

void DenseMorphTargets::setWeights(std::span<const float> weights) {
  Impl& d = *impl_;
  detail::checkWeights(d.name + ": setWeights", d.targetNames.size(), weights,
                       [&](std::size_t i) { return d.targetNames[i]; });
  auto* list = static_cast<gpu::DenseActiveList*>(d.active.mapped());
  std::vector<std::pair<std::uint32_t, float>> active;
  for (std::uint32_t t = 0; t < weights.size(); ++t) {
    if (weights[t] != 0.0f) active.emplace_back(t, weights[t]);
  }
  if (active.size() > SM_DENSE_MAX_ACTIVE) {
    throw Error(d.name + ": " + std::to_string(active.size()) + " active targets exceed the dense baseline's list of " +
                std::to_string(SM_DENSE_MAX_ACTIVE));
  }
  list->count = static_cast<std::uint32_t>(active.size());
  for (std::size_t i = 0; i < active.size(); ++i) list->entries[i] = {active[i].first, active[i].second};
  // dense-attribute: the largest |w| (ties by index, so the choice is deterministic).
  std::stable_sort(active.begin(), active.end(),
                   [](const auto& a, const auto& b) { return std::fabs(a.second) > std::fabs(b.second); });
  d.dropped = active.size() > SM_DENSE_ATTRIBUTE_SLOTS ? static_cast<std::uint32_t>(active.size() - SM_DENSE_ATTRIBUTE_SLOTS) : 0;
  active.resize(std::min<std::size_t>(active.size(), SM_DENSE_ATTRIBUTE_SLOTS));
  d.slots = std::move(active);
}

void DenseMorphTargets::recordCompute(VkCommandBuffer cmd) const {
  const Impl& d = *impl_;
  VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT,
                         VK_ACCESS_SHADER_WRITE_BIT};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &before, 0,
                       nullptr, 0, nullptr);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d.pipeline.get());
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, d.layout.get(), 0, 1, &d.set, 0, nullptr);
  const gpu::DenseParams params{d.vertexCount, 0, 0, 0};
  vkCmdPushConstants(cmd, d.layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof params, &params);
  vkCmdDispatch(cmd, std::clamp<std::uint32_t>((d.vertexCount + SM_DENSE_WG_SIZE - 1) / SM_DENSE_WG_SIZE, 1, d.maxGroupsX), 1, 1);
  VkMemoryBarrier after{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_SHADER_WRITE_BIT,
                        VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &after, 0, nullptr, 0, nullptr);
}

VkBuffer DenseMorphTargets::outputVertexBuffer() const { return impl_->output.get(); }
std::span<const std::pair<std::uint32_t, float>> DenseMorphTargets::attributeSlots() const { return impl_->slots; }
std::uint32_t DenseMorphTargets::droppedTargets() const { return impl_->dropped; }
VkBuffer DenseMorphTargets::deltaBuffer() const { return impl_->deltas.get(); }
VkDeviceSize DenseMorphTargets::targetOffset(std::uint32_t target) const {
  return VkDeviceSize(target) * impl_->vertexCount * 24;
}
VkBuffer DenseMorphTargets::zeroBuffer() const { return impl_->zero.get(); }
std::uint32_t DenseMorphTargets::vertexCount() const { return impl_->vertexCount; }
std::uint64_t DenseMorphTargets::deviceBytes() const { return impl_->deltas.size() + impl_->base.size() + impl_->output.size(); }

}  // namespace sparsemorph
