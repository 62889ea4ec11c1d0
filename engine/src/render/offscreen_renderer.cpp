#include "sparsemorph/render/offscreen_renderer.h"

#include <chrono>
#include <cstring>
#include <string>

#include <glm/gtc/packing.hpp>

#include "sparsemorph/error.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/gpu_image.h"
#include "vulkan/vk_check.h"

namespace sparsemorph {

namespace {

constexpr VkFormat kColorFormat = VK_FORMAT_R16G16B16A16_SFLOAT;  // linear, enough for EXR
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

VkSampleCountFlagBits checkedSamples(const GpuDevice& d, const RenderSettings& s) {
  if (s.width == 0 || s.height == 0 || s.width > 16384 || s.height > 16384) {
    throw Error("render size " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                " is out of range (1 to 16384 each way)");
  }
  if (s.samples != 1 && s.samples != 2 && s.samples != 4 && s.samples != 8) {
    throw Error("MSAA sample count " + std::to_string(s.samples) + " is not 1, 2, 4 or 8");
  }
  VkPhysicalDeviceProperties props;
  vkGetPhysicalDeviceProperties(d.physicalDevice, &props);
  const VkSampleCountFlags supported =
      props.limits.framebufferColorSampleCounts & props.limits.framebufferDepthSampleCounts;
  const auto samples = static_cast<VkSampleCountFlagBits>(s.samples);
  if (!(supported & samples)) {
    throw Error(std::string("device '") + props.deviceName + "' does not support " + std::to_string(s.samples) +
                "x MSAA");
  }
  return samples;
}

MeshRendererOptions meshOptions(const RenderSettings& s) {
  MeshRendererOptions o;
  o.target = offscreenTargetFormat(s.samples);
  o.shading = s.shading;
  o.wireframe = s.wireframe;
  return o;
}

// GPU timestamps before the morph passes, between them and the draw, and after the draw.
class FrameClock {
 public:
  explicit FrameClock(const GpuDevice& d) : device_(d.device) {
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(d.physicalDevice, &props);
    std::uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d.physicalDevice, &families, nullptr);
    std::vector<VkQueueFamilyProperties> familyProps(families);
    vkGetPhysicalDeviceQueueFamilyProperties(d.physicalDevice, &families, familyProps.data());
    if (d.queueFamilyIndex >= families || familyProps[d.queueFamilyIndex].timestampValidBits == 0) return;
    periodNs_ = props.limits.timestampPeriod;
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = 3;
    VkQueryPool raw = VK_NULL_HANDLE;
    VK_CHECK(vkCreateQueryPool(d.device, &info, nullptr, &raw));
    queries_ = vk::QueryPool(d.device, raw);
  }
  bool timed() const { return queries_.get() != VK_NULL_HANDLE; }
  void reset(VkCommandBuffer cmd) const {
    if (timed()) vkCmdResetQueryPool(cmd, queries_.get(), 0, 3);
  }
  void mark(VkCommandBuffer cmd, VkPipelineStageFlagBits stage, std::uint32_t index) const {
    if (timed()) vkCmdWriteTimestamp(cmd, stage, queries_.get(), index);
  }
  void read(FrameTimings& t) const {
    if (!timed()) return;
    std::uint64_t ticks[3] = {};
    VK_CHECK(vkGetQueryPoolResults(device_, queries_.get(), 0, 3, sizeof ticks, ticks, sizeof(std::uint64_t),
                                   VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    const double toMs = periodNs_ * 1e-6;
    t.morphMs = static_cast<double>(ticks[1] - ticks[0]) * toMs;
    t.drawMs = static_cast<double>(ticks[2] - ticks[1]) * toMs;
    t.gpuTimestamps = true;
  }

 private:
  VkDevice device_;
  vk::QueryPool queries_;
  double periodNs_ = 0.0;
};

}  // namespace

RenderTargetFormat offscreenTargetFormat(std::uint32_t samples) {
  return {kColorFormat, kDepthFormat, static_cast<VkSampleCountFlagBits>(samples)};
}

struct OffscreenRenderer::Impl {
  GpuDevice device;
  RenderSettings settings;
  VkSampleCountFlagBits samples;
  vk::GpuImage color;  // resolved (or only) colour image
  vk::GpuImage msaa;   // multisampled colour, when samples > 1
  vk::GpuImage depth;
  vk::GpuBuffer readbackBuffer;
  MeshRenderer renderer;
  vk::CommandRunner commands;
  FrameClock clock;

  Impl(const GpuDevice& d, const RenderSettings& s)
      : device(d), settings(s), samples(checkedSamples(d, s)), renderer(d, meshOptions(s)), commands(d), clock(d) {
    color = vk::createImage(d, kColorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                            VK_SAMPLE_COUNT_1_BIT, s.width, s.height, VK_IMAGE_ASPECT_COLOR_BIT, "colour target");
    if (s.samples > 1) {
      msaa = vk::createImage(d, kColorFormat,
                             VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT, samples,
                             s.width, s.height, VK_IMAGE_ASPECT_COLOR_BIT, "multisampled colour target");
    }
    depth = vk::createImage(d, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, samples, s.width, s.height,
                            VK_IMAGE_ASPECT_DEPTH_BIT, "depth target");
    readbackBuffer = vk::GpuBuffer(d, std::uint64_t(s.width) * s.height * 8, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                   vk::MemoryUse::HostVisible, "the image read-back buffer");
  }

  void beginTargets(VkCommandBuffer cmd) const {
    const VkImage target = settings.samples > 1 ? msaa.image.get() : color.image.get();
    const auto toColor = [&](VkImage image) {
      vk::imageBarrier(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                       VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                       VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    };
    toColor(target);
    if (settings.samples > 1) toColor(color.image.get());
    vk::imageBarrier(cmd, depth.image.get(), VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                     VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                     VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                     VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                     VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
    VkRenderingAttachmentInfo colorAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    colorAttachment.imageView = settings.samples > 1 ? msaa.view.get() : color.view.get();
    colorAttachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    colorAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    colorAttachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    std::memcpy(colorAttachment.clearValue.color.float32, &settings.background, sizeof(float) * 4);
    if (settings.samples > 1) {
      colorAttachment.resolveMode = VK_RESOLVE_MODE_AVERAGE_BIT;
      colorAttachment.resolveImageView = color.view.get();
      colorAttachment.resolveImageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    }
    VkRenderingAttachmentInfo depthAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    depthAttachment.imageView = depth.view.get();
    depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    depthAttachment.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depthAttachment.clearValue.depthStencil = {1.0f, 0};
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = {{0, 0}, {settings.width, settings.height}};
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachments = &colorAttachment;
    rendering.pDepthAttachment = &depthAttachment;
    vkCmdBeginRendering(cmd, &rendering);
  }

  void copyToReadback(VkCommandBuffer cmd) const {
    vk::imageBarrier(cmd, color.image.get(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                     VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                     VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {settings.width, settings.height, 1};
    vkCmdCopyImageToBuffer(cmd, color.image.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readbackBuffer.get(), 1,
                           &region);
    VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_TRANSFER_WRITE_BIT,
                           VK_ACCESS_HOST_READ_BIT};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr, 0,
                         nullptr);
  }

  // Records, submits and waits for one frame; with `readback` the colour image ends in `readback`.
  FrameTimings frame(std::span<const DrawItem> items, const Bounds& framing, bool readback) {
    const auto wallStart = std::chrono::steady_clock::now();
    const float aspect = static_cast<float>(settings.width) / static_cast<float>(settings.height);
    DrawView view;
    view.camera = frameCamera(settings.camera, framing, aspect);
    view.viewport = {0.0f, 0.0f, static_cast<float>(settings.width), static_cast<float>(settings.height), 0.0f, 1.0f};
    view.scissor = {{0, 0}, {settings.width, settings.height}};
    commands.run([&](VkCommandBuffer cmd) {
      clock.reset(cmd);
      clock.mark(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0);
      MeshRenderer::recordMorphs(cmd, items);
      clock.mark(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 1);
      beginTargets(cmd);
      renderer.record(cmd, items, view);
      vkCmdEndRendering(cmd);
      clock.mark(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 2);
      if (readback) copyToReadback(cmd);
    });
    FrameTimings timings;
    timings.wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wallStart).count();
    clock.read(timings);
    return timings;
  }

  Image render(std::span<const DrawItem> items, const Bounds& framing) {
    frame(items, framing, true);
    Image image;
    image.width = settings.width;
    image.height = settings.height;
    const std::size_t values = std::size_t(settings.width) * settings.height * 4;
    image.rgba.resize(values);
    std::vector<std::uint16_t> halves(values);
    std::memcpy(halves.data(), readbackBuffer.mapped(), values * sizeof(std::uint16_t));
    for (std::size_t i = 0; i < values; ++i) image.rgba[i] = glm::unpackHalf1x16(halves[i]);
    return image;
  }
};

OffscreenRenderer::OffscreenRenderer(const GpuDevice& device, const RenderSettings& settings)
    : impl_(std::make_unique<Impl>(device, settings)) {}
OffscreenRenderer::~OffscreenRenderer() = default;
Image OffscreenRenderer::render(std::span<const DrawItem> items, const Bounds& framing) {
  return impl_->render(items, framing);
}
FrameTimings OffscreenRenderer::drawFrame(std::span<const DrawItem> items, const Bounds& framing) {
  return impl_->frame(items, framing, false);
}
const RenderSettings& OffscreenRenderer::settings() const { return impl_->settings; }
MeshRenderer& OffscreenRenderer::meshRenderer() { return impl_->renderer; }

}  // namespace sparsemorph
