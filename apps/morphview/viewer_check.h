#pragma once
// VK_CHECK for the viewer's own Vulkan calls: the library's public check (an Error naming the
// call and the VkResult).
#include <sparsemorph/vulkan/device_objects.h>

#define VK_CHECK(call) ::sparsemorph::checkVk((call), #call)
