#pragma once
// Device memory that a group of objects may hold together: one asset's evaluators, morphs and
// renderer (PosedScene makes one per scene, SceneOptions::deviceBytes), or whatever an engine
// points at it. Every buffer and image the library allocates through a GpuDevice whose `budget`
// points here is counted while it lives; one that would pass the limit is refused as the device
// refuses VK_ERROR_OUT_OF_DEVICE_MEMORY: an Error naming what was being created, its size and
// the budget, with everything made before it released by its owner. Thread-safe.
#include <atomic>
#include <cstdint>

namespace sparsemorph {

struct FaultInjection;  // the tests' hook (engine/testing/fault_injection.h, not installed)

class DeviceMemoryBudget {
 public:
  explicit DeviceMemoryBudget(std::uint64_t limitBytes) : limit_(limitBytes) {}
  DeviceMemoryBudget(const DeviceMemoryBudget&) = delete;
  DeviceMemoryBudget& operator=(const DeviceMemoryBudget&) = delete;

  std::uint64_t limit() const { return limit_; }
  std::uint64_t used() const { return used_.load(); }             // bytes held now
  std::uint64_t peak() const { return peak_.load(); }
  std::uint64_t liveAllocations() const { return live_.load(); }  // allocations held now
  std::uint64_t allocationsMade() const { return made_.load(); }  // ever granted

  // The allocator's side (engine/src/vulkan): true and counted, or false when refused.
  bool reserve(std::uint64_t bytes);
  void release(std::uint64_t bytes);

 private:
  friend struct FaultInjection;
  std::uint64_t limit_;
  std::atomic<std::uint64_t> used_{0}, peak_{0}, live_{0}, made_{0};
  std::atomic<std::int64_t> failIn_{-1};
};

}  // namespace sparsemorph
