#include "sparsemorph/render/offscreen_renderer.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "sparsemorph/error.h"
#include "sparsemorph/vulkan/device_info.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/gpu_image.h"
#include "vulkan/vk_check.h"

namespace sparsemorph {

void checkRenderSettings(const RenderSettings& s) {
  if (s.width == 0 || s.height == 0) {
    throw RequestError("render size " + std::to_string(s.width) + "x" + std::to_string(s.height) + ": each side 1 or more");
  }
  if (s.samples != 1 && s.samples != 2 && s.samples != 4 && s.samples != 8) {
    throw RequestError("MSAA samples must be 1, 2, 4 or 8, not " + std::to_string(s.samples));
  }
  if (s.batchFrames == 0 || s.batchFrames > kMaxBatchFrames) {
    throw RequestError("RenderSettings::batchFrames must be 1 to " + std::to_string(kMaxBatchFrames) + ", not " +
                       std::to_string(s.batchFrames));
  }
  checkCamera(s.camera);
}

Shading shadingNamed(std::string_view name) {
  if (name == "lit") return Shading::Lit;
  if (name == "normals") return Shading::Normals;
  if (name == "heat") return Shading::Heat;
  throw RequestError("shading takes lit, normals or heat, not '" + std::string(name) + "'");
}

std::string_view shadingName(Shading shading) {
  switch (shading) {
    case Shading::Lit: return "lit";
    case Shading::Normals: return "normals";
    case Shading::Heat: return "heat";
  }
  return "lit";
}

namespace {

constexpr VkFormat kColorFormat = VK_FORMAT_R16G16B16A16_SFLOAT;  // linear, enough for EXR; required
constexpr VkDeviceSize kColorTexel = 8;

VkSampleCountFlagBits checkedSamples(const GpuDevice& d, const RenderSettings& s) {
  checkRenderSettings(s);
  const DeviceInfo info = describeDevice(d);
  const VkPhysicalDeviceLimits& limits = info.properties.limits;
  const std::uint32_t maxWidth = std::min(limits.maxImageDimension2D, limits.maxFramebufferWidth);
  const std::uint32_t maxHeight = std::min(limits.maxImageDimension2D, limits.maxFramebufferHeight);
  if (s.width > maxWidth || s.height > maxHeight) {
    throw Error("render size " + std::to_string(s.width) + "x" + std::to_string(s.height) + " is out of range (1 to " +
                std::to_string(maxWidth) + "x" + std::to_string(maxHeight) + ": maxImageDimension2D " +
                std::to_string(limits.maxImageDimension2D) + " of '" + info.properties.deviceName + "')");
  }
  const VkPhysicalDeviceProperties& props = info.properties;
  const VkSampleCountFlags supported =
      props.limits.framebufferColorSampleCounts & props.limits.framebufferDepthSampleCounts;
  const auto samples = static_cast<VkSampleCountFlagBits>(s.samples);
  if (!(supported & samples)) {
    throw Error(std::string("device '") + props.deviceName + "' does not support " + std::to_string(s.samples) +
                "x MSAA");
  }
  return samples;
}

MeshRendererOptions meshOptions(const GpuDevice& d, const RenderSettings& s) {
  MeshRendererOptions o;
  o.framesInFlight = s.batchFrames;  // a set of per-frame descriptors for each frame of a submission
  o.target = offscreenTargetFormat(d, s.samples);
  o.shading = s.shading;
  o.wireframe = s.wireframe;
  return o;
}

// GPU timestamps before the morph passes, between them and the draw, and after the draw.
class FrameClock {
 public:
  explicit FrameClock(const GpuDevice& d) : device_(d.device) {
    const DeviceInfo device = describeDevice(d);
    if (d.queueFamilyIndex >= device.queueFamilies.size()) return;
    const std::uint32_t validBits = device.queueFamilies[d.queueFamilyIndex].timestampValidBits;
    if (validBits == 0) return;  // no timestamps on this queue: untimed, wall clock only
    mask_ = validBits >= 64 ? ~0ull : (1ull << validBits) - 1;
    periodNs_ = device.properties.limits.timestampPeriod;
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
    // Only timestampValidBits of each value count; the difference is taken within them (a wrap
    // between two marks stays a small positive difference).
    t.morphMs = static_cast<double>((ticks[1] - ticks[0]) & mask_) * toMs;
    t.drawMs = static_cast<double>((ticks[2] - ticks[1]) & mask_) * toMs;
    t.gpuTimestamps = true;
  }

 private:
  VkDevice device_;
  vk::QueryPool queries_;
  double periodNs_ = 0.0;
  std::uint64_t mask_ = ~0ull;
};

}  // namespace

Image FrameReadback::color() const {
  Image image{width, height, std::vector<float>(rgbaHalf.size())};
  for (std::size_t i = 0; i < rgbaHalf.size(); ++i) image.rgba[i] = glm::unpackHalf1x16(rgbaHalf[i]);
  return image;
}

VkFormat depthFormat(const GpuDevice& device) {
  const VkFormatFeatureFlags need = VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_FORMAT_FEATURE_TRANSFER_SRC_BIT;
  const bool d32 = (formatProperties(device, VK_FORMAT_D32_SFLOAT).optimalTilingFeatures & need) == need;
  return d32 ? VK_FORMAT_D32_SFLOAT : VK_FORMAT_D16_UNORM;
}

RenderTargetFormat offscreenTargetFormat(const GpuDevice& device, std::uint32_t samples) {
  return {kColorFormat, depthFormat(device), static_cast<VkSampleCountFlagBits>(samples)};
}

struct OffscreenRenderer::Impl {
  GpuDevice device;
  RenderSettings settings;
  VkSampleCountFlagBits samples;
  VkFormat depthFormat;
  VkDeviceSize depthTexel;  // bytes per depth value as copied out: 4 (D32_SFLOAT) or 2 (D16_UNORM)
  vk::GpuImage color;  // resolved (or only) colour image
  vk::GpuImage msaa;   // multisampled colour, when samples > 1
  vk::GpuImage depth;
  vk::GpuImage depthResolved;  // sample 0 of the multisampled depth, made when depth is first read
  vk::GpuBuffer readbackBuffer;  // colour (and depth) of as many frames as one submission read back
  MeshRenderer renderer;
  vk::CommandRunner commands;
  FrameClock clock;

  Impl(const GpuDevice& d, const RenderSettings& s)
      : device(d),
        settings(s),
        samples(checkedSamples(d, s)),
        depthFormat(sparsemorph::depthFormat(d)),
        depthTexel(depthFormat == VK_FORMAT_D32_SFLOAT ? 4 : 2),
        renderer(d, meshOptions(d, s)),
        commands(d),
        clock(d) {
    color = vk::createImage(d, kColorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                            VK_SAMPLE_COUNT_1_BIT, s.width, s.height, VK_IMAGE_ASPECT_COLOR_BIT, "colour target");
    if (s.samples > 1) {
      msaa = vk::createImage(d, kColorFormat,
                             VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT, samples,
                             s.width, s.height, VK_IMAGE_ASPECT_COLOR_BIT, "multisampled colour target");
    }
    depth = vk::createImage(d, depthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                            samples, s.width, s.height, VK_IMAGE_ASPECT_DEPTH_BIT, "depth target");
    reserveReadback(colorBytes());
  }

  std::uint64_t pixels() const { return std::uint64_t(settings.width) * settings.height; }
  std::uint64_t colorBytes() const { return pixels() * 8; }  // RGBA16F
  void reserveReadback(std::uint64_t bytes) {
    if (readbackBuffer.size() >= bytes) return;
    readbackBuffer = {};  // the old one goes first: the budget holds one
    readbackBuffer = vk::GpuBuffer(device, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryUse::ReadBack,
                                   "the image read-back buffer");
  }
  // The image depth is copied from: the depth target, or its sample-0 resolve under MSAA.
  VkImage depthSource() const { return settings.samples > 1 ? depthResolved.image.get() : depth.image.get(); }

  // The targets made ready and the rendering begun. Barriers order it after a previous frame of
  // the same submission: its attachment writes (WAW) and the copies out of its images (WAR).
  // With `keepDepth` the depth is stored (and resolved to sample 0 under MSAA) for a copy.
  void beginTargets(VkCommandBuffer cmd, bool keepDepth) const {
    const VkImage target = settings.samples > 1 ? msaa.image.get() : color.image.get();
    const auto toColor = [&](VkImage image) {
      vk::imageBarrier(cmd, image, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                       VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                       VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                       VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                       VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
    };
    toColor(target);
    if (settings.samples > 1) toColor(color.image.get());
    constexpr VkPipelineStageFlags kDepthStages =
        VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    vk::imageBarrier(cmd, depth.image.get(), VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                     VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT | kDepthStages,
                     VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, kDepthStages,
                     VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
    const bool resolveDepth = keepDepth && settings.samples > 1;
    if (resolveDepth) {  // depth resolves run in the colour-output stage with colour accesses
      vk::imageBarrier(cmd, depthResolved.image.get(), VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                       VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                       VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                       VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | kDepthStages,
                       VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
    }
    VkRenderingAttachmentInfo colorAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    colorAttachment.imageView = settings.samples > 1 ? msaa.view.get() : color.view.get();
    colorAttachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    colorAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    // Under MSAA only the resolve is kept: the samples need not be written out (on a tiled GPU
    // that is the whole multisampled image's bandwidth saved).
    colorAttachment.storeOp = settings.samples > 1 ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE;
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
    depthAttachment.storeOp = keepDepth && !resolveDepth ? VK_ATTACHMENT_STORE_OP_STORE : VK_ATTACHMENT_STORE_OP_DONT_CARE;
    depthAttachment.clearValue.depthStencil = {1.0f, 0};
    if (resolveDepth) {
      depthAttachment.resolveMode = VK_RESOLVE_MODE_SAMPLE_ZERO_BIT;  // every device has it (Vulkan 1.2)
      depthAttachment.resolveImageView = depthResolved.view.get();
      depthAttachment.resolveImageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    }
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = {{0, 0}, {settings.width, settings.height}};
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachments = &colorAttachment;
    rendering.pDepthAttachment = &depthAttachment;
    vkCmdBeginRendering(cmd, &rendering);
  }

  // The colour image (and with `depthAt`, the depth) copied into the read-back buffer at these
  // offsets; the caller adds the barrier to the host once after the last copy.
  void copyToReadback(VkCommandBuffer cmd, VkDeviceSize colorAt, const VkDeviceSize* depthAt) const {
    vk::imageBarrier(cmd, color.image.get(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                     VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                     VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    vk::checkAlignment(device, "vkCmdCopyImageToBuffer (colour)", colorAt, kColorTexel, "the RGBA16F texel size");
    VkBufferImageCopy region{};
    region.bufferOffset = colorAt;
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {settings.width, settings.height, 1};
    vkCmdCopyImageToBuffer(cmd, color.image.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readbackBuffer.get(), 1,
                           &region);
    if (!depthAt) return;
    vk::imageBarrier(cmd, depthSource(), VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
                     VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                     VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                     VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    vk::checkAlignment(device, "vkCmdCopyImageToBuffer (depth)", *depthAt, 4, "4 bytes for depth");
    region.bufferOffset = *depthAt;
    region.imageSubresource = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0, 1};
    vkCmdCopyImageToBuffer(cmd, depthSource(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readbackBuffer.get(), 1, &region);
  }

  static void barrierToHost(VkCommandBuffer cmd) {
    VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_TRANSFER_WRITE_BIT,
                           VK_ACCESS_HOST_READ_BIT};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr, 0,
                         nullptr);
  }

  DrawView viewOf(const Camera& camera, const Bounds& framing) const {
    const float aspect = static_cast<float>(settings.width) / static_cast<float>(settings.height);
    DrawView view;
    view.camera = frameCamera(camera, framing, aspect);
    view.viewport = {0.0f, 0.0f, static_cast<float>(settings.width), static_cast<float>(settings.height), 0.0f, 1.0f};
    view.scissor = {{0, 0}, {settings.width, settings.height}};
    return view;
  }

  // Records, submits and waits for one timed frame, not read back (drawFrame).
  FrameTimings frame(std::span<const DrawItem> items, const Bounds& framing) {
    const auto wallStart = std::chrono::steady_clock::now();
    const DrawView view = viewOf(settings.camera, framing);
    commands.run([&](VkCommandBuffer cmd) {
      clock.reset(cmd);
      clock.mark(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0);
      MeshRenderer::recordMorphs(cmd, items);
      clock.mark(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 1);
      beginTargets(cmd, false);
      renderer.record(cmd, items, view);
      vkCmdEndRendering(cmd);
      clock.mark(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 2);
    });
    FrameTimings timings;
    timings.wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wallStart).count();
    clock.read(timings);
    return timings;
  }

  void renderBatch(std::span<const FrameRequest> frames, bool withDepth,
                   const std::function<void(std::size_t, const FrameReadback&)>& onFrame) {
    if (withDepth && settings.samples > 1 && !depthResolved.image) {
      depthResolved = vk::createImage(device, depthFormat,
                                      VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                      VK_SAMPLE_COUNT_1_BIT, settings.width, settings.height, VK_IMAGE_ASPECT_DEPTH_BIT,
                                      "resolved depth target");
    }
    // Each frame's colour starts at a multiple of 16 bytes: a whole RGBA16F texel, and 4 for the
    // depth that follows it (an odd pixel count would leave it at 4 mod 8 otherwise).
    const std::uint64_t frameBytes = (colorBytes() + (withDepth ? pixels() * depthTexel : 0) + 15) / 16 * 16;
    const std::size_t perSubmit = settings.batchFrames;
    reserveReadback(frameBytes * std::min<std::size_t>(perSubmit, std::max<std::size_t>(frames.size(), 1)));
    std::vector<float> depthValues;  // reused: allocated (and its pages touched) once
    std::vector<DrawView> views(std::min<std::size_t>(perSubmit, frames.size()));  // a submission's, for its depth
    for (std::size_t first = 0; first < frames.size(); first += perSubmit) {
      const std::size_t count = std::min(perSubmit, frames.size() - first);
      commands.run([&](VkCommandBuffer cmd) {
        if (first == 0) {  // every frame's morphs, once: the later submissions draw what it evaluated
          std::vector<DrawItem> all;
          for (const FrameRequest& f : frames) all.insert(all.end(), f.items.begin(), f.items.end());
          MeshRenderer::recordMorphs(cmd, all);
        }
        for (std::size_t i = 0; i < count; ++i) {
          const FrameRequest& f = frames[first + i];
          views[i] = viewOf(f.camera, f.framing);
          beginTargets(cmd, withDepth);
          renderer.record(cmd, f.items, views[i], static_cast<std::uint32_t>(i));
          vkCmdEndRendering(cmd);
          const VkDeviceSize depthAt = i * frameBytes + colorBytes();
          copyToReadback(cmd, i * frameBytes, withDepth ? &depthAt : nullptr);
        }
        barrierToHost(cmd);
      });
      readbackBuffer.invalidate(0, frameBytes * count);
      for (std::size_t i = 0; i < count; ++i) {
        const char* at = static_cast<const char*>(readbackBuffer.mapped()) + i * frameBytes;
        FrameReadback frame{settings.width, settings.height,
                            {reinterpret_cast<const std::uint16_t*>(at), static_cast<std::size_t>(pixels() * 4)}, {}};
        if (withDepth) {
          viewDepth(at + colorBytes(), views[i].camera, depthValues);
          frame.depth = depthValues;
        }
        onFrame(first + i, frame);
      }
    }
  }

  // Depth-buffer values back to distances along the view axis: for glm's perspectiveRH_ZO,
  // d = (A z + B) / -z with A = P[2][2], B = P[3][2], so -z = B / (d + A). Cleared (1): nothing.
  void viewDepth(const char* at, const CameraMatrices& camera, std::vector<float>& depthValues) const {
    depthValues.resize(pixels());
    if (depthTexel == 4) {
      std::memcpy(depthValues.data(), at, depthValues.size() * sizeof(float));
    } else {  // D16_UNORM: value / 65535
      std::vector<std::uint16_t> raw(pixels());
      std::memcpy(raw.data(), at, raw.size() * sizeof(std::uint16_t));
      for (std::size_t i = 0; i < raw.size(); ++i) depthValues[i] = raw[i] == 0xFFFF ? 1.0f : float(raw[i]) / 65535.0f;
    }
    const double a = camera.projection[2][2];
    const double b = camera.projection[3][2];
    for (float& d : depthValues) d = d < 1.0f ? static_cast<float>(b / (double(d) + a)) : 0.0f;
  }
};

OffscreenRenderer::OffscreenRenderer(const GpuDevice& device, const RenderSettings& settings)
    : impl_(std::make_unique<Impl>(device, settings)) {}
OffscreenRenderer::~OffscreenRenderer() = default;
Image OffscreenRenderer::render(std::span<const DrawItem> items, const Bounds& framing) {
  const FrameRequest frame{items, framing, impl_->settings.camera};
  Image image;
  impl_->renderBatch({&frame, 1}, false, [&](std::size_t, const FrameReadback& f) { image = f.color(); });
  return image;
}
std::vector<RenderedFrame> OffscreenRenderer::renderBatch(std::span<const FrameRequest> frames, bool depth) {
  std::vector<RenderedFrame> out(frames.size());
  impl_->renderBatch(frames, depth, [&](std::size_t i, const FrameReadback& f) {
    out[i] = {f.color(), std::vector<float>(f.depth.begin(), f.depth.end())};
  });
  return out;
}
void OffscreenRenderer::renderBatch(std::span<const FrameRequest> frames, bool depth,
                                    const std::function<void(std::size_t, const FrameReadback&)>& onFrame) {
  impl_->renderBatch(frames, depth, onFrame);
}
FrameTimings OffscreenRenderer::drawFrame(std::span<const DrawItem> items, const Bounds& framing) {
  return impl_->frame(items, framing);
}
const RenderSettings& OffscreenRenderer::settings() const { return impl_->settings; }
MeshRenderer& OffscreenRenderer::meshRenderer() { return impl_->renderer; }

}  // namespace sparsemorph
