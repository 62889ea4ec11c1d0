#pragma once
// VK_CHECK(call): throws sparsemorph::Error naming the call, the file, the line and the VkResult.
#include <vulkan/vulkan.h>

namespace sparsemorph::vk {

const char* resultName(VkResult result);
[[noreturn]] void throwVkError(VkResult result, const char* call, const char* file, int line);

}  // namespace sparsemorph::vk

#define VK_CHECK(call)                                                                                                \
  do {                                                                                                                \
    const VkResult vk_check_result_ = (call);                                                                         \
    if (vk_check_result_ != VK_SUCCESS) ::sparsemorph::vk::throwVkError(vk_check_result_, #call, __FILE__, __LINE__); \
  } while (0)
