#include "vulkan/gpu_buffer.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <utility>

#include "sparsemorph/error.h"
#include "util/text_format.h"
#include "vulkan/vk_check.h"

namespace sparsemorph::vk {
namespace {

// A wait that cannot hang forever: a device that needs this long is lost for our purposes.
constexpr std::uint64_t kFenceTimeoutNs = 120ull * 1000 * 1000 * 1000;

}  // namespace

GpuBuffer::GpuBuffer(const GpuDevice& device, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use,
                     const std::string& label)
    : device_(device), size_(std::max<VkDeviceSize>(size, 16)), label_(label) {
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = size_;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer buffer = VK_NULL_HANDLE;
  const VkResult created = vkCreateBuffer(device.device, &info, nullptr, &buffer);
  if (created == VK_ERROR_OUT_OF_DEVICE_MEMORY || created == VK_ERROR_OUT_OF_HOST_MEMORY) {
    throw Error("cannot create a buffer of " + util::formatBytes(size_) + " for " + label + ": too little device memory (" +
                resultName(created) + ")");
  }
  VK_CHECK(created);
  buffer_ = Buffer(device.device, buffer);
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device.device, buffer, &req);
  memory_ = allocateMemory(device, req, use, label);
  // One allocation per buffer, bound at 0: every offset alignment holds.
  VK_CHECK(vkBindBufferMemory(device.device, buffer, memory_.memory.get(), 0));
  if (use != MemoryUse::DeviceLocal || (memory_.flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)) {
    mapped_ = mapMemory(device, memory_, label);
  }
}

GpuBuffer::~GpuBuffer() = default;  // unmapped implicitly by vkFreeMemory
GpuBuffer::GpuBuffer(GpuBuffer&& other) noexcept
    : device_(other.device_),
      size_(other.size_),
      label_(std::move(other.label_)),
      memory_(std::move(other.memory_)),
      buffer_(std::move(other.buffer_)),
      mapped_(std::exchange(other.mapped_, nullptr)) {}
GpuBuffer& GpuBuffer::operator=(GpuBuffer&& other) noexcept {
  if (this != &other) {
    buffer_ = std::move(other.buffer_);
    memory_ = std::move(other.memory_);
    device_ = other.device_;
    size_ = other.size_;
    label_ = std::move(other.label_);
    mapped_ = std::exchange(other.mapped_, nullptr);
  }
  return *this;
}

void GpuBuffer::flush(VkDeviceSize offset, VkDeviceSize size) const {
  flushMemory(device_, memory_, offset, std::min(size, size_ - std::min(offset, size_)));
}
void GpuBuffer::invalidate(VkDeviceSize offset, VkDeviceSize size) const {
  invalidateMemory(device_, memory_, offset, std::min(size, size_ - std::min(offset, size_)));
}

void GpuBuffer::upload(std::span<const std::byte> bytes, bool forceStaging) {
  if (bytes.size() > size_) throw Error("internal: upload larger than its buffer");
  if (bytes.empty()) return;
  if (mapped_ && !forceStaging) {
    std::memcpy(mapped_, bytes.data(), bytes.size());
    flush(0, bytes.size());
    return;
  }
  GpuBuffer staging(device_, bytes.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::Upload,
                    "a staging buffer for " + label_);
  staging.upload(bytes);
  submitOneShot(device_, [&](VkCommandBuffer cmd) {
    const VkBufferCopy region{0, 0, bytes.size()};
    vkCmdCopyBuffer(cmd, staging.get(), buffer_.get(), 1, &region);
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_TRANSFER_WRITE_BIT,
                            VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 1, &barrier, 0,
                         nullptr, 0, nullptr);
  });
}

std::vector<std::byte> GpuBuffer::download(VkDeviceSize size, VkDeviceSize offset) const {
  offset = std::min(offset, size_);
  size = std::min(size, size_ - offset);
  std::vector<std::byte> out(size);
  if (size == 0) return out;
  // Device writes reach the host only through a dependency whose destination is HOST_READ;
  // a fence wait alone does not make them visible (Vulkan spec, "Host Write Ordering Guarantees").
  GpuBuffer staging;
  if (!mapped_) {
    staging = GpuBuffer(device_, size, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::ReadBack,
                        "a read-back buffer for " + label_);
  }
  submitOneShot(device_, [&](VkCommandBuffer cmd) {
    VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_MEMORY_WRITE_BIT,
                           VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_HOST_READ_BIT};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                         VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &before, 0, nullptr, 0,
                         nullptr);
    if (!mapped_) {
      const VkBufferCopy region{offset, 0, size};
      vkCmdCopyBuffer(cmd, buffer_.get(), staging.get(), 1, &region);
      VkMemoryBarrier after{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_TRANSFER_WRITE_BIT,
                            VK_ACCESS_HOST_READ_BIT};
      vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &after, 0, nullptr, 0,
                           nullptr);
    }
  });
  const GpuBuffer& source = mapped_ ? *this : staging;
  source.invalidate(mapped_ ? offset : 0, size);
  std::memcpy(out.data(), static_cast<const std::byte*>(source.mapped_) + (mapped_ ? offset : 0), size);
  return out;
}

CommandRunner::CommandRunner(const GpuDevice& device) : device_(device) {
  VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  poolInfo.queueFamilyIndex = device.queueFamilyIndex;
  VkCommandPool rawPool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateCommandPool(device.device, &poolInfo, nullptr, &rawPool));
  pool_ = CommandPool(device.device, rawPool);
  VkCommandBufferAllocateInfo allocInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  allocInfo.commandPool = rawPool;
  allocInfo.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  allocInfo.commandBufferCount = 1;
  VK_CHECK(vkAllocateCommandBuffers(device.device, &allocInfo, &cmd_));
  VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence rawFence = VK_NULL_HANDLE;
  VK_CHECK(vkCreateFence(device.device, &fenceInfo, nullptr, &rawFence));
  fence_ = Fence(device.device, rawFence);
}

void CommandRunner::run(const std::function<void(VkCommandBuffer)>& record) {
  if (cmd_ == VK_NULL_HANDLE) throw Error("the GPU device was lost earlier (a submission never finished)");
  VK_CHECK(vkResetCommandBuffer(cmd_, 0));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(cmd_, &begin));
  record(cmd_);
  VK_CHECK(vkEndCommandBuffer(cmd_));
  VkFence fence = fence_.get();
  VK_CHECK(vkResetFences(device_.device, 1, &fence));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd_;
  const VkResult submitted = vkQueueSubmit(device_.queue, 1, &submit, fence);
  if (submitted == VK_ERROR_DEVICE_LOST) throw Error("the GPU device was lost (VK_ERROR_DEVICE_LOST) at a submission");
  VK_CHECK(submitted);
  const VkResult waited = vkWaitForFences(device_.device, 1, &fence, VK_TRUE, kFenceTimeoutNs);
  if (waited == VK_ERROR_DEVICE_LOST) throw Error("the GPU device was lost (VK_ERROR_DEVICE_LOST) while waiting for a submission");
  if (waited == VK_TIMEOUT) {
    // The GPU still owns the command buffer and the fence: they are left to the device's
    // destruction rather than freed under it. The device is lost for our purposes.
    cmd_ = VK_NULL_HANDLE;
    (void)fence_.release();
    (void)pool_.release();
    throw Error("the GPU did not finish a submission within " + std::to_string(kFenceTimeoutNs / 1000000000ull) +
                " s: treated as a lost device (VK_TIMEOUT)");
  }
  VK_CHECK(waited);
}

void submitOneShot(const GpuDevice& device, const std::function<void(VkCommandBuffer)>& record) {
  CommandRunner(device).run(record);  // a pool, buffer and fence of its own, gone afterwards
}

}  // namespace sparsemorph::vk
