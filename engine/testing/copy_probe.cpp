#include "copy_probe.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "copy_probe.comp.spv.h"
#include "sparsemorph/vulkan/device_info.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/vk_objects.h"

namespace sparsemorph {

std::vector<double> measureCopyShaderMs(const GpuDevice& device, std::uint64_t elements, std::uint32_t batch,
                                        std::uint32_t repeats) {
  const VkPhysicalDeviceProperties props = describeDevice(device).properties;
  elements = std::max<std::uint64_t>(elements, 1);
  if (elements * 16 > props.limits.maxStorageBufferRange) return {};
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  vk::GpuBuffer source(device, elements * 16, usage, vk::MemoryUse::DeviceLocal, "the copy probe's source");
  vk::GpuBuffer destination(device, elements * 16, usage, vk::MemoryUse::DeviceLocal, "the copy probe's destination");
  const VkDescriptorSetLayoutBinding bindings[2] = {
      {0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
      {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr}};
  const vk::DescriptorSetLayout setLayout = vk::createDescriptorSetLayout(device.device, bindings);
  const vk::PipelineLayout layout =
      vk::createPipelineLayout(device.device, setLayout.get(), {VK_SHADER_STAGE_COMPUTE_BIT, 0, 4});
  const vk::Pipeline pipeline = vk::createComputePipeline(device, layout.get(), k_copy_probe_comp_spv);
  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2};
  const vk::SingleDescriptorSet set = vk::allocateSingleSet(device.device, setLayout.get(), {&size, 1});
  const VkDescriptorBufferInfo infos[2] = {{source.get(), 0, VK_WHOLE_SIZE}, {destination.get(), 0, VK_WHOLE_SIZE}};
  const vk::DescriptorWrite write{0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, infos};
  vk::writeDescriptors(device, set.set, {&write, 1});
  vk::CommandRunner commands(device);
  const auto count = static_cast<std::uint32_t>(elements);
  const auto groups =
      static_cast<std::uint32_t>(std::min<std::uint64_t>((elements + 63) / 64, props.limits.maxComputeWorkGroupCount[0]));
  std::vector<double> samples;
  for (std::uint32_t r = 0; r < repeats + 1; ++r) {  // one warm-up run
    const auto t0 = std::chrono::steady_clock::now();
    commands.run([&](VkCommandBuffer cmd) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.get());
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout.get(), 0, 1, &set.set, 0, nullptr);
      vkCmdPushConstants(cmd, layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, 4, &count);
      for (std::uint32_t i = 0; i < batch; ++i) {
        // Orders this copy after the previous one's writes, as the morph passes are ordered.
        VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_SHADER_WRITE_BIT,
                                VK_ACCESS_SHADER_WRITE_BIT};
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1,
                             &barrier, 0, nullptr, 0, nullptr);
        vkCmdDispatch(cmd, groups, 1, 1);
      }
    });
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (r >= 1) samples.push_back(ms / batch);
  }
  return samples;
}

}  // namespace sparsemorph
