#pragma once
// Many images of one asset, in as few GPU submissions as the settings allow: the batch renderer
// behind the Python module's render and render_batch, morphrender and the contact sheet. Poses,
// cameras and times in (resolved by the caller: resolveMeshWeights, resolveNodeWorlds,
// framingBounds); frames handed over one by one as they are read back.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/mat4x4.hpp>

#include "sparsemorph/render/offscreen_renderer.h"
#include "sparsemorph/scene/asset.h"
#include "sparsemorph/scene/posed_scene.h"

namespace sparsemorph {

// One image of a batch.
struct AssetFrame {
  std::vector<std::vector<float>> meshWeights;  // one array per asset mesh (resolveMeshWeights)
  std::vector<glm::mat4> nodeWorlds;            // every scene node's world (resolveNodeWorlds); empty: the static pose
  Camera camera;                                // facingFront() already applied where the caller wants it
  Bounds framing;                               // what the camera frames (framingBounds)
};

struct AssetRendererOptions {
  RenderSettings render;  // size, samples, shading, background; batchFrames 0: sized by readBackBytes
  // The scenes' method and its options (SceneOptions::poses is the renderer's to size).
  SceneOptions scene;
  // The read-back memory a submission may fill (colour and depth: 12 bytes a pixel), which sizes
  // render.batchFrames when it is 0, up to kDefaultBatchFrames.
  std::uint64_t readBackBytes = 256ull << 20;
  // The device memory the per-pose morph state of one scene may take (about 64 bytes a vertex a
  // pose: accumulator, output, tangents): a large mesh batches fewer poses rather than running
  // out of device memory.
  std::uint64_t poseStateBytes = 512ull << 20;
};

inline constexpr std::uint32_t kDefaultBatchFrames = 64;


class AssetRenderer {
 public:
  // Every option checked here, once for every caller (the tools, Python): Error for an unknown
  // method (listing the known ones), and as OffscreenRenderer's constructor for a size past the
  // device's limits or a sample count it lacks.
  AssetRenderer(const GpuDevice& device, const AssetRendererOptions& options);
  ~AssetRenderer();
  AssetRenderer(const AssetRenderer&) = delete;
  AssetRenderer& operator=(const AssetRenderer&) = delete;

  // Draws `frames` of `asset`, in order, handing each to onFrame as it is read back (valid only
  // inside the call; with `depth`, its depth too). Each frame's pixels equal a lone
  // renderAssetPose of the same pose, camera and framing. The scene made for an asset (its
  // GpuMeshes and morphs, as many poses as a submission draws) is kept for the next call with
  // the same asset: that asset must stay alive and unchanged between such calls (forget() lets
  // it go). Throws Error for weights that do not fit the asset.
  void render(const MorphAsset& asset, std::span<const AssetFrame> frames, bool depth,
              const std::function<void(std::size_t frame, const FrameReadback&)>& onFrame);
  // One frame, decoded (and its depth where asked for).
  RenderedFrame render(const MorphAsset& asset, const AssetFrame& frame, bool depth = false);

  // After render(): the most active targets any frame's morphs left out (dense-attribute's slots).
  std::uint32_t droppedTargets() const;
  void forget();  // drops the kept scenes (and with them their device memory)
  const RenderSettings& settings() const;  // batchFrames as sized
  const std::string& method() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sparsemorph
