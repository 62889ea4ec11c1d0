#pragma once
// A 2D VkImage with its own memory and one view, created in one call; layout transitions and the
// one-time upload of pixels.
#include <cstdint>
#include <span>
#include <string>

#include "sparsemorph/vulkan/gpu_device.h"
#include "vulkan/device_memory.h"
#include "vulkan/vk_handles.h"

namespace sparsemorph::vk {

struct GpuImage {
  MemoryAllocation memory;  // freed after the image
  Image image;
  ImageView view;
};

// Throws Error naming `label`, the size and the VkResult when the memory cannot be had.
GpuImage createImage(const GpuDevice& device, VkFormat format, VkImageUsageFlags usage, VkSampleCountFlagBits samples,
                     std::uint32_t width, std::uint32_t height, VkImageAspectFlags aspect, const std::string& label);

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags srcStage, VkAccessFlags srcAccess, VkPipelineStageFlags dstStage,
                  VkAccessFlags dstAccess);

// A sampled RGBA8 sRGB image holding `rgba` (width * height * 4 bytes), uploaded through a
// staging buffer on the device's queue (blocking), left in SHADER_READ_ONLY_OPTIMAL.
GpuImage uploadSampledImage(const GpuDevice& device, std::uint32_t width, std::uint32_t height,
                            std::span<const std::uint8_t> rgba, const std::string& label);

}  // namespace sparsemorph::vk
