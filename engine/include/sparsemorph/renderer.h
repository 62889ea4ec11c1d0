#pragma once
// Headless rendering of morphed meshes straight from the sparse evaluator: an offscreen colour +
// depth target of any size, optional MSAA, one compute -> vertex barrier, no copies of vertex
// data and no CPU round trip. Needs Vulkan 1.3 dynamic rendering (Context enables it).
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "sparsemorph/cpu_morph.h"
#include "sparsemorph/dense_morph.h"
#include "sparsemorph/morph_asset.h"
#include "sparsemorph/morph_evaluator.h"
#include "sparsemorph/morph_mesh.h"

namespace sparsemorph {

struct Bounds {
  glm::vec3 min{std::numeric_limits<float>::infinity()};
  glm::vec3 max{-std::numeric_limits<float>::infinity()};
  bool empty() const { return !(min.x <= max.x); }
  void add(const glm::vec3& p);
  void add(const Bounds& b);
  Bounds transformed(const glm::mat4& m) const;  // bounds of the 8 transformed corners
};

// Bounds that contain the mesh posed with these weights, without evaluating it: the base bounds
// widened per component by each active target's delta range times its weight. O(targets) once
// the per-target ranges are known; exact for a single target at weight 0 or 1.
Bounds conservativeBounds(const MorphMesh& mesh, std::span<const float> weights);

struct Camera {
  float yawDegrees = 20.0f;   // around +y; 0 looks at the +z side
  float pitchDegrees = 8.0f;  // above the horizon
  float distance = 0.0f;      // 0: frame the bounds
  float fovDegrees = 30.0f;   // vertical field of view
};

enum class Shading { Lit, Normals };

struct RenderSettings {
  std::uint32_t width = 512;
  std::uint32_t height = 512;
  std::uint32_t samples = 1;                        // MSAA sample count (1, 2, 4, 8), resolved before read-back
  glm::vec4 background{0.16f, 0.17f, 0.19f, 1.0f};  // linear
  Shading shading = Shading::Lit;
  bool wireframe = false;  // dark triangle edges drawn over the shading (needs fillModeNonSolid)
  // Fused: the vertex shader adds the accumulator to the base (no pass over all vertices).
  // Otherwise the evaluator's finalize pass runs and the finalized buffer is drawn.
  bool fused = true;
  Camera camera;
};

struct DrawItem {
  // The mesh's base, index and uv buffers come from the evaluator whatever the method; `none`
  // draws the base as it is.
  const MorphEvaluator* evaluator = nullptr;
  const MorphInstance* instance = nullptr;         // weights already set (sparse)
  glm::mat4 model{1.0f};                           // node transform
  glm::vec4 baseColor{0.8f, 0.78f, 0.75f, 1.0f};   // linear, glTF baseColorFactor
  const TextureImage* baseColorTexture = nullptr;  // sampled with the mesh's uvs; must outlive render()
  MorphMethod method = MorphMethod::Sparse;
  const DenseMorphTargets* dense = nullptr;  // weights already set (dense methods)
  const CpuMorphTargets* cpu = nullptr;      // weights already set (cpu)
};

// What one frame cost. GPU figures come from timestamp queries written before the morph passes,
// between them and the draw, and after the draw; gpuTimestamps is false where the queue has none.
struct FrameTimings {
  double morphMs = 0.0;  // GPU: the compute passes (0 for methods that morph in the vertex shader)
  double drawMs = 0.0;   // GPU: the rendering, vertex shader morphs included
  double wallMs = 0.0;   // host: record + submit + wait
  bool gpuTimestamps = false;
};

// Linear RGBA floats, row 0 at the top.
struct Image {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<float> rgba;
};

struct CameraMatrices {
  glm::mat4 view{1.0f};
  glm::mat4 projection{1.0f};  // Vulkan clip space: depth 0..1, y down
};
// The camera for `settings.camera` looking at `framing` (world space).
CameraMatrices frameCamera(const Camera& camera, const Bounds& framing, float aspect);

class OffscreenRenderer {
 public:
  OffscreenRenderer(const GpuDevice& device, const RenderSettings& settings);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Evaluates every item's instance, draws them all and reads the image back (blocking, on
  // GpuDevice::queue). The same inputs give the same pixels on the same device.
  Image render(std::span<const DrawItem> items, const Bounds& framing);

  // The same frame without the read-back, timed: for benchmarks and render loops. Nothing is
  // created per call once the items' pipelines exist.
  FrameTimings drawFrame(std::span<const DrawItem> items, const Bounds& framing);

  const RenderSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparsemorph
