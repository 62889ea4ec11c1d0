#include "swapchain.h"

#include <algorithm>
#include <string>

#include <sparsemorph/error.h>
#include <sparsemorph/render/offscreen_renderer.h>

#include "viewer_check.h"

namespace morphview {
namespace {

// An sRGB format the surface offers (B8G8R8A8 first, as every desktop driver offers it).
VkSurfaceFormatKHR chooseFormat(VkPhysicalDevice physical, VkSurfaceKHR surface) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &count, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(count);
  vkGetPhysicalDeviceSurfaceFormatsKHR(physical, surface, &count, formats.data());
  for (VkFormat f : {VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB}) {
    for (const VkSurfaceFormatKHR& s : formats) {
      if (s.format == f && s.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return s;
    }
  }
  throw sparsemorph::Error("the window surface offers no 8-bit sRGB format");
}

}  // namespace

Swapchain::Swapchain(const sparsemorph::GpuDevice& device, VkSurfaceKHR surface, bool vsync)
    : device_(device), surface_(surface) {
  VkBool32 present = VK_FALSE;
  vkGetPhysicalDeviceSurfaceSupportKHR(device.physicalDevice, device.queueFamilyIndex, surface, &present);
  if (!present) throw sparsemorph::Error("the device's queue cannot present to this window");
  format_ = chooseFormat(device.physicalDevice, surface).format;
  depthFormat_ = sparsemorph::depthFormat(device);
  createUiPass();
  VkSurfaceCapabilitiesKHR caps;
  VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(device.physicalDevice, surface, &caps));
  recreate(caps.currentExtent.width, caps.currentExtent.height, vsync);
}

Swapchain::~Swapchain() {
  destroy();
  if (swapchain_) vkDestroySwapchainKHR(device_.device, swapchain_, nullptr);
  if (uiPass_) vkDestroyRenderPass(device_.device, uiPass_, nullptr);
}

// The UI pass: loads the 3D view the dynamic rendering left in COLOR_ATTACHMENT_OPTIMAL and
// leaves the image ready to present; its dependency orders it after that rendering's writes.
void Swapchain::createUiPass() {
  VkAttachmentDescription color{};
  color.format = format_;
  color.samples = VK_SAMPLE_COUNT_1_BIT;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  color.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  color.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  color.initialLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
  const VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &ref;
  VkSubpassDependency in{};
  in.srcSubpass = VK_SUBPASS_EXTERNAL;
  in.dstSubpass = 0;
  in.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  in.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  in.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  in.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  VkSubpassDependency out{};
  out.srcSubpass = 0;
  out.dstSubpass = VK_SUBPASS_EXTERNAL;
  out.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  out.dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT;
  out.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  out.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  const VkSubpassDependency deps[2] = {in, out};
  VkRenderPassCreateInfo info{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  info.attachmentCount = 1;
  info.pAttachments = &color;
  info.subpassCount = 1;
  info.pSubpasses = &subpass;
  info.dependencyCount = 2;
  info.pDependencies = deps;
  VK_CHECK(vkCreateRenderPass(device_.device, &info, nullptr, &uiPass_));
}

void Swapchain::destroy() {
  const VkDevice d = device_.device;
  for (VkFramebuffer f : framebuffers_) vkDestroyFramebuffer(d, f, nullptr);
  for (VkImageView v : views_) vkDestroyImageView(d, v, nullptr);
  for (VkSemaphore s : renderDone_) vkDestroySemaphore(d, s, nullptr);
  framebuffers_.clear();
  views_.clear();
  depth_.clear();
  renderDone_.clear();
  images_.clear();
}

void Swapchain::recreate(std::uint32_t width, std::uint32_t height, bool vsync) {
  vkDeviceWaitIdle(device_.device);
  destroy();
  VkSurfaceCapabilitiesKHR caps;
  VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(device_.physicalDevice, surface_, &caps));
  if (caps.currentExtent.width != UINT32_MAX) {
    width = caps.currentExtent.width;
    height = caps.currentExtent.height;
  }
  width = std::clamp(width, caps.minImageExtent.width, caps.maxImageExtent.width);
  height = std::clamp(height, caps.minImageExtent.height, caps.maxImageExtent.height);
  if (width == 0 || height == 0) {  // minimized: nothing to draw into until restored
    if (swapchain_) vkDestroySwapchainKHR(device_.device, swapchain_, nullptr);
    swapchain_ = VK_NULL_HANDLE;
    return;
  }
  extent_ = {width, height};
  minImages_ = std::max(caps.minImageCount + 1, 2u);
  if (caps.maxImageCount) minImages_ = std::min(minImages_, caps.maxImageCount);

  std::uint32_t modeCount = 0;
  vkGetPhysicalDeviceSurfacePresentModesKHR(device_.physicalDevice, surface_, &modeCount, nullptr);
  std::vector<VkPresentModeKHR> modes(modeCount);
  vkGetPhysicalDeviceSurfacePresentModesKHR(device_.physicalDevice, surface_, &modeCount, modes.data());
  VkPresentModeKHR mode = VK_PRESENT_MODE_FIFO_KHR;  // vsync; always offered
  if (!vsync) {
    for (VkPresentModeKHR m : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR}) {
      if (std::find(modes.begin(), modes.end(), m) != modes.end()) {
        mode = m;
        break;
      }
    }
  }

  VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  info.surface = surface_;
  info.minImageCount = minImages_;
  info.imageFormat = format_;
  info.imageColorSpace = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
  info.imageExtent = extent_;
  info.imageArrayLayers = 1;
  // Transfer source: --screenshot copies the presented image.
  info.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
  info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.preTransform = caps.currentTransform;
  info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  info.presentMode = mode;
  info.clipped = VK_TRUE;
  const VkSwapchainKHR old = swapchain_;
  info.oldSwapchain = old;
  VK_CHECK(vkCreateSwapchainKHR(device_.device, &info, nullptr, &swapchain_));
  if (old) vkDestroySwapchainKHR(device_.device, old, nullptr);

  std::uint32_t count = 0;
  vkGetSwapchainImagesKHR(device_.device, swapchain_, &count, nullptr);
  images_.resize(count);
  vkGetSwapchainImagesKHR(device_.device, swapchain_, &count, images_.data());
  for (std::uint32_t i = 0; i < count; ++i) createImageResources(i);
}

// The view, depth image, UI framebuffer and present semaphore of swapchain image i.
void Swapchain::createImageResources(std::uint32_t i) {
  const std::uint32_t width = extent_.width, height = extent_.height;
  VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  view.image = images_[i];
  view.viewType = VK_IMAGE_VIEW_TYPE_2D;
  view.format = format_;
  view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  VK_CHECK(vkCreateImageView(device_.device, &view, nullptr, &views_.emplace_back()));

  depth_.emplace_back(device_, depthFormat_, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_SAMPLE_COUNT_1_BIT, width,
                      height, VK_IMAGE_ASPECT_DEPTH_BIT, "depth image");

  VkFramebufferCreateInfo fb{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fb.renderPass = uiPass_;
  fb.attachmentCount = 1;
  fb.pAttachments = &views_.back();
  fb.width = width;
  fb.height = height;
  fb.layers = 1;
  VK_CHECK(vkCreateFramebuffer(device_.device, &fb, nullptr, &framebuffers_.emplace_back()));
  const VkSemaphoreCreateInfo sem{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VK_CHECK(vkCreateSemaphore(device_.device, &sem, nullptr, &renderDone_.emplace_back()));
}

}  // namespace morphview
