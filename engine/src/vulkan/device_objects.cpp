// The public Vulkan helpers (device_objects.h) over the library's own owners.
#include "sparsemorph/vulkan/device_objects.h"

#include <cstring>
#include <string>

#include "sparsemorph/error.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/gpu_image.h"
#include "vulkan/vk_check.h"

namespace sparsemorph {

const char* vkResultName(VkResult result) { return vk::resultName(result); }

void checkVk(VkResult result, const char* call) {
  if (result == VK_SUCCESS) return;
  throw Error(std::string("Vulkan call failed: ") + call + " returned " + vk::resultName(result) + " (" +
              std::to_string(static_cast<int>(result)) + ")");
}

struct DeviceImage::Impl {
  vk::GpuImage image;
};

DeviceImage::DeviceImage(const GpuDevice& device, VkFormat format, VkImageUsageFlags usage,
                         VkSampleCountFlagBits samples, std::uint32_t width, std::uint32_t height,
                         VkImageAspectFlags aspect, const std::string& label)
    : impl_(std::make_unique<Impl>(Impl{vk::createImage(device, format, usage, samples, width, height, aspect, label)})) {}
DeviceImage::~DeviceImage() = default;
DeviceImage::DeviceImage(DeviceImage&&) noexcept = default;
DeviceImage& DeviceImage::operator=(DeviceImage&&) noexcept = default;
VkImage DeviceImage::image() const { return impl_->image.image.get(); }
VkImageView DeviceImage::view() const { return impl_->image.view.get(); }

struct HostBuffer::Impl {
  vk::GpuBuffer buffer;
};

HostBuffer::HostBuffer(const GpuDevice& device, VkDeviceSize size, VkBufferUsageFlags usage, const std::string& label)
    : impl_(std::make_unique<Impl>(Impl{vk::GpuBuffer(device, size, usage,
                    (usage & VK_BUFFER_USAGE_TRANSFER_DST_BIT) ? vk::MemoryUse::ReadBack : vk::MemoryUse::PerFrame, label)})) {}
HostBuffer::~HostBuffer() = default;
HostBuffer::HostBuffer(HostBuffer&&) noexcept = default;
HostBuffer& HostBuffer::operator=(HostBuffer&&) noexcept = default;
VkBuffer HostBuffer::buffer() const { return impl_->buffer.get(); }
VkDeviceSize HostBuffer::size() const { return impl_->buffer.size(); }
std::vector<std::byte> HostBuffer::read() const { return impl_->buffer.download(impl_->buffer.size()); }
void HostBuffer::write(std::span<const std::byte> bytes, VkDeviceSize offset) {
  if (offset > impl_->buffer.size() || bytes.size() > impl_->buffer.size() - offset) {
    throw Error("HostBuffer::write: " + std::to_string(bytes.size()) + " bytes at " + std::to_string(offset) +
                " past its " + std::to_string(impl_->buffer.size()));
  }
  if (bytes.empty()) return;  // memcpy from a null data() is undefined even for 0 bytes
  std::memcpy(static_cast<std::byte*>(impl_->buffer.mapped()) + offset, bytes.data(), bytes.size());
  impl_->buffer.flush(offset, bytes.size());
}

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags srcStage, VkAccessFlags srcAccess, VkPipelineStageFlags dstStage,
                  VkAccessFlags dstAccess) {
  vk::imageBarrier(cmd, image, aspect, from, to, srcStage, srcAccess, dstStage, dstAccess);
}

}  // namespace sparsemorph
