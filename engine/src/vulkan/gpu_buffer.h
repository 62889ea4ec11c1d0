#pragma once
// A VkBuffer with its own memory allocation (device_memory.h places it), plus upload and read-back
// through a one-shot submit.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "sparsemorph/vulkan/gpu_device.h"
#include "sparsemorph/vulkan/memory_budget.h"
#include "vulkan/device_memory.h"
#include "vulkan/vk_handles.h"

namespace sparsemorph::vk {

class GpuBuffer {
 public:
  GpuBuffer() = default;
  // `label` names the buffer in out-of-memory errors. Throws Error when no heap can hold `size`.
  GpuBuffer(const GpuDevice& device, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use,
            const std::string& label);
  ~GpuBuffer();
  GpuBuffer(GpuBuffer&&) noexcept;
  GpuBuffer& operator=(GpuBuffer&&) noexcept;

  VkBuffer get() const { return buffer_.get(); }
  VkDeviceSize size() const { return size_; }
  bool hostVisible() const { return mapped_ != nullptr; }
  void* mapped() const { return mapped_; }
  // After host writes through mapped() / before host reads of what the device wrote: a flush or
  // an invalidation of the range where the memory is not coherent, nothing where it is.
  void flush(VkDeviceSize offset = 0, VkDeviceSize size = VK_WHOLE_SIZE) const;
  void invalidate(VkDeviceSize offset = 0, VkDeviceSize size = VK_WHOLE_SIZE) const;

  // Copies `bytes` to the start of the buffer: a memcpy when host-visible (and not forced),
  // else a staging buffer and a copy on the device's queue. Needs TRANSFER_DST usage for staging.
  void upload(std::span<const std::byte> bytes, bool forceStaging = false);
  // Reads `size` bytes from `offset` back (TRANSFER_SRC usage needed unless host-visible).
  std::vector<std::byte> download(VkDeviceSize size, VkDeviceSize offset = 0) const;

 private:
  GpuDevice device_{};
  VkDeviceSize size_ = 0;
  std::string label_;        // names the buffer in the errors of its staging and read-back
  MemoryAllocation memory_;  // released after the buffer (members go in reverse order)
  Buffer buffer_;
  void* mapped_ = nullptr;
};

// Records with `record` into a one-time command buffer on the device's queue, submits, waits.
void submitOneShot(const GpuDevice& device, const std::function<void(VkCommandBuffer)>& record);

// One command buffer and fence kept for repeated blocking submits (a render or benchmark loop):
// no pool, buffer or fence is created per frame, unlike submitOneShot.
class CommandRunner {
 public:
  CommandRunner() = default;
  explicit CommandRunner(const GpuDevice& device);
  // Resets the buffer, records with `record`, submits on the device's queue and waits.
  void run(const std::function<void(VkCommandBuffer)>& record);

 private:
  GpuDevice device_{};
  CommandPool pool_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  Fence fence_;
};


}  // namespace sparsemorph::vk
