// The device features the evaluator's shaders need, in one place.
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

VkPhysicalDeviceSubgroupProperties subgroupProperties(VkPhysicalDevice physicalDevice) {
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &subgroup};
  vkGetPhysicalDeviceProperties2(physicalDevice, &props);
  return subgroup;
}

std::vector<std::string> missingDeviceFeatures(VkPhysicalDevice physicalDevice) {
  VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
  vkGetPhysicalDeviceFeatures2(physicalDevice, &features);
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(physicalDevice, &props);
  std::vector<std::string> missing;
  if (props.apiVersion < VK_API_VERSION_1_2) missing.emplace_back("Vulkan 1.2");
  if (!features.features.shaderInt64) missing.emplace_back("shaderInt64");
  if (!features.features.shaderStorageBufferArrayDynamicIndexing) {
    missing.emplace_back("shaderStorageBufferArrayDynamicIndexing");
  }
  if (!v12.shaderBufferInt64Atomics) missing.emplace_back("shaderBufferInt64Atomics");
  const VkPhysicalDeviceSubgroupProperties subgroup = subgroupProperties(physicalDevice);
  const VkSubgroupFeatureFlags ops = VK_SUBGROUP_FEATURE_BASIC_BIT | VK_SUBGROUP_FEATURE_ARITHMETIC_BIT;
  if (!(subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) || (subgroup.supportedOperations & ops) != ops) {
    missing.emplace_back("subgroup arithmetic in compute shaders");
  }
  return missing;
}

void enableRequiredFeatures(VkPhysicalDeviceFeatures& core, VkPhysicalDeviceVulkan12Features& v12) {
  core.shaderInt64 = VK_TRUE;
  core.shaderStorageBufferArrayDynamicIndexing = VK_TRUE;
  v12.shaderBufferInt64Atomics = VK_TRUE;
}

}  // namespace sparsemorph
