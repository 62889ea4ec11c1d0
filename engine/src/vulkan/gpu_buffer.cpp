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

BudgetCharge::BudgetCharge(DeviceMemoryBudget* budget, std::uint64_t bytes, const std::string& what) {
  if (!budget) return;
  if (!budget->reserve(bytes)) {
    throw Error("cannot allocate " + util::formatBytes(bytes) + " for " + what + ": out of device memory (budget of " +
                util::formatBytes(budget->limit()) + ", " + util::formatBytes(budget->used()) + " in use)");
  }
  budget_ = budget;
  bytes_ = bytes;
}
BudgetCharge::~BudgetCharge() {
  if (budget_) budget_->release(bytes_);
}
BudgetCharge::BudgetCharge(BudgetCharge&& other) noexcept
    : budget_(std::exchange(other.budget_, nullptr)), bytes_(other.bytes_) {}
BudgetCharge& BudgetCharge::operator=(BudgetCharge&& other) noexcept {
  if (this != &other) {
    if (budget_) budget_->release(bytes_);
    budget_ = std::exchange(other.budget_, nullptr);
    bytes_ = other.bytes_;
  }
  return *this;
}

MemoryChoice chooseMemory(VkPhysicalDevice physical, std::uint32_t allowedTypes, MemoryUse use) {
  VkPhysicalDeviceMemoryProperties props;
  vkGetPhysicalDeviceMemoryProperties(physical, &props);
  const VkMemoryPropertyFlags hostFlags = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  // Preference lists, best first. Drivers list memory types in order of performance.
  std::vector<std::pair<VkMemoryPropertyFlags, VkMemoryPropertyFlags>> wanted;  // (required, avoid)
  if (use == MemoryUse::DeviceLocal) {
    wanted = {{VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0}, {0, 0}};
  } else {
    wanted = {
        {hostFlags | VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0}, {hostFlags, 0}, {VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT, 0}};
  }
  for (const auto& [required, avoid] : wanted) {
    for (std::uint32_t i = 0; i < props.memoryTypeCount; ++i) {
      const VkMemoryPropertyFlags f = props.memoryTypes[i].propertyFlags;
      if ((allowedTypes & (1u << i)) && (f & required) == required && !(f & avoid)) {
        return {i, f, props.memoryHeaps[props.memoryTypes[i].heapIndex].size};
      }
    }
  }
  return {};
}

GpuBuffer::GpuBuffer(const GpuDevice& device, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use,
                     const std::string& label)
    : device_(device), size_(std::max<VkDeviceSize>(size, 16)) {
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
  const MemoryChoice choice = chooseMemory(device.physicalDevice, req.memoryTypeBits, use);
  if (choice.type == UINT32_MAX) {
    throw Error("cannot allocate " + util::formatBytes(req.size) + " for " + label +
                ": the device has no suitable memory type");
  }
  VkPhysicalDeviceMaintenance3Properties m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
  VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &m3};
  vkGetPhysicalDeviceProperties2(device.physicalDevice, &props2);
  if (req.size > choice.heapSize || req.size > m3.maxMemoryAllocationSize) {
    throw Error("cannot allocate " + util::formatBytes(req.size) + " for " + label + ": too little device memory (heap of " +
                util::formatBytes(choice.heapSize) + ", largest single allocation " +
                util::formatBytes(m3.maxMemoryAllocationSize) + ")");
  }
  charge_ = BudgetCharge(device.budget, req.size, label);
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = choice.type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  const VkResult result = vkAllocateMemory(device.device, &alloc, nullptr, &memory);
  if (result == VK_ERROR_OUT_OF_DEVICE_MEMORY || result == VK_ERROR_OUT_OF_HOST_MEMORY) {
    throw Error("cannot allocate " + util::formatBytes(req.size) + " for " + label + ": " + resultName(result) +
                " (heap of " + util::formatBytes(choice.heapSize) + ")");
  }
  VK_CHECK(result);
  memory_ = DeviceMemory(device.device, memory);
  VK_CHECK(vkBindBufferMemory(device.device, buffer, memory, 0));
  if (choice.flags & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT) {
    VK_CHECK(vkMapMemory(device.device, memory, 0, VK_WHOLE_SIZE, 0, &mapped_));
    coherent_ = (choice.flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
  }
}

GpuBuffer::~GpuBuffer() = default;  // unmapped implicitly by vkFreeMemory
GpuBuffer::GpuBuffer(GpuBuffer&& other) noexcept
    : device_(other.device_),
      size_(other.size_),
      charge_(std::move(other.charge_)),
      memory_(std::move(other.memory_)),
      buffer_(std::move(other.buffer_)),
      mapped_(std::exchange(other.mapped_, nullptr)),
      coherent_(other.coherent_) {}
GpuBuffer& GpuBuffer::operator=(GpuBuffer&& other) noexcept {
  if (this != &other) {
    buffer_ = std::move(other.buffer_);
    memory_ = std::move(other.memory_);
    charge_ = std::move(other.charge_);
    device_ = other.device_;
    size_ = other.size_;
    mapped_ = std::exchange(other.mapped_, nullptr);
    coherent_ = other.coherent_;
  }
  return *this;
}

void GpuBuffer::upload(std::span<const std::byte> bytes, bool forceStaging) {
  if (bytes.size() > size_) throw Error("internal: upload larger than its buffer");
  if (bytes.empty()) return;
  if (mapped_ && !forceStaging) {
    std::memcpy(mapped_, bytes.data(), bytes.size());
    if (!coherent_) {
      VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, nullptr, memory_.get(), 0, VK_WHOLE_SIZE};
      VK_CHECK(vkFlushMappedMemoryRanges(device_.device, 1, &range));
    }
    return;
  }
  GpuBuffer staging(device_, bytes.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::HostVisible,
                    "a staging buffer");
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
    staging = GpuBuffer(device_, size, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::HostVisible, "a read-back buffer");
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
  if (!source.coherent_) {
    VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, nullptr, source.memory_.get(), 0, VK_WHOLE_SIZE};
    VK_CHECK(vkInvalidateMappedMemoryRanges(device_.device, 1, &range));
  }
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
