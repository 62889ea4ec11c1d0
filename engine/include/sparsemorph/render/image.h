#pragma once
// Images on the host: what the offscreen renderer reads back (and image_io.h reads and writes),
// and the textures it samples.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace sparsemorph {

// The sRGB transfer function (IEC 61966-2-1) and its inverse, on values clamped to [0, 1]: what
// 8-bit files and sRGB swapchain images hold versus the linear values an Image holds.
float encodeSrgb(float linear);
float decodeSrgb(float encoded);

// The one 8-bit encoding of read-back pixels (FrameReadback::rgbaHalf: RGBA16F bits, linear):
// colour through encodeSrgb, alpha as is, each rounded to the nearest of 0..255 (NaN: 0); the
// bytes saveImage writes to a PNG of the same frame. `rgba8` holds rgbaHalf.size() bytes.
void encodeSrgb8(std::span<const std::uint16_t> rgbaHalf, std::span<std::uint8_t> rgba8);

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
