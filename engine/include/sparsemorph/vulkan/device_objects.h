#pragma once
// Small Vulkan helpers for applications built on the library (the interactive viewer is one):
// the result check every library call makes, a 2D image with its memory and view, a host-visible
// buffer, and an image layout barrier. Each owner is RAII (moved, never copied) and, like the
// library's own buffers and images, counts against the GpuDevice's DeviceMemoryBudget.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

// "VK_ERROR_DEVICE_LOST" and so on.
const char* vkResultName(VkResult result);
// Throws Error "Vulkan call failed: <call> returned <result> (<code>)" unless `result` is VK_SUCCESS.
void checkVk(VkResult result, const char* call);

// A 2D image in device-local memory with one view of `aspect`.
class DeviceImage {
 public:
  // Throws Error naming `label`, the size and the VkResult when the memory cannot be had.
  DeviceImage(const GpuDevice& device, VkFormat format, VkImageUsageFlags usage, VkSampleCountFlagBits samples,
              std::uint32_t width, std::uint32_t height, VkImageAspectFlags aspect, const std::string& label);
  ~DeviceImage();
  DeviceImage(DeviceImage&&) noexcept;
  DeviceImage& operator=(DeviceImage&&) noexcept;

  VkImage image() const;
  VkImageView view() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A buffer in host-visible memory: read-backs (TRANSFER_DST usage) and per-frame data.
class HostBuffer {
 public:
  HostBuffer(const GpuDevice& device, VkDeviceSize size, VkBufferUsageFlags usage, const std::string& label);
  ~HostBuffer();
  HostBuffer(HostBuffer&&) noexcept;
  HostBuffer& operator=(HostBuffer&&) noexcept;

  VkBuffer buffer() const;
  VkDeviceSize size() const;
  // Its bytes as the device last wrote them (made visible to the host first where the memory is
  // not coherent). The work that wrote them must have completed.
  std::vector<std::byte> read() const;
  // Writes bytes at `offset` from the host (flushed where the memory is not coherent): per-frame
  // data such as a method's uniforms or host-evaluated vertices. The device must not be reading
  // the range. Throws Error past the buffer's end.
  void write(std::span<const std::byte> bytes, VkDeviceSize offset = 0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One image memory barrier with a layout transition, whole image, queue family ignored.
void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags srcStage, VkAccessFlags srcAccess, VkPipelineStageFlags dstStage,
                  VkAccessFlags dstAccess);

}  // namespace sparsemorph
