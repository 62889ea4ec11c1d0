#include "sparsemorph/render/image.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/gtc/packing.hpp>

#include "sparsemorph/error.h"

namespace sparsemorph {

float encodeSrgb(float linear) {
  const float x = std::clamp(linear, 0.0f, 1.0f);
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

float decodeSrgb(float encoded) {
  const float x = std::clamp(encoded, 0.0f, 1.0f);
  return x <= 0.04045f ? x / 12.92f : std::pow((x + 0.055f) / 1.055f, 2.4f);
}

namespace {

// A table over the 65536 half-float bit patterns: the formula's bytes at a lookup a value.
struct HalfToByte {
  std::array<std::uint8_t, 65536> color{}, alpha{};
  HalfToByte() {
    for (std::uint32_t h = 0; h < 65536; ++h) {
      const float linear = glm::unpackHalf1x16(static_cast<std::uint16_t>(h));
      color[h] = quantize(encodeSrgb(linear));
      alpha[h] = quantize(linear);
    }
  }
  static std::uint8_t quantize(float v) {
    return std::isnan(v) ? 0 : static_cast<std::uint8_t>(std::clamp(v * 255.0f + 0.5f, 0.0f, 255.0f));
  }
};

}  // namespace

void encodeSrgb8(std::span<const std::uint16_t> rgbaHalf, std::span<std::uint8_t> rgba8) {
  if (rgba8.size() != rgbaHalf.size() || rgbaHalf.size() % 4 != 0) {
    throw Error("encodeSrgb8: " + std::to_string(rgbaHalf.size()) + " half values into " +
                std::to_string(rgba8.size()) + " bytes (RGBA: the same count, a multiple of 4)");
  }
  static const HalfToByte table;
  for (std::size_t i = 0; i < rgbaHalf.size(); i += 4) {
    for (std::size_t c = 0; c < 3; ++c) rgba8[i + c] = table.color[rgbaHalf[i + c]];
    rgba8[i + 3] = table.alpha[rgbaHalf[i + 3]];
  }
}

}  // namespace sparsemorph
