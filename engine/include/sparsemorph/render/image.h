#pragma once
// Images on the host: what the offscreen renderer reads back (and image_io.h reads and writes),
// and the textures it samples.
#include <cstdint>
#include <string>
#include <vector>

namespace sparsemorph {

// Linear RGBA floats, row 0 at the top.
struct Image {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<float> rgba;
};

// A decoded base-colour texture: sRGB RGBA8, row 0 at the top, as the renderer samples it
// (DrawItem::baseColorTexture). A loader that could not read one keeps `error` (naming the file
// and the image) instead of failing the load: geometry tools do not need it, and the renderer
// reports the error when it does.
struct TextureImage {
  std::string source;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<std::uint8_t> rgba;
  std::string error;
};

}  // namespace sparsemorph
