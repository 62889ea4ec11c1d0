#pragma once
// The one seam through which the library reads a physical device: its properties and limits,
// subgroup properties, features, format support, memory heaps and types, queue families.
//
// A device profile (SPARSEMORPH_DEVICE_PROFILE=NAME or ContextOptions::profile) presents the real
// device (lavapipe, here) as another device would look: each limit is the stricter of the
// profile's and the real device's, a feature is there only where both have it, formats are
// masked to what the profile guarantees, and the memory heaps and types are the profile's, each
// pretended type mapped onto a real one. Under a profile the library checks its own use against
// the profile (the validation layer checks only against the real device): mapping memory the
// profile calls device-only, binding, copying, flushing or describing a buffer at an offset its
// alignment forbids, a heap or the allocation count overdrawn are Errors naming the call.
// docs/devices.md lists the profiles and which device each copies.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

// What a profile has allocated, per pretended heap and in all (its own accounting: the real
// device has one heap and no allocation count worth the name).
struct ProfileUsage {
  std::atomic<std::uint64_t> heapBytes[VK_MAX_MEMORY_HEAPS] = {};
  std::atomic<std::uint64_t> allocations{0};
};

struct DeviceInfo {
  std::string profile;  // empty: the physical device as it is
  std::string copies;   // the device whose report a profile's numbers come from
  VkPhysicalDeviceProperties properties{};  // name, type, apiVersion, limits (as presented)
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkDeviceSize maxMemoryAllocationSize = 0;
  VkPhysicalDeviceMemoryProperties memory{};
  std::uint32_t realMemoryType[VK_MAX_MEMORY_TYPES] = {};  // pretended type -> the device's own
  DeviceFeatures supported;
  std::vector<VkQueueFamilyProperties> queueFamilies;
  bool memoryBudgetExtension = false;  // VK_EXT_memory_budget offered
  bool mandatoryFormatsOnly = false;   // formats masked to the spec's required support
  std::shared_ptr<ProfileUsage> usage;  // set under a profile
};

// The device as the library sees it: `device.info` (a profile) or the physical device queried.
DeviceInfo describeDevice(const GpuDevice& device);
// The physical device as it is (no profile).
DeviceInfo queryPhysicalDevice(VkPhysicalDevice physicalDevice);
// The format's support as presented (masked under a profile that guarantees only the spec's).
VkFormatProperties formatProperties(const GpuDevice& device, VkFormat format);

// The profiles by name ("vulkan-minimum", "nvidia-like", ...), for usage messages.
std::vector<std::string> deviceProfileNames();
// `real` as the named profile presents it. Throws RequestError listing the names when unknown.
DeviceInfo applyDeviceProfile(const DeviceInfo& real, const std::string& name);

}  // namespace sparsemorph
