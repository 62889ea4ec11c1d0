#include "vulkan/gpu_image.h"

#include "sparsemorph/error.h"
#include "sparsemorph/vulkan/device_info.h"
#include "util/text_format.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/vk_check.h"

namespace sparsemorph::vk {

GpuImage createImage(const GpuDevice& device, VkFormat format, VkImageUsageFlags usage, VkSampleCountFlagBits samples,
                     std::uint32_t width, std::uint32_t height, VkImageAspectFlags aspect, const std::string& label) {
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = format;
  info.extent = {width, height, 1};
  info.mipLevels = 1;
  info.arrayLayers = 1;
  info.samples = samples;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImage raw = VK_NULL_HANDLE;
  VK_CHECK(vkCreateImage(device.device, &info, nullptr, &raw));
  GpuImage out;
  out.image = Image(device.device, raw);
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device.device, raw, &req);
  out.memory = allocateMemory(device, req, MemoryUse::DeviceLocal,
                              "the " + label + " (" + std::to_string(width) + "x" + std::to_string(height) + ")");
  VK_CHECK(vkBindImageMemory(device.device, raw, out.memory.memory.get(), 0));
  VkImageViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  viewInfo.image = raw;
  viewInfo.viewType = VK_IMAGE_VIEW_TYPE_2D;
  viewInfo.format = format;
  viewInfo.subresourceRange = {aspect, 0, 1, 0, 1};
  VkImageView view = VK_NULL_HANDLE;
  VK_CHECK(vkCreateImageView(device.device, &viewInfo, nullptr, &view));
  out.view = ImageView(device.device, view);
  return out;
}

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags srcStage, VkAccessFlags srcAccess, VkPipelineStageFlags dstStage,
                  VkAccessFlags dstAccess) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = srcAccess;
  b.dstAccessMask = dstAccess;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {aspect, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

GpuImage uploadSampledImage(const GpuDevice& device, std::uint32_t width, std::uint32_t height,
                            std::span<const std::uint8_t> rgba, const std::string& label) {
  const DeviceInfo info = describeDevice(device);
  const std::uint32_t limit = info.properties.limits.maxImageDimension2D;
  if (width > limit || height > limit) {
    throw Error("the " + label + " is " + std::to_string(width) + "x" + std::to_string(height) +
                ", past maxImageDimension2D (" + std::to_string(limit) + ") of '" + info.properties.deviceName + "'");
  }
  GpuImage image = createImage(device, VK_FORMAT_R8G8B8A8_SRGB, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                               VK_SAMPLE_COUNT_1_BIT, width, height, VK_IMAGE_ASPECT_COLOR_BIT, label);
  GpuBuffer staging(device, rgba.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Upload,
                    "a staging buffer for the " + label);
  staging.upload(std::as_bytes(rgba));
  submitOneShot(device, [&](VkCommandBuffer cmd) {
    imageBarrier(cmd, image.image.get(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0,
                 VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width, height, 1};
    vkCmdCopyBufferToImage(cmd, staging.get(), image.image.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    imageBarrier(cmd, image.image.get(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                 VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  });
  return image;
}

}  // namespace sparsemorph::vk
