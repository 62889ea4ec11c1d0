#pragma once
// Headless rendering: an offscreen colour + depth target of any size, optional MSAA, submitted
// and waited for on the device's queue, read back or timed. A thin layer on MeshRenderer: the
// same pipelines and draws, into targets of its own. Needs Vulkan 1.3 dynamic rendering.
#include <cstdint>
#include <memory>
#include <span>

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
};

// What one frame cost. GPU figures come from timestamp queries written before the morph passes,
// between them and the draw, and after the draw; gpuTimestamps is false where the queue has none.
struct FrameTimings {
  double morphMs = 0.0;  // GPU: the compute passes (0 for methods that morph in the vertex shader)
  double drawMs = 0.0;   // GPU: the rendering, vertex shader morphs included
  double wallMs = 0.0;   // host: record + submit + wait
  bool gpuTimestamps = false;
};

// The offscreen targets' formats, and so those the renderer's pipelines are made for.
RenderTargetFormat offscreenTargetFormat(std::uint32_t samples);

class OffscreenRenderer {
 public:
  // Throws Error for a size outside 1..16384 each way, an unsupported sample count, or a device
  // without what the renderer needs (the message names the setting and the device).
  OffscreenRenderer(const GpuDevice& device, const RenderSettings& settings);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Evaluates every item's morph, draws them all and reads the image back (blocking, on
  // GpuDevice::queue). The same inputs give the same pixels on the same device.
  Image render(std::span<const DrawItem> items, const Bounds& framing);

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
