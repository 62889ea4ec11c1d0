// An engine's own VkInstance, VkDevice and command buffer, made without sparsemorph::Context:
// the evaluator records into them. Validation stays on through a messenger of the test's own.
#include <atomic>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "gpu_test_support.h"

namespace sparsemorph::test {
namespace {

std::atomic<int> g_messages{0};

VKAPI_ATTR VkBool32 VKAPI_CALL countMessage(VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                            const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
  ADD_FAILURE() << "validation: " << data->pMessage;
  g_messages.fetch_add(1);
  return VK_FALSE;
}

// The engine's instance: the validation layer with synchronization validation, its messages counted.
void createEngineInstance(VkInstance& instance) {
  VkDebugUtilsMessengerCreateInfoEXT messengerInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  messengerInfo.messageSeverity =
      VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                              VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                              VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messengerInfo.pfnUserCallback = countMessage;
  const VkValidationFeatureEnableEXT sync = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT, &messengerInfo};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = &sync;
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.apiVersion = VK_API_VERSION_1_3;  // an engine on a newer API version than the library's
  const char* layer = "VK_LAYER_KHRONOS_validation";
  const char* extension = VK_EXT_DEBUG_UTILS_EXTENSION_NAME;
  VkInstanceCreateInfo instanceInfo{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, &features};
  instanceInfo.pApplicationInfo = &app;
  instanceInfo.enabledLayerCount = 1;
  instanceInfo.ppEnabledLayerNames = &layer;
  instanceInfo.enabledExtensionCount = 1;
  instanceInfo.ppEnabledExtensionNames = &extension;
  ASSERT_EQ(vkCreateInstance(&instanceInfo, nullptr, &instance), VK_SUCCESS);
}

TEST(Embedding, EvaluatorRecordsIntoAnEnginesOwnDeviceAndCommandBuffer) {
  VkInstance instance = VK_NULL_HANDLE;
  createEngineInstance(instance);
  ASSERT_NE(instance, VK_NULL_HANDLE);

  std::uint32_t count = 1;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  ASSERT_GE(vkEnumeratePhysicalDevices(instance, &count, &physical), 0);
  ASSERT_TRUE(missingDeviceFeatures(physical).empty());

  // The engine's own feature chain, with the library's requirements merged in.
  VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
  v13.synchronization2 = VK_TRUE;
  VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES, &v13};
  v12.timelineSemaphore = VK_TRUE;
  VkPhysicalDeviceFeatures2 features2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
  enableRequiredFeatures(physical, features2.features, v12, &v13);
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queueInfo{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queueInfo.queueFamilyIndex = 0;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;
  VkDeviceCreateInfo deviceInfo{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features2};
  deviceInfo.queueCreateInfoCount = 1;
  deviceInfo.pQueueCreateInfos = &queueInfo;
  VkDevice device = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateDevice(physical, &deviceInfo, nullptr, &device), VK_SUCCESS);
  VkQueue queue = VK_NULL_HANDLE;
  vkGetDeviceQueue(device, 0, 0, &queue);

  VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  VkCommandPool pool = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateCommandPool(device, &poolInfo, nullptr, &pool), VK_SUCCESS);
  VkCommandBufferAllocateInfo cmdInfo{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  cmdInfo.commandPool = pool;
  cmdInfo.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  ASSERT_EQ(vkAllocateCommandBuffers(device, &cmdInfo, &cmd), VK_SUCCESS);
  VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateFence(device, &fenceInfo, nullptr, &fence), VK_SUCCESS);

  {
    const MorphMesh mesh = makeProceduralMesh({.vertices = 6000, .targets = 16, .density = 0.1, .seed = 21});
    MorphEvaluator evaluator(GpuDevice{physical, device, queue, 0}, mesh);
    MorphInstance instance = evaluator.createInstance();
    // Two frames through the engine's command buffer, the second with other weights.
    for (int frame = 0; frame < 2; ++frame) {
      const auto weights = makeRandomWeights(16, 4 + 4 * frame, 30 + frame);
      instance.setWeights(weights);
      VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
      ASSERT_EQ(vkBeginCommandBuffer(cmd, &begin), VK_SUCCESS);
      instance.record(cmd);
      ASSERT_EQ(vkEndCommandBuffer(cmd), VK_SUCCESS);
      VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
      submit.commandBufferCount = 1;
      submit.pCommandBuffers = &cmd;
      ASSERT_EQ(vkQueueSubmit(queue, 1, &submit, fence), VK_SUCCESS);
      ASSERT_EQ(vkWaitForFences(device, 1, &fence, VK_TRUE, 60'000'000'000ull), VK_SUCCESS);
      ASSERT_EQ(vkResetFences(device, 1, &fence), VK_SUCCESS);
      expectMatchesReference(mesh, instance, weights);
    }
  }
  vkDestroyFence(device, fence, nullptr);
  vkDestroyCommandPool(device, pool, nullptr);
  vkDestroyDevice(device, nullptr);
  vkDestroyInstance(instance, nullptr);
  EXPECT_EQ(g_messages.load(), 0);
}

}  // namespace
}  // namespace sparsemorph::test
