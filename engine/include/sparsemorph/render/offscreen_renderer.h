#pragma once
// Headless rendering: an offscreen colour + depth target of any size, optional MSAA, submitted
// and waited for on the device's queue, read back or timed. A thin layer on MeshRenderer: the
// same pipelines and draws, into targets of its own. Needs Vulkan 1.3 dynamic rendering.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec4.hpp>

#include "sparsemorph/render/camera.h"
#include "sparsemorph/render/image.h"
#include "sparsemorph/render/mesh_renderer.h"
#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

struct RenderSettings {
  std::uint32_t width = 512;
  std::uint32_t height = 512;
  std::uint32_t samples = 1;                        // MSAA sample count (1, 2, 4, 8), resolved before read-back
  glm::vec4 background{0.16f, 0.17f, 0.19f, 1.0f};  // linear
  Shading shading = Shading::Lit;
  bool wireframe = false;  // dark triangle edges drawn over the shading (needs fillModeNonSolid)
  Camera camera;
  // The most frames renderBatch() draws in one submission, 1 to kMaxBatchFrames: the renderer
  // keeps as many sets of per-frame descriptors, and grows its read-back buffer to as many images.
  std::uint32_t batchFrames = 1;
};

inline constexpr std::uint32_t kMaxBatchFrames = 256;

// The rules of RenderSettings that hold on every device, checked by OffscreenRenderer's
// constructor and by the tools as they parse (so a bad --samples is a usage error): size 1 or
// more, samples 1, 2, 4 or 8, batchFrames 1 to kMaxBatchFrames, the camera as checkCamera.
// RequestError naming the setting. The device's own limits (largest size, sample counts it has)
// are the constructor's.
void checkRenderSettings(const RenderSettings& settings);

// The names shading takes: "lit", "normals", "heat"; RequestError listing them for any other.
Shading shadingNamed(std::string_view name);
std::string_view shadingName(Shading shading);

// One image of a batch: what to draw (say, PosedScene::drawItems(pose)), framed on `framing`,
// seen from `camera` (in place of RenderSettings::camera).
struct FrameRequest {
  std::span<const DrawItem> items;
  Bounds framing;
  Camera camera;
};

// What renderBatch() read back of one frame.
struct RenderedFrame {
  Image color;
  // When asked for: per pixel, rows top first, the depth of the nearest surface drawn along the
  // camera's view axis (world units, the distance from the camera's plane), 0 where nothing was
  // drawn; with MSAA, sample 0's. Empty when not asked for.
  std::vector<float> depth;
};

// One frame as read back, valid only inside renderBatch's onFrame: the colour as the target holds
// it (RGBA16F bits, linear, rows top first: what an EXR or an 8-bit encoder wants without a
// detour through float) and, when asked for, the depth as RenderedFrame::depth.
struct FrameReadback {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::span<const std::uint16_t> rgbaHalf;
  std::span<const float> depth;
  Image color() const;  // decoded to floats
};

// What one frame cost. GPU figures come from timestamp queries written before the morph passes,
// between them and the draw, and after the draw; gpuTimestamps is false where the queue has none.
struct FrameTimings {
  double morphMs = 0.0;  // GPU: the compute passes (0 for methods that morph in the vertex shader)
  double drawMs = 0.0;   // GPU: the rendering, vertex shader morphs included
  double wallMs = 0.0;   // host: record + submit + wait
  bool gpuTimestamps = false;
};

// The depth format the renderer uses: D32_SFLOAT where the device has it as a depth attachment it
// can copy from, else D16_UNORM (the one depth format every device has).
VkFormat depthFormat(const GpuDevice& device);
// The offscreen targets' formats, and so those the renderer's pipelines are made for.
RenderTargetFormat offscreenTargetFormat(const GpuDevice& device, std::uint32_t samples);

class OffscreenRenderer {
 public:
  // Throws Error for a size outside 1..maxImageDimension2D (and the framebuffer's limits) each
  // way, an unsupported sample count, or a device
  // without what the renderer needs (the message names the setting and the device).
  OffscreenRenderer(const GpuDevice& device, const RenderSettings& settings);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Evaluates every item's morph, draws them all and reads the image back (blocking, on
  // GpuDevice::queue). The same inputs give the same pixels on the same device.
  Image render(std::span<const DrawItem> items, const Bounds& framing);

  // Many frames drawn and read back (blocking): the morphs of every frame's items recorded once,
  // in the first submission (a PosedScene of many poses: one evaluation for the whole batch),
  // then the draws, RenderSettings::batchFrames frames to a submission, each frame into the same
  // target and out to its own region of the read-back buffer. A frame's pixels equal render()'s
  // for the same items, framing and camera. With `depth`, each frame's depth too.
  std::vector<RenderedFrame> renderBatch(std::span<const FrameRequest> frames, bool depth = false);
  // The same, handing each frame to `onFrame` as it is read back, in order: a long batch's
  // images are never all held, nor decoded unless the caller does.
  void renderBatch(std::span<const FrameRequest> frames, bool depth,
                   const std::function<void(std::size_t frame, const FrameReadback&)>& onFrame);

  // The same frame without the read-back, timed: for benchmarks and render loops. Nothing is
  // created per call once the items' pipelines exist.
  FrameTimings drawFrame(std::span<const DrawItem> items, const Bounds& framing);

  const RenderSettings& settings() const;
  MeshRenderer& meshRenderer();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparsemorph
