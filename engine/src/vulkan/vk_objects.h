#pragma once
// Creation of the small Vulkan objects every pass needs, once, returning their RAII owners.
#include <cstdint>
#include <span>

#include <vulkan/vulkan.h>

#include "sparsemorph/vulkan/gpu_device.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/vk_handles.h"

namespace sparsemorph::vk {

ShaderModule createShaderModule(VkDevice device, std::span<const std::uint32_t> spirv);
DescriptorSetLayout createDescriptorSetLayout(VkDevice device, std::span<const VkDescriptorSetLayoutBinding> bindings);
PipelineLayout createPipelineLayout(VkDevice device, VkDescriptorSetLayout setLayout, const VkPushConstantRange& push);

// A compute pipeline from embedded SPIR-V, through the device's pipeline cache (GpuDevice::
// pipelineCache, where it has one); `specialization` may be null; `subgroups`: a required
// subgroup size and full subgroups (computeSubgroupSize()), none by default.
Pipeline createComputePipeline(const GpuDevice& device, VkPipelineLayout layout, std::span<const std::uint32_t> spirv,
                               const VkSpecializationInfo* specialization = nullptr,
                               const ComputeSubgroupSize& subgroups = {});

// A texel-buffer view of the whole of `buffer` as `format` (uniform texel buffer usage). Error when
// the device cannot read `format` as a uniform texel buffer or the buffer holds more texels than
// maxTexelBufferElements (the device as its profile presents it).
// Checks the format's texel-buffer support and maxTexelBufferElements (an Error naming both).
BufferView createBufferView(const GpuDevice& device, const GpuBuffer& buffer, VkFormat format,
                            VkDeviceSize range = VK_WHOLE_SIZE);

DescriptorPool createDescriptorPool(VkDevice device, std::uint32_t maxSets, std::span<const VkDescriptorPoolSize> sizes);
VkDescriptorSet allocateSet(VkDevice device, VkDescriptorPool pool, VkDescriptorSetLayout layout);

// One descriptor set from a pool of its own (the pool owns the set).
struct SingleDescriptorSet {
  DescriptorPool pool;
  VkDescriptorSet set = VK_NULL_HANDLE;
};
SingleDescriptorSet allocateSingleSet(VkDevice device, VkDescriptorSetLayout layout,
                                      std::span<const VkDescriptorPoolSize> sizes);

// The one descriptor-write helper: each write fills `binding` from its buffer infos or its
// texel-buffer views (one per array element), or from its single image info.
struct DescriptorWrite {
  std::uint32_t binding = 0;
  VkDescriptorType type = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  std::span<const VkDescriptorBufferInfo> buffers;
  const VkDescriptorImageInfo* image = nullptr;
  std::span<const VkBufferView> texels;
};
// Each buffer's offset and range are checked against the device's alignment and range limits
// first (as its profile presents it, where it has one: the validation layer checks only the real
// device's), an Error naming limit and value. A VK_WHOLE_SIZE range cannot be checked (the size
// of a VkBuffer is not queryable): bind a GpuBuffer whole with wholeRange().
void writeDescriptors(const GpuDevice& device, VkDescriptorSet set, std::span<const DescriptorWrite> writes);
// The same against limits the caller read once (describeDevice): for writes made every frame.
void writeDescriptors(const GpuDevice& device, const VkPhysicalDeviceLimits& limits, VkDescriptorSet set,
                      std::span<const DescriptorWrite> writes);
// `buffer` from `offset` to its end as an explicit range, which writeDescriptors checks.
VkDescriptorBufferInfo wholeRange(const GpuBuffer& buffer, VkDeviceSize offset = 0);

}  // namespace sparsemorph::vk
