#include "sparsemorph/scene/asset_renderer.h"

#include <algorithm>
#include <utility>

#include "sparsemorph/error.h"
#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/scene/posed_scene.h"

namespace sparsemorph {
namespace {

std::uint64_t vertexCount(const MorphAsset& asset) {
  std::uint64_t n = 0;
  for (const AssetMesh& mesh : asset.meshes) {
    for (const AssetPrimitive& p : mesh.primitives) n += p.geometry.vertexCount();
  }
  return n;
}

RenderSettings sized(RenderSettings render, const AssetRendererOptions& options) {
  if (render.batchFrames == 0) {
    const std::uint64_t frameBytes = std::max<std::uint64_t>(1, std::uint64_t(render.width) * render.height * 12);
    render.batchFrames = std::uint32_t(std::clamp<std::uint64_t>(options.readBackBytes / frameBytes, 1, kDefaultBatchFrames));
  }
  return render;
}

// A scene kept between calls: the asset it poses and as many poses as a submission draws.
struct KeptScene {
  const MorphAsset* asset = nullptr;
  std::unique_ptr<PosedScene> scene;
};

}  // namespace

struct AssetRenderer::Impl {
  const GpuDevice& device;
  AssetRendererOptions options;
  OffscreenRenderer target;
  KeptScene single;  // one frame at a time: a scene of one pose
  KeptScene batch;   // batches: as many poses as a submission draws
  std::uint32_t dropped = 0;

  Impl(const GpuDevice& d, const AssetRendererOptions& o)
      : device(d), options(checked(o)), target(d, sized(o.render, o)) {}

  static const AssetRendererOptions& checked(const AssetRendererOptions& o) {
    if (!isMorphMethodName(o.scene.method)) {
      throw Error("unknown method '" + o.scene.method + "' (" + morphMethodNames(", ", true) + ")");
    }
    return o;
  }

  // `kept`'s scene for this asset with at least `poses` poses, made (or made again) as needed.
  PosedScene& sceneFor(const MorphAsset& asset, KeptScene& kept, std::uint32_t poses) {
    if (&asset != kept.asset || !kept.scene || kept.scene->poseCount() < poses) {
      kept.scene.reset();  // the old scene goes first: its device memory with it
      kept.asset = nullptr;
      SceneOptions scene = options.scene;
      scene.poses = poses;
      kept.scene = std::make_unique<PosedScene>(device, asset, scene);
      kept.asset = &asset;
    }
    return *kept.scene;
  }
};

AssetRenderer::AssetRenderer(const GpuDevice& device, const AssetRendererOptions& options)
    : impl_(std::make_unique<Impl>(device, options)) {}
AssetRenderer::~AssetRenderer() = default;

void AssetRenderer::render(const MorphAsset& asset, std::span<const AssetFrame> frames, bool depth,
                           const std::function<void(std::size_t frame, const FrameReadback&)>& onFrame) {
  impl_->dropped = 0;
  if (frames.empty()) return;
  const RenderSettings& settings = impl_->target.settings();
  const std::uint64_t byMemory =
      std::max<std::uint64_t>(1, impl_->options.poseStateBytes / std::max<std::uint64_t>(1, vertexCount(asset) * 64));
  const auto poses = std::uint32_t(std::min<std::uint64_t>({settings.batchFrames, frames.size(), byMemory}));
  PosedScene& scene = impl_->sceneFor(asset, frames.size() == 1 ? impl_->single : impl_->batch, poses);
  // A pose a submission leaves out is idle (every weight 0), so that its evaluation costs nothing.
  std::vector<std::vector<float>> idle = frames[0].meshWeights;
  for (auto& mesh : idle) std::fill(mesh.begin(), mesh.end(), 0.0f);
  for (std::size_t first = 0; first < frames.size(); first += scene.poseCount()) {
    const std::size_t count = std::min<std::size_t>(scene.poseCount(), frames.size() - first);
    std::vector<FrameRequest> requests;
    for (std::uint32_t p = 0; p < scene.poseCount(); ++p) {
      if (p >= count) {
        scene.setWeights(idle, p);
        continue;
      }
      const AssetFrame& frame = frames[first + p];
      scene.setWeights(frame.meshWeights, p);
      impl_->dropped = std::max(impl_->dropped, scene.droppedTargets(p));
      scene.setNodeWorlds(frame.nodeWorlds.empty() ? poseNodes(asset) : frame.nodeWorlds, p);
      requests.push_back({scene.drawItems(p), frame.framing, frame.camera});
    }
    impl_->target.renderBatch(requests, depth,
                              [&](std::size_t i, const FrameReadback& readback) { onFrame(first + i, readback); });
  }
}

RenderedFrame AssetRenderer::render(const MorphAsset& asset, const AssetFrame& frame, bool depth) {
  RenderedFrame out;
  render(asset, {&frame, 1}, depth, [&](std::size_t, const FrameReadback& readback) {
    out.color = readback.color();
    out.depth.assign(readback.depth.begin(), readback.depth.end());
  });
  return out;
}

void AssetRenderer::forget() {
  impl_->single = {};
  impl_->batch = {};
}

const RenderSettings& AssetRenderer::settings() const { return impl_->target.settings(); }
const std::string& AssetRenderer::method() const { return impl_->options.scene.method; }
std::uint32_t AssetRenderer::droppedTargets() const { return impl_->dropped; }

}  // namespace sparsemorph
