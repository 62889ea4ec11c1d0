#pragma once
// The vulkan layer's public face: what the library needs from a VkDevice it does not own.
//
// Layer `vulkan/` owns every Vulkan object the library creates (one RAII owner per kind, in
// engine/src/vulkan/vk_handles.h), buffer and image memory, uploads and read-backs, and the
// headless Context (context.h). It uses nothing of the library above it.
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace sparsemorph {

class DeviceMemoryBudget;  // memory_budget.h

// What the library needs from a device it does not own. An engine passes its own handles; the
// queue is used only for one-time uploads and for the blocking read-back helpers, never per frame.
struct GpuDevice {
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  std::uint32_t queueFamilyIndex = 0;
  // Optional: every buffer and image made through this device is counted against it (and must
  // not outlive it). Null: only the device's own limits apply.
  DeviceMemoryBudget* budget = nullptr;
};

// The evaluator needs these features enabled on the VkDevice (Vulkan 1.2):
//   shaderInt64, shaderStorageBufferArrayDynamicIndexing (core), shaderBufferInt64Atomics (1.2),
//   and subgroup arithmetic in compute shaders (a property, nothing to enable).
// missingDeviceFeatures() names those a physical device lacks (empty: all supported);
// enableRequiredFeatures() sets them in the structs an engine passes to vkCreateDevice.
std::vector<std::string> missingDeviceFeatures(VkPhysicalDevice physicalDevice);
VkPhysicalDeviceSubgroupProperties subgroupProperties(VkPhysicalDevice physicalDevice);
void enableRequiredFeatures(VkPhysicalDeviceFeatures& core, VkPhysicalDeviceVulkan12Features& v12);

}  // namespace sparsemorph
