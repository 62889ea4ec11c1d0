#pragma once
// The window's swapchain and what is made per image: views, a depth image, and the render pass
// and framebuffers of the UI pass (Dear ImGui 1.86's Vulkan backend draws inside a VkRenderPass;
// the 3D view is drawn before it with dynamic rendering, so the UI pass loads what is there).
//
// Images are sRGB: the renderer writes linear colour, as into the offscreen renderer's float
// target, and the PNG writer encodes the same way, so a screenshot of the 3D view matches an
// offscreen render of the same pose within rounding.
#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include <sparsemorph/vulkan/gpu_device.h>

#include <sparsemorph/vulkan/device_objects.h>

namespace morphview {

class Swapchain {
 public:
  Swapchain(const sparsemorph::GpuDevice& device, VkSurfaceKHR surface, bool vsync);
  ~Swapchain();
  Swapchain(const Swapchain&) = delete;
  Swapchain& operator=(const Swapchain&) = delete;

  // Waits for the device to idle and makes everything again for this framebuffer size (a window
  // resize, or restore after minimize). A zero size keeps nothing: valid() is then false.
  void recreate(std::uint32_t width, std::uint32_t height, bool vsync);
  bool valid() const { return swapchain_ != VK_NULL_HANDLE; }

  VkSwapchainKHR handle() const { return swapchain_; }
  VkFormat colorFormat() const { return format_; }
  VkFormat depthFormat() const { return depthFormat_; }  // the renderer's choice for this device
  VkExtent2D extent() const { return extent_; }
  std::uint32_t imageCount() const { return static_cast<std::uint32_t>(images_.size()); }
  std::uint32_t minImageCount() const { return minImages_; }
  VkImage image(std::uint32_t i) const { return images_[i]; }
  VkImageView view(std::uint32_t i) const { return views_[i]; }
  VkImage depthImage(std::uint32_t i) const { return depth_[i].image(); }
  VkImageView depthView(std::uint32_t i) const { return depth_[i].view(); }
  VkRenderPass uiPass() const { return uiPass_; }
  VkFramebuffer framebuffer(std::uint32_t i) const { return framebuffers_[i]; }
  // Signalled by the submit that drew into image i, waited on by its present.
  VkSemaphore renderDone(std::uint32_t i) const { return renderDone_[i]; }

 private:
  void destroy();
  void createUiPass();
  void createImageResources(std::uint32_t i);

  sparsemorph::GpuDevice device_;
  VkSurfaceKHR surface_;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkFormat depthFormat_ = VK_FORMAT_UNDEFINED;
  VkExtent2D extent_{};
  std::uint32_t minImages_ = 2;
  VkRenderPass uiPass_ = VK_NULL_HANDLE;
  std::vector<VkImage> images_;
  std::vector<VkImageView> views_;
  std::vector<sparsemorph::DeviceImage> depth_;
  std::vector<VkFramebuffer> framebuffers_;
  std::vector<VkSemaphore> renderDone_;
};

}  // namespace morphview
