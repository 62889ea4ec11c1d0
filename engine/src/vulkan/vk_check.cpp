#include "vulkan/vk_check.h"

#include <string>

#include "sparsemorph/error.h"

namespace sparsemorph::vk {

const char* resultName(VkResult result) {
  switch (result) {
#define SM_RESULT(name) \
  case name:            \
    return #name;
    SM_RESULT(VK_SUCCESS)
    SM_RESULT(VK_NOT_READY)
    SM_RESULT(VK_TIMEOUT)
    SM_RESULT(VK_EVENT_SET)
    SM_RESULT(VK_EVENT_RESET)
    SM_RESULT(VK_INCOMPLETE)
    SM_RESULT(VK_ERROR_OUT_OF_HOST_MEMORY)
    SM_RESULT(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    SM_RESULT(VK_ERROR_INITIALIZATION_FAILED)
    SM_RESULT(VK_ERROR_DEVICE_LOST)
    SM_RESULT(VK_ERROR_MEMORY_MAP_FAILED)
    SM_RESULT(VK_ERROR_LAYER_NOT_PRESENT)
    SM_RESULT(VK_ERROR_EXTENSION_NOT_PRESENT)
    SM_RESULT(VK_ERROR_FEATURE_NOT_PRESENT)
    SM_RESULT(VK_ERROR_INCOMPATIBLE_DRIVER)
    SM_RESULT(VK_ERROR_TOO_MANY_OBJECTS)
    SM_RESULT(VK_ERROR_FORMAT_NOT_SUPPORTED)
    SM_RESULT(VK_ERROR_FRAGMENTED_POOL)
    SM_RESULT(VK_ERROR_UNKNOWN)
    SM_RESULT(VK_ERROR_OUT_OF_POOL_MEMORY)
    SM_RESULT(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    SM_RESULT(VK_ERROR_FRAGMENTATION)
    SM_RESULT(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    SM_RESULT(VK_PIPELINE_COMPILE_REQUIRED)
    SM_RESULT(VK_ERROR_SURFACE_LOST_KHR)
    SM_RESULT(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
    SM_RESULT(VK_SUBOPTIMAL_KHR)
    SM_RESULT(VK_ERROR_OUT_OF_DATE_KHR)
    SM_RESULT(VK_ERROR_INCOMPATIBLE_DISPLAY_KHR)
    SM_RESULT(VK_ERROR_VALIDATION_FAILED_EXT)
    SM_RESULT(VK_ERROR_INVALID_SHADER_NV)
#undef SM_RESULT
    default:
      return "unknown VkResult";
  }
}

void throwVkError(VkResult result, const char* call, const char* file, int line) {
  throw Error(std::string("Vulkan call failed: ") + call + " returned " + resultName(result) + " (" +
              std::to_string(static_cast<int>(result)) + ") at " + file + ":" + std::to_string(line));
}

}  // namespace sparsemorph::vk
