// The device features the evaluator's shaders need, in one place.
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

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
  return missing;
}

void enableRequiredFeatures(VkPhysicalDeviceFeatures& core, VkPhysicalDeviceVulkan12Features& v12) {
  core.shaderInt64 = VK_TRUE;
  core.shaderStorageBufferArrayDynamicIndexing = VK_TRUE;
  v12.shaderBufferInt64Atomics = VK_TRUE;
}

}  // namespace sparsemorph
