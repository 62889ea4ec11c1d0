#pragma once
// One move-only RAII owner per Vulkan object kind that belongs to a VkDevice. Destruction order
// is the reverse of declaration order in the owning struct, so declare owners after what they use.
#include <utility>

#include <vulkan/vulkan.h>

namespace sparsemorph::vk {

template <typename Handle, void (*Destroy)(VkDevice, Handle, const VkAllocationCallbacks*)>
class DeviceObject {
 public:
  DeviceObject() = default;
  DeviceObject(VkDevice device, Handle handle) : device_(device), handle_(handle) {}
  ~DeviceObject() { reset(); }
  DeviceObject(const DeviceObject&) = delete;
  DeviceObject& operator=(const DeviceObject&) = delete;
  DeviceObject(DeviceObject&& other) noexcept
      : device_(other.device_), handle_(std::exchange(other.handle_, VK_NULL_HANDLE)) {}
  DeviceObject& operator=(DeviceObject&& other) noexcept {
    if (this != &other) {
      reset();
      device_ = other.device_;
      handle_ = std::exchange(other.handle_, VK_NULL_HANDLE);
    }
    return *this;
  }

  Handle get() const { return handle_; }
  explicit operator bool() const { return handle_ != VK_NULL_HANDLE; }
  void reset() {
    if (handle_ != VK_NULL_HANDLE) Destroy(device_, handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }
  // Gives the handle up without destroying it: for objects a lost device may still be using.
  [[nodiscard]] Handle release() { return std::exchange(handle_, VK_NULL_HANDLE); }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  Handle handle_ = VK_NULL_HANDLE;
};

using Buffer = DeviceObject<VkBuffer, vkDestroyBuffer>;
using BufferView = DeviceObject<VkBufferView, vkDestroyBufferView>;  // a texel buffer's view
using DeviceMemory = DeviceObject<VkDeviceMemory, vkFreeMemory>;
using ShaderModule = DeviceObject<VkShaderModule, vkDestroyShaderModule>;
using Pipeline = DeviceObject<VkPipeline, vkDestroyPipeline>;
using PipelineLayout = DeviceObject<VkPipelineLayout, vkDestroyPipelineLayout>;
using DescriptorSetLayout = DeviceObject<VkDescriptorSetLayout, vkDestroyDescriptorSetLayout>;
using DescriptorPool = DeviceObject<VkDescriptorPool, vkDestroyDescriptorPool>;  // owns its sets
using CommandPool = DeviceObject<VkCommandPool, vkDestroyCommandPool>;           // owns its buffers
using Fence = DeviceObject<VkFence, vkDestroyFence>;
using QueryPool = DeviceObject<VkQueryPool, vkDestroyQueryPool>;
using Image = DeviceObject<VkImage, vkDestroyImage>;
using ImageView = DeviceObject<VkImageView, vkDestroyImageView>;
using Sampler = DeviceObject<VkSampler, vkDestroySampler>;

}  // namespace sparsemorph::vk
