#pragma once
// Read-backs of the sparse method's intermediate GPU state (the compact pass's decisions and the
// packed accumulator) for the tests and the demo that check them against the CPU reference. Not
// installed (sparsemorph_testing): a renderer reads the morph's output, not these.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "methods/sparse/morph_state_info.h"
#include "sparsemorph/methods/sparse/morph_batch.h"
#include "sparsemorph/methods/sparse/morph_evaluator.h"

namespace sparsemorph {

struct SparseInspection {
  // Blocking, through the device's queue; the evaluation must have completed.
  static std::vector<std::uint64_t> readAccumulator(const MorphBatch& batch, std::uint32_t member) {
    return batch.readAccumulator(member);
  }
  static MorphStateInfo readState(const MorphBatch& batch, std::uint32_t member) { return batch.readState(member); }
  static std::vector<std::uint64_t> readAccumulator(const MorphInstance& instance) {
    return instance.readAccumulator();
  }
  static MorphStateInfo readState(const MorphInstance& instance) { return instance.readState(); }
};

// Decodes one packed accumulator entry (layout in shaders/morph_interface.h) into the summed
// delta, with the unit from MorphStateInfo: what a vertex shader does in GLSL (morph_decode.glsl).
glm::dvec3 decodeAccumulated(std::uint64_t packed, float unit);

}  // namespace sparsemorph
