#pragma once
// The vulkan layer's public face: what the library needs from a VkDevice it does not own.
//
// Layer `vulkan/` owns every Vulkan object the library creates (one RAII owner per kind, in
// engine/src/vulkan/vk_handles.h), buffer and image memory, uploads and read-backs, and the
// headless Context (context.h). It uses nothing of the library above it.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace sparsemorph {

class DeviceMemoryBudget;  // memory_budget.h
struct DeviceInfo;          // device_info.h

// Device features the library's shaders and pipelines may use. Each morph method says which it
// needs (MethodInfo::needs); a GpuDevice says which its VkDevice was created with.
struct DeviceFeatures {
  bool shaderInt64 = false;                        // 64-bit integers (every shader that reads packed records)
  bool storageBufferArrayDynamicIndexing = false;  // arrays of storage buffers (the delta segments)
  bool shaderBufferInt64Atomics = false;           // Vulkan 1.2: the sparse accumulator
  bool subgroupArithmetic = false;                 // a property of the compute stage, nothing to enable
  bool dynamicRendering = false;                   // Vulkan 1.3: the renderer draws inside vkCmdBeginRendering
  bool fillModeNonSolid = false;                   // the renderer's wireframe overlay
  // Vulkan 1.3 (required there): the sparse passes ask for the subgroup size they are specialized
  // for (requiredSubgroupSize) and for full subgroups, where the device has these; else they run
  // at whatever size the driver picks, which the packed decoder's chunks handle.
  bool subgroupSizeControl = false;
  bool computeFullSubgroups = false;
};

// The memory allocations a device holds now, counted against maxMemoryAllocationCount before
// each vkAllocateMemory (a driver need not report passing it: past it is undefined). Context keeps
// one for its device; an engine may point GpuDevice::allocations at its own.
struct DeviceAllocations {
  std::atomic<std::uint32_t> live{0};
};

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
  // Optional: the device's allocations, counted (and refused past maxMemoryAllocationCount with an
  // Error naming it). Null: only a driver that reports VK_ERROR_TOO_MANY_OBJECTS refuses them.
  DeviceAllocations* allocations = nullptr;
  // The features the VkDevice was created with (enabledFeatures() reads them from the create
  // info), checked before a method or the renderer makes a pipeline that uses one. Unset: what
  // the physical device supports is assumed enabled. Context sets it.
  std::optional<DeviceFeatures> enabled;
  // Optional: the device as a profile presents it (device_info.h); Context sets it under
  // SPARSEMORPH_DEVICE_PROFILE. Null: the physical device as it is. Must outlive the device.
  const DeviceInfo* info = nullptr;
  // Optional: every pipeline the library makes goes through this cache (Context makes one and
  // keeps it in the cache directory between runs, docs/devices.md). Null: none.
  VkPipelineCache pipelineCache = VK_NULL_HANDLE;
};

// What the physical device supports (subgroupArithmetic: basic and arithmetic subgroup operations
// in compute shaders; dynamicRendering: Vulkan 1.3 or VK_KHR_dynamic_rendering's feature).
DeviceFeatures supportedFeatures(VkPhysicalDevice physicalDevice);
// The same, as the device's profile presents it (GpuDevice::info), else of its physical device.
DeviceFeatures supportedFeatures(const GpuDevice& device);
// The features a VkDeviceCreateInfo enables: pEnabledFeatures or a VkPhysicalDeviceFeatures2 in
// its pNext chain, and the Vulkan 1.2 / 1.3 feature structs there. Subgroup arithmetic, a
// property, is taken from `physicalDevice`.
DeviceFeatures enabledFeatures(VkPhysicalDevice physicalDevice, const VkDeviceCreateInfo& info);
// The features of `needs` the device lacks, each named with why: "shaderBufferInt64Atomics (not
// enabled on the VkDevice)" or "(the device does not support it)". Empty: it has them all.
std::vector<std::string> missingFeatures(const GpuDevice& device, const DeviceFeatures& needs);
// Throws Error "<who> needs <features> ... on '<device>'" when missingFeatures() is not empty.
void requireFeatures(const GpuDevice& device, const DeviceFeatures& needs, const std::string& who);

// A compute pipeline's subgroup size (VK_EXT_subgroup_size_control, core in Vulkan 1.3):
// `required` (0: the driver's choice) the size the device states, where subgroupSizeControl is
// enabled and the real device runs it in compute; `full` every subgroup whole, where
// computeFullSubgroups is enabled and `workgroupSize` is a multiple of it.
struct ComputeSubgroupSize {
  std::uint32_t required = 0;
  bool full = false;
};
ComputeSubgroupSize computeSubgroupSize(const GpuDevice& device, std::uint32_t workgroupSize);

// Everything any method and the renderer use where the device has it.
DeviceFeatures libraryFeatures();
// What the library cannot do without: dynamic indexing of storage-buffer arrays (the delta
// segments) and dynamicRendering (the renderer). The rest of libraryFeatures() is used where
// present (64-bit integers and atomics: sparse's fastest build; subgroup size control; the
// wireframe), and a method that needs one refuses by name where it is not.
DeviceFeatures essentialFeatures();
// Those of essentialFeatures() a physical device lacks (empty: the library runs there; "Vulkan
// 1.2" first when it is older).
std::vector<std::string> missingDeviceFeatures(VkPhysicalDevice physicalDevice);
VkPhysicalDeviceSubgroupProperties subgroupProperties(VkPhysicalDevice physicalDevice);
// Sets in the structs an engine passes to vkCreateDevice every feature of libraryFeatures() that
// `physicalDevice` supports (v13: dynamicRendering, subgroupSizeControl, computeFullSubgroups,
// where given), leaving the engine's own flags as they are.
void enableRequiredFeatures(VkPhysicalDevice physicalDevice, VkPhysicalDeviceFeatures& core,
                            VkPhysicalDeviceVulkan12Features& v12, VkPhysicalDeviceVulkan13Features* v13 = nullptr);
// The same without asking the device: shaderInt64, shaderStorageBufferArrayDynamicIndexing and
// shaderBufferInt64Atomics, for a device known to have them (vkCreateDevice fails where it does not).
void enableRequiredFeatures(VkPhysicalDeviceFeatures& core, VkPhysicalDeviceVulkan12Features& v12);

}  // namespace sparsemorph
