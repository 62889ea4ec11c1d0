#pragma once
// Device memory as a GPU engine places it (Vulkan Memory Allocator's "Recommended usage
// patterns"): GPU-only data in DEVICE_LOCAL memory, uploads staged through system memory,
// read-backs in HOST_CACHED memory, the BAR heap (DEVICE_LOCAL|HOST_VISIBLE) only for small data
// the host rewrites every frame. When a type's heap is full (its VK_EXT_memory_budget budget, a
// profile's heap size, or the driver's VK_ERROR_OUT_OF_DEVICE_MEMORY), the next acceptable type
// is tried. Every check a device profile adds (device_info.h) is made here.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "sparsemorph/vulkan/device_info.h"
#include "sparsemorph/vulkan/gpu_device.h"
#include "sparsemorph/vulkan/memory_budget.h"
#include "vulkan/vk_handles.h"

namespace sparsemorph::vk {

enum class MemoryUse {
  DeviceLocal,  // GPU-only data (written once through staging, or by the GPU)
  Upload,       // a staging buffer the host fills once: system memory, coherent
  ReadBack,     // the host reads what the GPU wrote: cached where the device has it
  PerFrame,     // small data the host rewrites every frame: the BAR heap first, coherent
};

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

// A profile's heap bytes and allocation count, given back when the memory goes.
class ProfileCharge {
 public:
  ProfileCharge() = default;
  ProfileCharge(std::shared_ptr<ProfileUsage> usage, std::uint32_t heap, std::uint64_t bytes);
  ~ProfileCharge();
  ProfileCharge(ProfileCharge&& other) noexcept = default;
  ProfileCharge& operator=(ProfileCharge&& other) noexcept;

 private:
  void release();
  std::shared_ptr<ProfileUsage> usage_;
  std::uint32_t heap_ = 0;
  std::uint64_t bytes_ = 0;
};

// One of the device's counted allocations (GpuDevice::allocations), given back when the memory goes.
class AllocationCount {
 public:
  AllocationCount() = default;
  explicit AllocationCount(DeviceAllocations* allocations) : allocations_(allocations) {
    if (allocations_) allocations_->live += 1;
  }
  ~AllocationCount() {
    if (allocations_) allocations_->live -= 1;
  }
  AllocationCount(AllocationCount&& other) noexcept : allocations_(std::exchange(other.allocations_, nullptr)) {}
  AllocationCount& operator=(AllocationCount&& other) noexcept {
    if (this != &other) {
      if (allocations_) allocations_->live -= 1;
      allocations_ = std::exchange(other.allocations_, nullptr);
    }
    return *this;
  }

 private:
  DeviceAllocations* allocations_ = nullptr;
};

struct MemoryAllocation {
  BudgetCharge charge;    // released after the memory (members go in reverse order)
  AllocationCount count;
  ProfileCharge profile;
  DeviceMemory memory;
  VkMemoryPropertyFlags flags = 0;  // of the type as presented
  VkDeviceSize size = 0;
  VkDeviceSize atom = 1;  // nonCoherentAtomSize, kept so that a flush queries nothing
};

// Memory for `req` placed for `use`; Error naming `label`, the size and why when none can be had.
MemoryAllocation allocateMemory(const GpuDevice& device, const VkMemoryRequirements& req, MemoryUse use,
                                const std::string& label);
// The memory's whole range mapped; Error naming the call when its type is not host-visible.
void* mapMemory(const GpuDevice& device, const MemoryAllocation& allocation, const std::string& label);
// Flush (host writes -> device) or invalidate (device writes -> host) of [offset, offset + size)
// where the memory is not coherent; nothing where it is. Offsets are rounded out to
// nonCoherentAtomSize, as the spec requires.
void flushMemory(const GpuDevice& device, const MemoryAllocation& allocation, VkDeviceSize offset, VkDeviceSize size);
void invalidateMemory(const GpuDevice& device, const MemoryAllocation& allocation, VkDeviceSize offset,
                      VkDeviceSize size);

// Error "<call>: <what> offset <offset> is not a multiple of <limit> (<alignment>) on '<device>'"
// unless `offset` is a multiple of `alignment`.
void checkAlignment(const GpuDevice& device, const std::string& call, VkDeviceSize offset, VkDeviceSize alignment,
                    const char* limit);
// Error "<who> needs <limit> >= <needed>; '<device>' has <value>" when value < needed.
void checkLimit(const GpuDevice& device, const std::string& who, const char* limit, std::uint64_t value,
                std::uint64_t needed);

}  // namespace sparsemorph::vk
