// One frame of morphview (App::frame) and the run loop with its script (App::run).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>

#include "viewer_gpu.h"
#include "viewer_check.h"

namespace morphview {

namespace sm = sparsemorph;

namespace {


// The presented image (8-bit sRGB, BGRA or RGBA) as the linear floats saveImage encodes back.
sm::Image toImage(const std::vector<std::byte>& bytes, VkExtent2D extent, VkFormat format) {
  sm::Image image;
  image.width = extent.width;
  image.height = extent.height;
  image.rgba.resize(std::size_t(extent.width) * extent.height * 4);
  const auto* px = reinterpret_cast<const std::uint8_t*>(bytes.data());
  const bool bgra = format == VK_FORMAT_B8G8R8A8_SRGB;
  for (std::size_t i = 0; i < std::size_t(extent.width) * extent.height; ++i) {
    image.rgba[4 * i + 0] = sm::decodeSrgb(px[4 * i + (bgra ? 2 : 0)] / 255.0f);
    image.rgba[4 * i + 1] = sm::decodeSrgb(px[4 * i + 1] / 255.0f);
    image.rgba[4 * i + 2] = sm::decodeSrgb(px[4 * i + (bgra ? 0 : 2)] / 255.0f);
    image.rgba[4 * i + 3] = 1.0f;
  }
  return image;
}

}  // namespace

void App::recordFrame(VkCommandBuffer cmd, std::uint32_t image, std::uint32_t slot, const sm::HostBuffer* shot) {
  Gpu& g = *gpu_;
  const Swapchain& sc = *g.swapchain;
  const VkExtent2D extent = sc.extent();
  const auto items = model_->drawn(slot).drawItems();
  const VkQueryPool timestamps = g.frames[slot].timestamps;
  if (timestamps) {
    vkCmdResetQueryPool(cmd, timestamps, 0, 2);
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, timestamps, 0);
  }
  sm::MeshRenderer::recordMorphs(cmd, items);
  if (timestamps) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, timestamps, 1);
  g.frames[slot].timed = timestamps != VK_NULL_HANDLE;
  sm::imageBarrier(cmd, sc.image(image), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
               VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0,
               VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
  const VkPipelineStageFlags tests = VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  sm::imageBarrier(cmd, sc.depthImage(image), VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
               VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, tests, VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, tests,
               VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
  VkRenderingAttachmentInfo color{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  color.imageView = sc.view(image);
  color.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  color.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  color.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  std::memcpy(color.clearValue.color.float32, &options_.render.background, sizeof(float) * 4);
  VkRenderingAttachmentInfo depth{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
  depth.imageView = sc.depthView(image);
  depth.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
  depth.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  depth.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  depth.clearValue.depthStencil = {1.0f, 0};
  VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
  rendering.renderArea = {{0, 0}, extent};
  rendering.layerCount = 1;
  rendering.colorAttachmentCount = 1;
  rendering.pColorAttachments = &color;
  rendering.pDepthAttachment = &depth;
  sm::Camera camera = options_.render.camera;
  camera.yawDegrees = model_->yaw;
  camera.pitchDegrees = model_->pitch;
  sm::DrawView view;
  // Framed, and orbiting, in the part of the window the panel leaves free.
  const ViewArea area = freeViewArea(extent.width, panelX0_, panelX1_, options_.showUi && panelShown_);
  view.camera = sm::frameCamera(sm::facingFront(model_->asset, camera), model_->view(),
                                float(area.width) / float(extent.height));
  view.viewport = {float(area.x), 0.0f, float(area.width), float(extent.height), 0.0f, 1.0f};
  view.scissor = {{static_cast<std::int32_t>(area.x), 0}, {area.width, extent.height}};
  vkCmdBeginRendering(cmd, &rendering);
  g.renderer->record(cmd, items, view, slot);
  vkCmdEndRendering(cmd);

  VkRenderPassBeginInfo pass{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  pass.renderPass = sc.uiPass();
  pass.framebuffer = sc.framebuffer(image);
  pass.renderArea = {{0, 0}, extent};
  vkCmdBeginRenderPass(cmd, &pass, VK_SUBPASS_CONTENTS_INLINE);
  if (options_.showUi) ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
  vkCmdEndRenderPass(cmd);
  if (!shot) return;
  sm::imageBarrier(cmd, sc.image(image), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR,
               VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT,
               VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {extent.width, extent.height, 1};
  vkCmdCopyImageToBuffer(cmd, sc.image(image), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, shot->buffer(), 1, &region);
  sm::imageBarrier(cmd, sc.image(image), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
               VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0);
  VkMemoryBarrier host{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_HOST_READ_BIT};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &host, 0, nullptr, 0,
                       nullptr);
}

// Submits the frame (after its image is acquired) and presents it; a swapchain out of date is
// made again for the window's size.
void App::submitAndPresent(VkCommandBuffer cmd, VkSemaphore acquired, VkFence fence, std::uint32_t image) {
  Gpu& g = *gpu_;
  const VkPipelineStageFlags wait = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT |
                                    VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
  const VkSemaphore done = g.swapchain->renderDone(image);
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.waitSemaphoreCount = 1;
  submit.pWaitSemaphores = &acquired;
  submit.pWaitDstStageMask = &wait;
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd;
  submit.signalSemaphoreCount = 1;
  submit.pSignalSemaphores = &done;
  VK_CHECK(vkQueueSubmit(g.device().queue, 1, &submit, fence));
  const VkSwapchainKHR swapchain = g.swapchain->handle();
  VkPresentInfoKHR present{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  present.waitSemaphoreCount = 1;
  present.pWaitSemaphores = &done;
  present.swapchainCount = 1;
  present.pSwapchains = &swapchain;
  present.pImageIndices = &image;
  const VkResult presented = vkQueuePresentKHR(g.device().queue, &present);
  ++g.frameNumber;
  if (presented == VK_ERROR_OUT_OF_DATE_KHR || presented == VK_SUBOPTIMAL_KHR) {
    g.recreateSwapchain();
  } else {
    VK_CHECK(presented);
  }
}

// A file dropped on the window; a bad one shows its error and keeps the current asset.
void App::openDropped() {
  const std::filesystem::path path = *dropped_;
  dropped_.reset();
  try {
    load(path, {});
    message_.clear();
  } catch (const std::exception& e) {
    message_ = e.what();
    std::fprintf(stderr, "morphview: %s (keeping %s)\n", message_.c_str(), model_->path.c_str());
  }
}

bool App::frame(const std::filesystem::path* screenshot) {
  Gpu& g = *gpu_;
  glfwPollEvents();
  if (glfwWindowShouldClose(g.window)) return false;
  if (dropped_) openDropped();
  int w = 0, h = 0;
  glfwGetFramebufferSize(g.window, &w, &h);
  if (w == 0 || h == 0) {  // minimized: no swapchain until restored
    glfwWaitEventsTimeout(0.05);
    return true;
  }
  const VkExtent2D e = g.swapchain->extent();
  if (!g.swapchain->valid() || e.width != std::uint32_t(w) || e.height != std::uint32_t(h)) g.recreateSwapchain();
  if (!g.swapchain->valid()) return true;

  // The animation advances by the time between frames; scripted runs (--frames, --ui-script)
  // step 1/60 s a frame so that they repeat exactly.
  const auto now = std::chrono::steady_clock::now();
  const bool scripted = options_.frames > 0 || !options_.script.empty();
  const float dt = scripted ? 1.0f / 60.0f : std::min(std::chrono::duration<float>(now - lastFrame_).count(), 0.1f);
  lastFrame_ = now;
  model_->animate(dt);
  if (model_->follow) model_->framing = model_->scenes.at(0)->bounds(model_->state.weights());
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  drawUi();
  ImGui::Render();

  const std::uint32_t slot = static_cast<std::uint32_t>(g.frameNumber % kFramesInFlight);
  Gpu::Frame& f = g.frames[slot];
  const VkDevice device = g.device().device;
  VK_CHECK(vkWaitForFences(device, 1, &f.done, VK_TRUE, UINT64_MAX));
  if (f.timed) {  // this slot's previous frame has finished: its morph passes' GPU time
    std::uint64_t ticks[2] = {0, 0};
    if (vkGetQueryPoolResults(device, f.timestamps, 0, 2, sizeof ticks, ticks, sizeof ticks[0],
                              VK_QUERY_RESULT_64_BIT) == VK_SUCCESS) {
      g.morphMs = static_cast<float>(double(ticks[1] - ticks[0]) * g.timestampPeriodNs * 1e-6);
    }
  }
  std::uint32_t image = 0;
  const VkResult acquired = vkAcquireNextImageKHR(device, g.swapchain->handle(), UINT64_MAX, f.acquired, VK_NULL_HANDLE, &image);
  if (acquired == VK_ERROR_OUT_OF_DATE_KHR) {
    g.recreateSwapchain();
    return true;
  }
  if (acquired != VK_SUBOPTIMAL_KHR) VK_CHECK(acquired);
  VK_CHECK(vkResetFences(device, 1, &f.done));
  const VkExtent2D drawn = g.swapchain->extent();
  const VkFormat format = g.swapchain->colorFormat();

  const auto setStart = std::chrono::steady_clock::now();
  model_->drawn(slot).setWeights(model_->drawnWeights());  // the cpu method morphs here
  if (!model_->nodeWorlds.empty()) model_->drawn(slot).setNodeWorlds(model_->nodeWorlds);
  g.setWeightsMs = std::chrono::duration<float, std::milli>(std::chrono::steady_clock::now() - setStart).count();
  g.renderer->prepare(model_->drawn(slot).drawItems());
  std::unique_ptr<sm::HostBuffer> shot;
  if (screenshot) {
    shot = std::make_unique<sm::HostBuffer>(g.device(), VkDeviceSize(drawn.width) * drawn.height * 4,
                                            VK_BUFFER_USAGE_TRANSFER_DST_BIT, "screenshot read-back");
  }
  VK_CHECK(vkResetCommandBuffer(f.cmd, 0));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(f.cmd, &begin));
  recordFrame(f.cmd, image, slot, shot.get());
  VK_CHECK(vkEndCommandBuffer(f.cmd));

  submitAndPresent(f.cmd, f.acquired, f.done, image);
  if (shot) {
    VK_CHECK(vkWaitForFences(device, 1, &f.done, VK_TRUE, UINT64_MAX));
    sm::saveImage(toImage(shot->read(), drawn, format), *screenshot);
    std::fprintf(stderr, "morphview: screenshot written to %s\n", screenshot->string().c_str());
  }
  return true;
}

}  // namespace morphview
