// The physical device as the library reads it (device_info.h): one query of everything, and the
// format masks a profile that guarantees only the spec's required support applies.
#include "sparsemorph/vulkan/device_info.h"

#include <cstring>

namespace sparsemorph {
namespace {

constexpr VkFormatFeatureFlags kSampled = VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_BLIT_SRC_BIT |
                                          VK_FORMAT_FEATURE_TRANSFER_SRC_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
constexpr VkFormatFeatureFlags kColor = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_BLIT_DST_BIT;
constexpr VkFormatFeatureFlags kBlend = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT;
constexpr VkFormatFeatureFlags kFilter = VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
constexpr VkFormatFeatureFlags kStorage = VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT;
constexpr VkFormatFeatureFlags kVertex = VK_FORMAT_FEATURE_VERTEX_BUFFER_BIT;
constexpr VkFormatFeatureFlags kTexel =
    VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT | VK_FORMAT_FEATURE_STORAGE_TEXEL_BUFFER_BIT;

struct RequiredFormat {
  VkFormat format;
  VkFormatFeatureFlags optimal;
  VkFormatFeatureFlags buffer;
};
// The Vulkan 1.3 spec's "Required Format Support" tables for the formats the library uses.
// Depth: only D16_UNORM is a required depth attachment (one of X8_D24_UNORM_PACK32 and D32_SFLOAT
// must be too, neither in particular), so a minimum device is presented with D16 alone.
constexpr RequiredFormat kRequired[] = {
    {VK_FORMAT_R8G8B8A8_SRGB, kSampled | kColor | kBlend | kFilter, 0},
    {VK_FORMAT_B8G8R8A8_SRGB, kSampled | kColor | kBlend | kFilter, 0},
    {VK_FORMAT_R16G16B16A16_SFLOAT, kSampled | kColor | kBlend | kFilter | kStorage, kVertex | kTexel},
    {VK_FORMAT_R16G16B16A16_SNORM, 0, kVertex},
    {VK_FORMAT_R32G32B32A32_UINT, kSampled | kColor | kStorage, kVertex | kTexel},
    {VK_FORMAT_R32G32B32A32_SFLOAT, kSampled | kColor | kStorage, kVertex | kTexel},
    {VK_FORMAT_R32G32B32_SFLOAT, 0, kVertex},
    // The three-component 32-bit formats are required as vertex buffers only, SINT (the sparse
    // fused path's accumulator in the 32-bit builds) as SFLOAT is.
    {VK_FORMAT_R32G32B32_SINT, 0, kVertex},
    {VK_FORMAT_R32G32B32_UINT, 0, kVertex},
    {VK_FORMAT_R32G32_SFLOAT, kSampled | kColor | kStorage, kVertex | kTexel},
    {VK_FORMAT_R32_SFLOAT, kSampled | kColor | kStorage, kVertex | kTexel},
    {VK_FORMAT_R32_UINT, kSampled | kColor | kStorage, kVertex | kTexel},
    {VK_FORMAT_D16_UNORM, VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT |
                              VK_FORMAT_FEATURE_BLIT_SRC_BIT | VK_FORMAT_FEATURE_TRANSFER_SRC_BIT |
                              VK_FORMAT_FEATURE_TRANSFER_DST_BIT,
     0},
    {VK_FORMAT_D32_SFLOAT, VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_BLIT_SRC_BIT |
                               VK_FORMAT_FEATURE_TRANSFER_SRC_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT,
     0},
};

bool hasExtension(VkPhysicalDevice physical, const char* name) {
  std::uint32_t count = 0;
  vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> offered(count);
  vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, offered.data());
  for (const VkExtensionProperties& e : offered) {
    if (std::strcmp(e.extensionName, name) == 0) return true;
  }
  return false;
}

}  // namespace

DeviceInfo queryPhysicalDevice(VkPhysicalDevice physical) {
  DeviceInfo info;
  VkPhysicalDeviceMaintenance3Properties m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
  info.subgroup.pNext = &m3;
  VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &info.subgroup};
  vkGetPhysicalDeviceProperties2(physical, &props2);
  info.subgroup.pNext = nullptr;
  info.properties = props2.properties;
  info.maxMemoryAllocationSize = m3.maxMemoryAllocationSize;
  vkGetPhysicalDeviceMemoryProperties(physical, &info.memory);
  for (std::uint32_t i = 0; i < VK_MAX_MEMORY_TYPES; ++i) info.realMemoryType[i] = i;
  info.supported = supportedFeatures(physical);
  std::uint32_t families = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, nullptr);
  info.queueFamilies.resize(families);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &families, info.queueFamilies.data());
  info.memoryBudgetExtension = hasExtension(physical, VK_EXT_MEMORY_BUDGET_EXTENSION_NAME);
  return info;
}

DeviceInfo describeDevice(const GpuDevice& device) {
  return device.info ? *device.info : queryPhysicalDevice(device.physicalDevice);
}

DeviceFeatures supportedFeatures(const GpuDevice& device) {
  return device.info ? device.info->supported : supportedFeatures(device.physicalDevice);
}

VkFormatProperties formatProperties(const GpuDevice& device, VkFormat format) {
  VkFormatProperties props{};
  vkGetPhysicalDeviceFormatProperties(device.physicalDevice, format, &props);
  if (!device.info || !device.info->mandatoryFormatsOnly) return props;
  VkFormatProperties masked{};
  for (const RequiredFormat& r : kRequired) {
    if (r.format != format) continue;
    masked.optimalTilingFeatures = props.optimalTilingFeatures & r.optimal;
    masked.bufferFeatures = props.bufferFeatures & r.buffer;
  }
  return masked;  // linear tiling: nothing is required, and the library never uses it
}

}  // namespace sparsemorph
