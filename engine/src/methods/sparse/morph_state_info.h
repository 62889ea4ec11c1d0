#pragma once
// The host's copy of one MorphState (shaders/morph_interface.h): what the compact pass decided.
// Read back only by SparseInspection (engine/testing/), so not in the installed headers.
#include <cstdint>
#include <span>
#include <vector>

#include "morph_interface.h"

namespace sparsemorph {

struct MorphStateInfo {
  // The mesh's targets as stored (the host's copy of its target table).
  struct TargetRecords {
    bool dense = false;            // a dense row (morph_interface.h, TargetInfo)
    std::uint32_t records = 0;     // sparse: the vertices it moves; dense: the row's length
    std::uint32_t firstVertex = 0; // dense: the row's first vertex
  };
  std::vector<TargetRecords> targets;
  std::uint32_t dispatch[3] = {0, 0, 0};
  std::uint32_t activeCount = 0;
  std::uint32_t workgroupCount = 0;
  std::uint32_t activeDeltaCount = 0;
  float positionUnit = 0.0f;
  float normalUnit = 0.0f;
  float tangentUnit = 0.0f;
};

// A read-back MorphState and the mesh's target table as the host's MorphStateInfo.
MorphStateInfo describeState(const gpu::MorphState& state, std::span<const gpu::TargetInfo> table);

}  // namespace sparsemorph
