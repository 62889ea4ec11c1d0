#pragma once
// A VkBuffer with its own memory allocation, plus upload and read-back through a one-shot submit.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "sparsemorph/vulkan/gpu_device.h"
#include "sparsemorph/vulkan/memory_budget.h"
#include "vulkan/vk_handles.h"

namespace sparsemorph::vk {

enum class MemoryUse {
  DeviceLocal,  // GPU-only data; host-visible only where the device offers it (lavapipe, ReBAR)
  HostVisible,  // written by the host every frame (weights)
};

// The one memory-type chooser (buffers and images): the first type, in the driver's order of
// preference, that `allowedTypes` permits and that suits `use`. type is UINT32_MAX when none does.
struct MemoryChoice {
  std::uint32_t type = UINT32_MAX;
  VkMemoryPropertyFlags flags = 0;
  VkDeviceSize heapSize = 0;
};
MemoryChoice chooseMemory(VkPhysicalDevice physical, std::uint32_t allowedTypes, MemoryUse use);

// One allocation's share of a DeviceMemoryBudget (GpuDevice::budget), given back when it goes.
class BudgetCharge {
 public:
  BudgetCharge() = default;
  // Throws Error "cannot allocate <size> for <what>: out of device memory (budget ...)" when the
  // budget refuses; nothing when `budget` is null.
  BudgetCharge(DeviceMemoryBudget* budget, std::uint64_t bytes, const std::string& what);
  ~BudgetCharge();
  BudgetCharge(BudgetCharge&& other) noexcept;
  BudgetCharge& operator=(BudgetCharge&& other) noexcept;

 private:
  DeviceMemoryBudget* budget_ = nullptr;
  std::uint64_t bytes_ = 0;
};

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

  // Copies `bytes` to the start of the buffer: a memcpy when host-visible (and not forced),
  // else a staging buffer and a copy on the device's queue. Needs TRANSFER_DST usage for staging.
  void upload(std::span<const std::byte> bytes, bool forceStaging = false);
  // Reads `size` bytes from `offset` back (TRANSFER_SRC usage needed unless host-visible).
  std::vector<std::byte> download(VkDeviceSize size, VkDeviceSize offset = 0) const;

 private:
  GpuDevice device_{};
  VkDeviceSize size_ = 0;
  BudgetCharge charge_;  // released after the memory (members go in reverse order)
  DeviceMemory memory_;
  Buffer buffer_;
  void* mapped_ = nullptr;
  bool coherent_ = true;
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
