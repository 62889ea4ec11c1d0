#include "vulkan/device_memory.h"

#include <algorithm>
#include <utility>
#include <vector>

#include "sparsemorph/error.h"
#include "util/text_format.h"
#include "vulkan/vk_check.h"

namespace sparsemorph::vk {
namespace {

constexpr VkMemoryPropertyFlags DL = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
constexpr VkMemoryPropertyFlags HV = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
constexpr VkMemoryPropertyFlags HC = VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
constexpr VkMemoryPropertyFlags CACHED = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;

struct Want {
  VkMemoryPropertyFlags required;
  VkMemoryPropertyFlags avoid;
};

std::vector<Want> preferences(MemoryUse use) {
  switch (use) {
    case MemoryUse::DeviceLocal:  // device-only first; host memory when the device's is full
      return {{DL, HV}, {DL, 0}, {0, 0}};
    case MemoryUse::Upload:  // system memory, not the BAR window
      return {{HV | HC, DL}, {HV | HC, 0}};
    case MemoryUse::ReadBack:  // cached reads; write-combined ones are ~10x slower on a CPU
      return {{HV | CACHED, DL}, {HV | CACHED, 0}, {HV | HC, DL}, {HV | HC, 0}};
    case MemoryUse::PerFrame:  // coherent, so a per-frame write needs no flush
      return {{DL | HV | HC, 0}, {HV | HC, 0}};
  }
  return {};
}

// The presented types `use` accepts among those the real requirements allow, best first.
std::vector<std::uint32_t> candidates(const DeviceInfo& info, std::uint32_t realAllowed, MemoryUse use) {
  std::vector<std::uint32_t> out;
  for (const Want& w : preferences(use)) {
    for (std::uint32_t t = 0; t < info.memory.memoryTypeCount; ++t) {
      const VkMemoryPropertyFlags f = info.memory.memoryTypes[t].propertyFlags;
      const bool allowed = (realAllowed >> info.realMemoryType[t]) & 1u;
      if (allowed && (f & w.required) == w.required && !(f & w.avoid) &&
          std::find(out.begin(), out.end(), t) == out.end()) {
        out.push_back(t);
      }
    }
  }
  return out;
}

// Bytes a heap can still give: the profile's own accounting, else VK_EXT_memory_budget's budget
// less its usage, else the heap's size (the driver says when it is full).
VkDeviceSize heapRoom(const GpuDevice& device, const DeviceInfo& info, std::uint32_t heap) {
  const VkDeviceSize size = info.memory.memoryHeaps[heap].size;
  if (info.usage) return size - std::min<VkDeviceSize>(size, info.usage->heapBytes[heap].load());
  if (!info.memoryBudgetExtension) return size;
  VkPhysicalDeviceMemoryBudgetPropertiesEXT budget{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_BUDGET_PROPERTIES_EXT};
  VkPhysicalDeviceMemoryProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_PROPERTIES_2, &budget};
  vkGetPhysicalDeviceMemoryProperties2(device.physicalDevice, &props);
  return budget.heapBudget[heap] - std::min(budget.heapBudget[heap], budget.heapUsage[heap]);
}

std::string deviceLabel(const DeviceInfo& info) { return std::string("'") + info.properties.deviceName + "'"; }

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

ProfileCharge::ProfileCharge(std::shared_ptr<ProfileUsage> usage, std::uint32_t heap, std::uint64_t bytes)
    : usage_(std::move(usage)), heap_(heap), bytes_(bytes) {
  usage_->heapBytes[heap_] += bytes_;
  usage_->allocations += 1;
}
ProfileCharge::~ProfileCharge() { release(); }
ProfileCharge& ProfileCharge::operator=(ProfileCharge&& other) noexcept {
  if (this != &other) {
    release();
    usage_ = std::move(other.usage_);
    heap_ = other.heap_;
    bytes_ = other.bytes_;
  }
  return *this;
}
void ProfileCharge::release() {
  if (!usage_) return;
  usage_->heapBytes[heap_] -= bytes_;
  usage_->allocations -= 1;
  usage_.reset();
}

MemoryAllocation allocateMemory(const GpuDevice& device, const VkMemoryRequirements& req, MemoryUse use,
                                const std::string& label) {
  const DeviceInfo info = describeDevice(device);
  const std::string what = util::formatBytes(req.size) + " for " + label;
  const std::vector<std::uint32_t> types = candidates(info, req.memoryTypeBits, use);
  if (types.empty()) throw Error("cannot allocate " + what + ": the device has no suitable memory type");
  if (req.size > info.maxMemoryAllocationSize) {
    throw Error("cannot allocate " + what + ": too little device memory (largest single allocation " +
                util::formatBytes(info.maxMemoryAllocationSize) + " on " + deviceLabel(info) + ")");
  }
  if (info.usage && info.usage->allocations.load() >= info.properties.limits.maxMemoryAllocationCount) {
    throw Error("cannot allocate " + what + ": maxMemoryAllocationCount (" +
                std::to_string(info.properties.limits.maxMemoryAllocationCount) + ") of " + deviceLabel(info) +
                " reached");
  }
  const std::uint32_t countLimit = info.properties.limits.maxMemoryAllocationCount;
  if (device.allocations && device.allocations->live.load() >= countLimit) {
    throw Error("cannot allocate " + what + ": the device's maxMemoryAllocationCount (" + std::to_string(countLimit) +
                ") is reached (" + std::to_string(device.allocations->live.load()) + " allocations live on " +
                deviceLabel(info) + ")");
  }
  MemoryAllocation out;
  out.charge = BudgetCharge(device.budget, req.size, label);
  std::string tried;
  for (const std::uint32_t type : types) {
    const std::uint32_t heap = info.memory.memoryTypes[type].heapIndex;
    const VkDeviceSize heapSize = info.memory.memoryHeaps[heap].size;
    tried += (tried.empty() ? "" : ", ") + std::string("heap of ") + util::formatBytes(heapSize);
    if (req.size > heapRoom(device, info, heap)) continue;  // full: the next acceptable type
    VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    alloc.allocationSize = req.size;
    alloc.memoryTypeIndex = info.realMemoryType[type];
    VkDeviceMemory memory = VK_NULL_HANDLE;
    const VkResult result = vkAllocateMemory(device.device, &alloc, nullptr, &memory);
    if (result == VK_ERROR_OUT_OF_DEVICE_MEMORY || result == VK_ERROR_OUT_OF_HOST_MEMORY) {
      tried += std::string(" (") + resultName(result) + ")";
      continue;
    }
    if (result == VK_ERROR_TOO_MANY_OBJECTS) {
      throw Error("cannot allocate " + what + ": the device's maxMemoryAllocationCount (" +
                  std::to_string(info.properties.limits.maxMemoryAllocationCount) + ") is reached");
    }
    VK_CHECK(result);
    out.memory = DeviceMemory(device.device, memory);
    out.count = AllocationCount(device.allocations);
    if (info.usage) out.profile = ProfileCharge(info.usage, heap, req.size);
    out.flags = info.memory.memoryTypes[type].propertyFlags;
    out.size = req.size;
    out.atom = std::max<VkDeviceSize>(info.properties.limits.nonCoherentAtomSize, 1);
    return out;
  }
  throw Error("cannot allocate " + what + ": too little device memory (" + tried + ")");
}

void* mapMemory(const GpuDevice& device, const MemoryAllocation& allocation, const std::string& label) {
  if (!(allocation.flags & HV)) {
    throw Error("vkMapMemory: " + label + " lives in memory that " + deviceLabel(describeDevice(device)) +
                " does not make host-visible");
  }
  void* mapped = nullptr;
  VK_CHECK(vkMapMemory(device.device, allocation.memory.get(), 0, VK_WHOLE_SIZE, 0, &mapped));
  return mapped;
}

namespace {
VkMappedMemoryRange atomRange(const MemoryAllocation& allocation, VkDeviceSize offset, VkDeviceSize size) {
  const VkDeviceSize atom = allocation.atom;
  const VkDeviceSize begin = offset / atom * atom;
  const VkDeviceSize end = std::min(allocation.size, (offset + size + atom - 1) / atom * atom);
  // The range ends at a multiple of the atom or at the end of the memory, as the spec requires.
  return {VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, nullptr, allocation.memory.get(), begin,
          end == allocation.size ? VK_WHOLE_SIZE : end - begin};
}
}  // namespace

void flushMemory(const GpuDevice& device, const MemoryAllocation& allocation, VkDeviceSize offset, VkDeviceSize size) {
  if (allocation.flags & HC || size == 0) return;
  const VkMappedMemoryRange range = atomRange(allocation, offset, size);
  VK_CHECK(vkFlushMappedMemoryRanges(device.device, 1, &range));
}

void invalidateMemory(const GpuDevice& device, const MemoryAllocation& allocation, VkDeviceSize offset,
                      VkDeviceSize size) {
  if (allocation.flags & HC || size == 0) return;
  const VkMappedMemoryRange range = atomRange(allocation, offset, size);
  VK_CHECK(vkInvalidateMappedMemoryRanges(device.device, 1, &range));
}

void checkAlignment(const GpuDevice& device, const std::string& call, VkDeviceSize offset, VkDeviceSize alignment,
                    const char* limit) {
  if (alignment == 0 || offset % alignment == 0) return;
  throw Error(call + ": offset " + std::to_string(offset) + " is not a multiple of " + limit + " (" +
              std::to_string(alignment) + ") on " + deviceLabel(describeDevice(device)));
}

void checkLimit(const GpuDevice& device, const std::string& who, const char* limit, std::uint64_t value,
                std::uint64_t needed) {
  if (value >= needed) return;
  throw Error(who + " needs " + limit + " >= " + std::to_string(needed) + "; " + deviceLabel(describeDevice(device)) +
              " has " + std::to_string(value));
}

}  // namespace sparsemorph::vk
