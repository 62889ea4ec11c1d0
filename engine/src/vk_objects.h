#pragma once
// Creation of the small Vulkan objects every pass needs, once, returning their RAII owners.
#include <cstdint>
#include <span>

#include "vk_handles.h"

namespace sparsemorph::vk {

ShaderModule createShaderModule(VkDevice device, std::span<const std::uint32_t> spirv);
DescriptorSetLayout createDescriptorSetLayout(VkDevice device, std::span<const VkDescriptorSetLayoutBinding> bindings);
PipelineLayout createPipelineLayout(VkDevice device, VkDescriptorSetLayout setLayout, const VkPushConstantRange& push);

}  // namespace sparsemorph::vk
