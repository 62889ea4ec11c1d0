// A contact sheet for reviewing a rig: the base and every target at weight 1, labelled.
#include "sparsemorph/tools/contact_sheet.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "sparsemorph/error.h"
#include "sparsemorph/scene/asset_renderer.h"
#include "sparsemorph/scene/framing.h"
#include "sparsemorph/scene/posed_scene.h"

namespace sparsemorph {
namespace {

const char* findLabelFont() {
  for (const char* path : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf",
                           "/usr/share/fonts/dejavu/DejaVuSans.ttf"}) {
    if (std::filesystem::exists(path)) return path;
  }
  return nullptr;
}

}  // namespace

Image renderContactSheet(const GpuDevice& device, const MorphAsset& asset, const RenderSettings& tile,
                         std::uint32_t columns, const SceneOptions& sceneOptions) {
  // The tiles: the base (all weights zero), then every target of every mesh at weight 1.
  std::vector<std::vector<float>> zero;
  for (const AssetMesh& mesh : asset.meshes) zero.emplace_back(mesh.targetNames.size(), 0.0f);
  std::vector<std::pair<std::string, std::vector<std::vector<float>>>> tiles = {{"base", zero}};
  for (std::size_t m = 0; m < asset.meshes.size(); ++m) {
    for (std::size_t t = 0; t < asset.meshes[m].targetNames.size(); ++t) {
      auto weights = zero;
      weights[m][t] = 1.0f;
      const std::string& name = asset.meshes[m].targetNames[t];
      tiles.emplace_back(asset.meshes.size() > 1 ? asset.meshes[m].name + ": " + name : name, std::move(weights));
    }
  }
  const auto count = static_cast<std::uint32_t>(tiles.size());
  if (columns == 0) columns = static_cast<std::uint32_t>(std::ceil(std::sqrt(static_cast<double>(count))));
  const std::uint32_t rows = (count + columns - 1) / columns;
  if (std::uint64_t(columns) * tile.width > 16384 || std::uint64_t(rows) * tile.height > 16384) {
    throw Error(asset.source + ": a contact sheet of " + std::to_string(count) + " tiles of " +
                std::to_string(tile.width) + "x" + std::to_string(tile.height) +
                " exceeds 16384 pixels; use a smaller tile size");
  }
  const char* font = findLabelFont();
  if (!font) throw Error("the contact sheet labels need DejaVu Sans (Debian package fonts-dejavu-core)");

  // The tiles in as few submissions as the renderer batches (one camera for every tile, framing
  // every tile's bounds, so that tiles compare).
  std::vector<AssetFrame> frames(count);
  Bounds framing;  // the file's static pose (no node worlds), as the frames draw it
  for (const auto& [label, weights] : tiles) framing.add(assetBounds(asset, weights, {}));
  for (std::uint32_t i = 0; i < count; ++i) frames[i] = {tiles[i].second, {}, tile.camera, framing};
  AssetRendererOptions options{.render = tile, .scene = sceneOptions};
  options.render.batchFrames = 0;  // sized by the read-back memory
  AssetRenderer renderer(device, options);
  Image sheet;
  sheet.width = columns * tile.width;
  sheet.height = rows * tile.height;
  sheet.rgba.resize(std::size_t(sheet.width) * sheet.height * 4);
  for (std::size_t p = 0; p < std::size_t(sheet.width) * sheet.height; ++p) {
    std::memcpy(&sheet.rgba[p * 4], &tile.background, sizeof(float) * 4);
  }
  renderer.render(asset, frames, false, [&](std::size_t i, const FrameReadback& frame) {
    const Image image = frame.color();
    const std::uint32_t x0 = std::uint32_t(i % columns) * tile.width;
    const std::uint32_t y0 = std::uint32_t(i / columns) * tile.height;
    for (std::uint32_t y = 0; y < tile.height; ++y) {
      std::memcpy(&sheet.rgba[((std::size_t(y0) + y) * sheet.width + x0) * 4],
                  &image.rgba[std::size_t(y) * tile.width * 4], std::size_t(tile.width) * 4 * sizeof(float));
    }
  });
  // Labels: white text with a shadow at the top left of each tile (OpenImageIO render_text).
  OIIO::ImageBuf buf(
      OIIO::ImageSpec(static_cast<int>(sheet.width), static_cast<int>(sheet.height), 4, OIIO::TypeDesc::FLOAT),
      sheet.rgba.data());
  const int fontSize = std::clamp(static_cast<int>(tile.height / 12), 9, 28);
  const float white[4] = {1.0f, 1.0f, 1.0f, 1.0f};
  for (std::uint32_t i = 0; i < count; ++i) {
    const int x = static_cast<int>((i % columns) * tile.width) + fontSize / 3;
    const int y = static_cast<int>((i / columns) * tile.height) + fontSize + fontSize / 4;
    if (!OIIO::ImageBufAlgo::render_text(buf, x, y, tiles[i].first, fontSize, font, white,
                                         OIIO::ImageBufAlgo::TextAlignX::Left, OIIO::ImageBufAlgo::TextAlignY::Baseline,
                                         1)) {
      throw Error("rendering the label '" + tiles[i].first + "' failed: " + buf.geterror());
    }
  }
  return sheet;
}

}  // namespace sparsemorph
