#pragma once
// An image on the host: what the offscreen renderer reads back and image_io.h reads and writes.
#include <cstdint>
#include <vector>

namespace sparsemorph {

// Linear RGBA floats, row 0 at the top.
struct Image {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::vector<float> rgba;
};

}  // namespace sparsemorph
