#include "vulkan/vk_objects.h"

#include "vulkan/compute_shape.h"

#include <vector>

#include "sparsemorph/error.h"
#include "sparsemorph/vulkan/device_info.h"
#include "vulkan/device_memory.h"
#include "vulkan/vk_check.h"

namespace sparsemorph::vk {

ShaderModule createShaderModule(VkDevice device, std::span<const std::uint32_t> spirv) {
  VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  info.codeSize = spirv.size_bytes();
  info.pCode = spirv.data();
  VkShaderModule module = VK_NULL_HANDLE;
  VK_CHECK(vkCreateShaderModule(device, &info, nullptr, &module));
  return ShaderModule(device, module);
}

DescriptorSetLayout createDescriptorSetLayout(VkDevice device, std::span<const VkDescriptorSetLayoutBinding> bindings) {
  VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  info.bindingCount = static_cast<std::uint32_t>(bindings.size());
  info.pBindings = bindings.data();
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorSetLayout(device, &info, nullptr, &layout));
  return DescriptorSetLayout(device, layout);
}

PipelineLayout createPipelineLayout(VkDevice device, VkDescriptorSetLayout setLayout, const VkPushConstantRange& push) {
  VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  info.setLayoutCount = 1;
  info.pSetLayouts = &setLayout;
  info.pushConstantRangeCount = 1;
  info.pPushConstantRanges = &push;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VK_CHECK(vkCreatePipelineLayout(device, &info, nullptr, &layout));
  return PipelineLayout(device, layout);
}

// Under a profile, what the shader asks of the device against the profile's limits (the
// validation layer checks the real device's): an Error naming the limit before the call.
static void checkComputeShape(const GpuDevice& device, std::span<const std::uint32_t> spirv,
                              const VkSpecializationInfo* specialization) {
  const ComputeShape shape = computeShapeOf(spirv, specialization);
  const VkPhysicalDeviceLimits& limits = device.info->properties.limits;
  const std::array<std::uint32_t, 3>& size = shape.workgroupSize;
  const std::string what = "vkCreateComputePipelines (a " + std::to_string(size[0]) + "x" + std::to_string(size[1]) + "x" +
                           std::to_string(size[2]) + " workgroup, " + std::to_string(shape.sharedBytes) + " bytes shared)";
  const char* dims[3] = {"maxComputeWorkGroupSize[0]", "maxComputeWorkGroupSize[1]", "maxComputeWorkGroupSize[2]"};
  for (int d = 0; d < 3; ++d) checkLimit(device, what, dims[d], limits.maxComputeWorkGroupSize[d], size[d]);
  checkLimit(device, what, "maxComputeWorkGroupInvocations", limits.maxComputeWorkGroupInvocations,
             std::uint64_t(size[0]) * size[1] * size[2]);
  checkLimit(device, what, "maxComputeSharedMemorySize", limits.maxComputeSharedMemorySize, shape.sharedBytes);
}

Pipeline createComputePipeline(const GpuDevice& device, VkPipelineLayout layout, std::span<const std::uint32_t> spirv,
                               const VkSpecializationInfo* specialization, const ComputeSubgroupSize& subgroups) {
  if (device.info) checkComputeShape(device, spirv, specialization);
  const ShaderModule module = createShaderModule(device.device, spirv);
  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  VkPipelineShaderStageRequiredSubgroupSizeCreateInfo size{
      VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_REQUIRED_SUBGROUP_SIZE_CREATE_INFO, nullptr, subgroups.required};
  if (subgroups.required) info.stage.pNext = &size;
  if (subgroups.full) info.stage.flags |= VK_PIPELINE_SHADER_STAGE_CREATE_REQUIRE_FULL_SUBGROUPS_BIT;
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module.get();
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = specialization;
  info.layout = layout;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VK_CHECK(vkCreateComputePipelines(device.device, device.pipelineCache, 1, &info, nullptr, &pipeline));
  return Pipeline(device.device, pipeline);
}

DescriptorPool createDescriptorPool(VkDevice device, std::uint32_t maxSets, std::span<const VkDescriptorPoolSize> sizes) {
  VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  info.maxSets = maxSets;
  info.poolSizeCount = static_cast<std::uint32_t>(sizes.size());
  info.pPoolSizes = sizes.data();
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorPool(device, &info, nullptr, &pool));
  return DescriptorPool(device, pool);
}

VkDescriptorSet allocateSet(VkDevice device, VkDescriptorPool pool, VkDescriptorSetLayout layout) {
  VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  alloc.descriptorPool = pool;
  alloc.descriptorSetCount = 1;
  alloc.pSetLayouts = &layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  VK_CHECK(vkAllocateDescriptorSets(device, &alloc, &set));
  return set;
}

SingleDescriptorSet allocateSingleSet(VkDevice device, VkDescriptorSetLayout layout,
                                      std::span<const VkDescriptorPoolSize> sizes) {
  SingleDescriptorSet out;
  out.pool = createDescriptorPool(device, 1, sizes);
  out.set = allocateSet(device, out.pool.get(), layout);
  return out;
}

BufferView createBufferView(const GpuDevice& device, const GpuBuffer& buffer, VkFormat format, VkDeviceSize range) {
  const std::uint64_t texelBytes = format == VK_FORMAT_R32G32B32A32_UINT || format == VK_FORMAT_R32G32B32A32_SFLOAT ? 16 : 4;
  const VkDeviceSize bytes = range == VK_WHOLE_SIZE ? buffer.size() : range;
  // Always, not only under a profile: past the limit the view is undefined behaviour, not an error.
  const DeviceInfo& described = describeDevice(device);
  if (!(formatProperties(device, format).bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT)) {
    throw Error("vkCreateBufferView: '" + std::string(described.properties.deviceName) + "' cannot read format " +
                std::to_string(format) + " as a uniform texel buffer");
  }
  checkLimit(device, "vkCreateBufferView (" + std::to_string(bytes / texelBytes) + " texels)", "maxTexelBufferElements",
             described.properties.limits.maxTexelBufferElements, bytes / texelBytes);
  VkBufferViewCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  info.buffer = buffer.get();
  info.format = format;
  info.range = range;
  VkBufferView raw = VK_NULL_HANDLE;
  VK_CHECK(vkCreateBufferView(device.device, &info, nullptr, &raw));
  return BufferView(device.device, raw);
}

namespace {
void checkBufferInfo(const GpuDevice& device, const VkPhysicalDeviceLimits& limits, VkDescriptorType type,
                     const VkDescriptorBufferInfo& b) {
  const bool uniform = type == VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER || type == VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER_DYNAMIC;
  checkAlignment(device, "vkUpdateDescriptorSets", b.offset,
                 uniform ? limits.minUniformBufferOffsetAlignment : limits.minStorageBufferOffsetAlignment,
                 uniform ? "minUniformBufferOffsetAlignment" : "minStorageBufferOffsetAlignment");
  if (b.range != VK_WHOLE_SIZE) {
    checkLimit(device, "vkUpdateDescriptorSets (a range of " + std::to_string(b.range) + " bytes)",
               uniform ? "maxUniformBufferRange" : "maxStorageBufferRange",
               uniform ? limits.maxUniformBufferRange : limits.maxStorageBufferRange, b.range);
  }
}
}  // namespace

VkDescriptorBufferInfo wholeRange(const GpuBuffer& buffer, VkDeviceSize offset) {
  if (offset > buffer.size()) throw Error("a descriptor at offset " + std::to_string(offset) + " past its buffer");
  return {buffer.get(), offset, buffer.size() - offset};
}

void writeDescriptors(const GpuDevice& device, VkDescriptorSet set, std::span<const DescriptorWrite> writes) {
  VkPhysicalDeviceProperties own{};
  if (!device.info) vkGetPhysicalDeviceProperties(device.physicalDevice, &own);
  writeDescriptors(device, device.info ? device.info->properties.limits : own.limits, set, writes);
}

void writeDescriptors(const GpuDevice& device, const VkPhysicalDeviceLimits& limits, VkDescriptorSet set,
                      std::span<const DescriptorWrite> writes) {
  // Checked on every device (the device as its profile presents it, else as it is), before the
  // call: the validation layer may be off, and a driver need not refuse a range past its limit.
  std::vector<VkWriteDescriptorSet> out;
  out.reserve(writes.size());
  for (const DescriptorWrite& w : writes) {
    for (const VkDescriptorBufferInfo& b : w.buffers) checkBufferInfo(device, limits, w.type, b);
    VkWriteDescriptorSet v{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    v.dstSet = set;
    v.dstBinding = w.binding;
    v.descriptorType = w.type;
    const bool texel = !w.texels.empty();
    v.descriptorCount = w.image ? 1u : static_cast<std::uint32_t>(texel ? w.texels.size() : w.buffers.size());
    v.pBufferInfo = w.image || texel ? nullptr : w.buffers.data();
    v.pImageInfo = w.image;
    v.pTexelBufferView = texel ? w.texels.data() : nullptr;
    out.push_back(v);
  }
  vkUpdateDescriptorSets(device.device, static_cast<std::uint32_t>(out.size()), out.data(), 0, nullptr);
}

}  // namespace sparsemorph::vk
