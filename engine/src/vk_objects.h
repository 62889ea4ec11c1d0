#pragma once
// Creation of the small Vulkan objects every pass needs, once, returning their RAII owners.
#include <cstdint>
#include <span>

#include "vk_handles.h"

namespace sparsemorph::vk {

ShaderModule createShaderModule(VkDevice device, std::span<const std::uint32_t> spirv);
DescriptorSetLayout createDescriptorSetLayout(VkDevice device, std::span<const VkDescriptorSetLayoutBinding> bindings);
PipelineLayout createPipelineLayout(VkDevice device, VkDescriptorSetLayout setLayout, const VkPushConstantRange& push);

// A compute pipeline from embedded SPIR-V; `specialization` may be null.
Pipeline createComputePipeline(VkDevice device, VkPipelineLayout layout, std::span<const std::uint32_t> spirv,
                               const VkSpecializationInfo* specialization = nullptr);

// One descriptor set from a pool of its own (the pool owns the set).
struct SingleDescriptorSet {
  DescriptorPool pool;
  VkDescriptorSet set = VK_NULL_HANDLE;
};
SingleDescriptorSet allocateSingleSet(VkDevice device, VkDescriptorSetLayout layout,
                                      std::span<const VkDescriptorPoolSize> sizes);

}  // namespace sparsemorph::vk
