#include "reference_probe.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <vector>

#include "gpu_buffer.h"
#include "stats.h"
#include "vk_check.h"
#include "vk_objects.h"

#include "copy_probe.comp.spv.h"

namespace morphbench {

namespace sm = sparsemorph;

ReferenceResult measureReference(const sm::GpuDevice& device, std::uint64_t activeDeltas, std::uint32_t repeats) {
  ReferenceResult out;
  out.bytes = activeDeltas * 48;
  const std::uint64_t elements = std::max<std::uint64_t>((activeDeltas * 3 + 1) / 2, 1);
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(device.physicalDevice, &props);
  if (elements * 16 > props.limits.maxStorageBufferRange) return out;  // past one binding: not measured

  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  sm::vk::GpuBuffer source(device, elements * 16, usage, sm::vk::MemoryUse::DeviceLocal, "the copy probe's source");
  sm::vk::GpuBuffer destination(device, elements * 16, usage, sm::vk::MemoryUse::DeviceLocal,
                                "the copy probe's destination");
  const VkDescriptorSetLayoutBinding bindings[2] = {
      {0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr},
      {1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr}};
  const sm::vk::DescriptorSetLayout setLayout = sm::vk::createDescriptorSetLayout(device.device, bindings);
  const sm::vk::PipelineLayout layout =
      sm::vk::createPipelineLayout(device.device, setLayout.get(), {VK_SHADER_STAGE_COMPUTE_BIT, 0, 4});
  const sm::vk::Pipeline pipeline = sm::vk::createComputePipeline(device.device, layout.get(), k_copy_probe_comp_spv);
  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2};
  const sm::vk::SingleDescriptorSet set = sm::vk::allocateSingleSet(device.device, setLayout.get(), {&size, 1});
  const VkDescriptorBufferInfo infos[2] = {{source.get(), 0, VK_WHOLE_SIZE}, {destination.get(), 0, VK_WHOLE_SIZE}};
  VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  write.dstSet = set.set;
  write.descriptorCount = 2;
  write.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  write.pBufferInfo = infos;
  vkUpdateDescriptorSets(device.device, 1, &write, 0, nullptr);
  sm::vk::CommandRunner commands(device);
  const auto count = static_cast<std::uint32_t>(elements);
  const std::uint32_t groups = static_cast<std::uint32_t>(
      std::min<std::uint64_t>((elements + 63) / 64, props.limits.maxComputeWorkGroupCount[0]));
  // Timed like the methods' morph passes (measure.h, batchedMs): kBatch copies back to back in
  // one command buffer, wall time / kBatch. lavapipe's timestamps do not bracket compute work.
  constexpr std::uint32_t kBatch = 20;
  std::vector<double> gpu;
  for (std::uint32_t r = 0; r < repeats + 1; ++r) {  // one warm-up run
    const auto t0 = std::chrono::steady_clock::now();
    commands.run([&](VkCommandBuffer cmd) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.get());
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout.get(), 0, 1, &set.set, 0, nullptr);
      vkCmdPushConstants(cmd, layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, 4, &count);
      for (std::uint32_t i = 0; i < kBatch; ++i) {
        // Orders this copy after the previous one's writes, as the morph passes are ordered.
        VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_SHADER_WRITE_BIT,
                                VK_ACCESS_SHADER_WRITE_BIT};
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1,
                             &barrier, 0, nullptr, 0, nullptr);
        vkCmdDispatch(cmd, groups, 1, 1);
      }
    });
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (r >= 1) gpu.push_back(ms / kBatch);
  }
  out.copyShaderMs = statsOf(gpu).median;

  // memcpy of half the bytes: it reads and writes each once, so it touches as many as the pass.
  std::vector<std::byte> from(out.bytes / 2 + 1, std::byte{1});
  std::vector<std::byte> to(from.size());
  std::vector<double> host;
  for (std::uint32_t r = 0; r < repeats + 2; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    std::memcpy(to.data(), from.data(), from.size());
    const auto t1 = std::chrono::steady_clock::now();
    // Read one byte back so the copy cannot be optimized away.
    if (to[static_cast<std::size_t>(r) % to.size()] != std::byte{1}) return out;
    if (r >= 2) host.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  out.memcpyMs = statsOf(host).median;
  return out;
}

}  // namespace morphbench
