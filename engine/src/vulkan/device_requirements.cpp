// The device features the library's shaders and pipelines use, what a device supports and what
// its creator enabled, in one place (gpu_device.h).
#include <cstring>

#include "sparsemorph/error.h"
#include "sparsemorph/vulkan/device_info.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {
namespace {

struct FeatureField {
  bool DeviceFeatures::*field;
  const char* name;
};
constexpr FeatureField kFields[] = {
    {&DeviceFeatures::shaderInt64, "shaderInt64"},
    {&DeviceFeatures::storageBufferArrayDynamicIndexing, "shaderStorageBufferArrayDynamicIndexing"},
    {&DeviceFeatures::shaderBufferInt64Atomics, "shaderBufferInt64Atomics"},
    {&DeviceFeatures::subgroupArithmetic, "subgroup arithmetic in compute shaders"},
    {&DeviceFeatures::dynamicRendering, "dynamicRendering"},
    {&DeviceFeatures::fillModeNonSolid, "fillModeNonSolid"},
    {&DeviceFeatures::subgroupSizeControl, "subgroupSizeControl"},
    {&DeviceFeatures::computeFullSubgroups, "computeFullSubgroups"},
};

bool hasSubgroupArithmetic(VkPhysicalDevice physicalDevice) {
  const VkPhysicalDeviceSubgroupProperties subgroup = subgroupProperties(physicalDevice);
  const VkSubgroupFeatureFlags ops = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT;
  return (subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) && (subgroup.supportedOperations & ops) == ops;
}

}  // namespace

VkPhysicalDeviceSubgroupProperties subgroupProperties(VkPhysicalDevice physicalDevice) {
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &subgroup};
  vkGetPhysicalDeviceProperties2(physicalDevice, &props);
  return subgroup;
}

DeviceFeatures supportedFeatures(VkPhysicalDevice physicalDevice) {
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(physicalDevice, &props);
  VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  if (props.apiVersion >= VK_API_VERSION_1_3) v12.pNext = &v13;
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
  DeviceFeatures f;
  if (props.apiVersion < VK_API_VERSION_1_2) {
    VkPhysicalDeviceFeatures core;
    vkGetPhysicalDeviceFeatures(physicalDevice, &core);
    f.shaderInt64 = core.shaderInt64;
    f.storageBufferArrayDynamicIndexing = core.shaderStorageBufferArrayDynamicIndexing;
    f.fillModeNonSolid = core.fillModeNonSolid;
    return f;
  }
  vkGetPhysicalDeviceFeatures2(physicalDevice, &features);
  f.shaderInt64 = features.features.shaderInt64;
  f.storageBufferArrayDynamicIndexing = features.features.shaderStorageBufferArrayDynamicIndexing;
  f.fillModeNonSolid = features.features.fillModeNonSolid;
  f.shaderBufferInt64Atomics = v12.shaderBufferInt64Atomics;
  f.subgroupArithmetic = hasSubgroupArithmetic(physicalDevice);
  f.dynamicRendering = v13.dynamicRendering;
  f.subgroupSizeControl = v13.subgroupSizeControl;
  f.computeFullSubgroups = v13.computeFullSubgroups;
  return f;
}

DeviceFeatures enabledFeatures(VkPhysicalDevice physicalDevice, const VkDeviceCreateInfo& info) {
  DeviceFeatures f;
  const auto takeCore = [&f](const VkPhysicalDeviceFeatures& core) {
    f.shaderInt64 = core.shaderInt64;
    f.storageBufferArrayDynamicIndexing = core.shaderStorageBufferArrayDynamicIndexing;
    f.fillModeNonSolid = core.fillModeNonSolid;
  };
  if (info.pEnabledFeatures) takeCore(*info.pEnabledFeatures);
  for (auto* s = static_cast<const VkBaseInStructure*>(info.pNext); s; s = s->pNext) {
    switch (s->sType) {
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2:
        takeCore(reinterpret_cast<const VkPhysicalDeviceFeatures2*>(s)->features);
        break;
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES:
        f.shaderBufferInt64Atomics = reinterpret_cast<const VkPhysicalDeviceVulkan12Features*>(s)->shaderBufferInt64Atomics;
        break;
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_INT64_FEATURES:
        f.shaderBufferInt64Atomics =
            reinterpret_cast<const VkPhysicalDeviceShaderAtomicInt64Features*>(s)->shaderBufferInt64Atomics;
        break;
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES: {
        const auto* v13 = reinterpret_cast<const VkPhysicalDeviceVulkan13Features*>(s);
        f.dynamicRendering = v13->dynamicRendering;
        f.subgroupSizeControl = v13->subgroupSizeControl;
        f.computeFullSubgroups = v13->computeFullSubgroups;
        break;
      }
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_FEATURES: {
        const auto* control = reinterpret_cast<const VkPhysicalDeviceSubgroupSizeControlFeatures*>(s);
        f.subgroupSizeControl = control->subgroupSizeControl;
        f.computeFullSubgroups = control->computeFullSubgroups;
        break;
      }
      case VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DYNAMIC_RENDERING_FEATURES:
        f.dynamicRendering = reinterpret_cast<const VkPhysicalDeviceDynamicRenderingFeatures*>(s)->dynamicRendering;
        break;
      default:
        break;
    }
  }
  f.subgroupArithmetic = hasSubgroupArithmetic(physicalDevice);
  return f;
}

std::vector<std::string> missingFeatures(const GpuDevice& device, const DeviceFeatures& needs) {
  const DeviceFeatures supported = supportedFeatures(device);
  const DeviceFeatures enabled = device.enabled.value_or(supported);
  std::vector<std::string> missing;
  for (const FeatureField& f : kFields) {
    if (!(needs.*f.field)) continue;
    if (!(supported.*f.field)) {
      missing.push_back(std::string(f.name) + " (the device does not support it)");
    } else if (!(enabled.*f.field)) {
      missing.push_back(std::string(f.name) + " (not enabled on the VkDevice)");
    }
  }
  return missing;
}

void requireFeatures(const GpuDevice& device, const DeviceFeatures& needs, const std::string& who) {
  const std::vector<std::string> missing = missingFeatures(device, needs);
  if (missing.empty()) return;
  std::string list;
  for (const std::string& m : missing) list += (list.empty() ? "" : ", ") + m;
  throw Error(who + " needs " + list + " on '" + describeDevice(device).properties.deviceName +
              "' (enableRequiredFeatures() turns on what the library uses)");
}

DeviceFeatures libraryFeatures() {
  return {.shaderInt64 = true,
          .storageBufferArrayDynamicIndexing = true,
          .shaderBufferInt64Atomics = true,
          .subgroupArithmetic = true,
          .dynamicRendering = true,
          .subgroupSizeControl = true,
          .computeFullSubgroups = true};
}

ComputeSubgroupSize computeSubgroupSize(const GpuDevice& device, std::uint32_t workgroupSize) {
  const DeviceFeatures on = device.enabled.value_or(supportedFeatures(device.physicalDevice));
  VkPhysicalDeviceProperties base;
  vkGetPhysicalDeviceProperties(device.physicalDevice, &base);
  if (!on.subgroupSizeControl || base.apiVersion < VK_API_VERSION_1_3) return {};
  VkPhysicalDeviceVulkan13Properties v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &v13};
  vkGetPhysicalDeviceProperties2(device.physicalDevice, &props);
  // The size stated (a profile's, under one), where the real device can run it.
  const std::uint32_t stated = describeDevice(device).subgroup.subgroupSize;
  if (!(v13.requiredSubgroupSizeStages & VK_SHADER_STAGE_COMPUTE_BIT) || stated < v13.minSubgroupSize ||
      stated > v13.maxSubgroupSize) {
    return {};
  }
  ComputeSubgroupSize out;
  out.required = stated;
  out.full = on.computeFullSubgroups && workgroupSize % stated == 0 &&
             workgroupSize / stated <= v13.maxComputeWorkgroupSubgroups;
  return out;
}

std::vector<std::string> missingDeviceFeatures(VkPhysicalDevice physicalDevice) {
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(physicalDevice, &props);
  std::vector<std::string> missing;
  if (props.apiVersion < VK_API_VERSION_1_2) missing.emplace_back("Vulkan 1.2");
  const DeviceFeatures supported = supportedFeatures(physicalDevice);
  const DeviceFeatures needs = essentialFeatures();
  for (const FeatureField& f : kFields) {
    if (needs.*f.field && !(supported.*f.field)) missing.emplace_back(f.name);
  }
  return missing;
}

DeviceFeatures essentialFeatures() { return {.storageBufferArrayDynamicIndexing = true, .dynamicRendering = true}; }

void enableRequiredFeatures(VkPhysicalDeviceFeatures& core, VkPhysicalDeviceVulkan12Features& v12) {
  core.shaderInt64 = VK_TRUE;
  core.shaderStorageBufferArrayDynamicIndexing = VK_TRUE;
  v12.shaderBufferInt64Atomics = VK_TRUE;
}

void enableRequiredFeatures(VkPhysicalDevice physicalDevice, VkPhysicalDeviceFeatures& core,
                            VkPhysicalDeviceVulkan12Features& v12, VkPhysicalDeviceVulkan13Features* v13) {
  const DeviceFeatures s = supportedFeatures(physicalDevice);
  if (s.shaderInt64) core.shaderInt64 = VK_TRUE;
  if (s.storageBufferArrayDynamicIndexing) core.shaderStorageBufferArrayDynamicIndexing = VK_TRUE;
  if (s.fillModeNonSolid) core.fillModeNonSolid = VK_TRUE;
  if (s.shaderBufferInt64Atomics) v12.shaderBufferInt64Atomics = VK_TRUE;
  if (!v13) return;
  if (s.dynamicRendering) v13->dynamicRendering = VK_TRUE;
  if (s.subgroupSizeControl) v13->subgroupSizeControl = VK_TRUE;
  if (s.computeFullSubgroups) v13->computeFullSubgroups = VK_TRUE;
}

}  // namespace sparsemorph
