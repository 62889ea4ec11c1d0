// Poses a scene built in code, with no file and no loader: a procedural face-sized mesh as the
// one primitive of a MorphAsset, drawn offscreen at rest and with its targets at weight 1. Links
// sparsemorph::scene alone (the core's dependencies: Vulkan, GLM). Exit code 0 when the posed
// image differs from the rest pose and both show the mesh.
#include <cstdio>
#include <vector>

#include <sparsemorph/scene.h>

using namespace sparsemorph;

// Pixels whose colour differs from the top-left corner's (the background).
std::size_t coveredPixels(const Image& image) {
  std::size_t n = 0;
  for (std::size_t p = 0; p < std::size_t(image.width) * image.height; ++p) {
    for (int c = 0; c < 3; ++c) {
      if (image.rgba[p * 4 + c] != image.rgba[c]) {
        ++n;
        break;
      }
    }
  }
  return n;
}

int main() try {
  MorphAsset asset;  // what a loader would fill (sparsemorph/scene/asset.h)
  asset.source = "procedural face";
  AssetMesh mesh;
  mesh.name = "face";
  AssetPrimitive primitive;
  primitive.geometry = makeProceduralMesh({.vertices = 2000, .targets = 4, .density = 0.2, .seed = 3});
  mesh.targetNames = {"a", "b", "c", "d"};
  mesh.defaultWeights.assign(4, 0.0f);
  mesh.primitives.push_back(std::move(primitive));
  asset.meshes.push_back(std::move(mesh));

  Context context;  // headless Vulkan: the fastest device, or SPARSEMORPH_DEVICE=name|index
  RenderSettings settings;
  settings.width = settings.height = 128;
  const Bounds framing = PosedScene(context.device(), asset).bounds({{1.0f, 1.0f, 1.0f, 1.0f}});
  const Image rest = renderAssetPose(context.device(), asset, {{0.0f, 0.0f, 0.0f, 0.0f}}, settings, {}, nullptr, {},
                                     nullptr, &framing);
  const Image posed = renderAssetPose(context.device(), asset, {{1.0f, 1.0f, 1.0f, 1.0f}}, settings, {}, nullptr, {},
                                      nullptr, &framing);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < posed.rgba.size(); ++i) changed += posed.rgba[i] != rest.rgba[i];
  const bool ok = coveredPixels(rest) > 100 && coveredPixels(posed) > 100 && changed > 0;
  std::printf("a scene built in code, posed on %s: %zu bytes changed by the targets (%s)\n",
              context.deviceName().c_str(), changed, ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
} catch (const Error& e) {
  std::fprintf(stderr, "pose: %s\n", e.what());
  return 1;
}
