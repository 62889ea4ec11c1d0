#pragma once
// The host's copy of one MorphState (shaders/morph_interface.h): what the compact pass decided.
// Read back only by SparseInspection (engine/testing/), so not in the installed headers.
#include <cstdint>

namespace sparsemorph {

struct MorphStateInfo {
  std::uint32_t dispatch[3] = {0, 0, 0};
  std::uint32_t activeCount = 0;
  std::uint32_t workgroupCount = 0;
  std::uint32_t activeDeltaCount = 0;
  float positionUnit = 0.0f;
  float normalUnit = 0.0f;
  float tangentUnit = 0.0f;
};

}  // namespace sparsemorph
