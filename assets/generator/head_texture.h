#pragma once
// The bundled head's base-colour texture, painted from the rest model: skin, lips, brows, lash
// lines and hair on the skin's part of the uv square; iris, mouth cavity and tongue in small
// squares of the bottom strip.
#include <cstdint>
#include <vector>

#include "head_model.h"

namespace sparsemorph::assets::head {

inline constexpr int kTextureSize = 512;

// An 8-bit sRGB RGB PNG of kTextureSize squared; the same bytes on every run.
std::vector<std::uint8_t> headTexturePng(const HeadModel& model);

// A PNG file of 8-bit RGB rows (width * 3 bytes each, top row first), stored uncompressed in
// its zlib stream (PNG spec, ISO/IEC 15948, and RFC 1950/1951 "stored" blocks): no library,
// and the bytes depend on nothing but the pixels.
std::vector<std::uint8_t> pngFile(int width, int height, const std::vector<std::uint8_t>& rgb);

}  // namespace sparsemorph::assets::head
