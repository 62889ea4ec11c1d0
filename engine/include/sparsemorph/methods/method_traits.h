#pragma once
// What a morph method says about itself beside its factory (MethodInfo in morph_method.h): how
// its cost grows, for `auto` (cost_model.h), and when a frame costs it nothing. The cost model
// and the tools read these; none of them names a method.
#include <array>
#include <cstdint>
#include <span>

#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph {

enum class AttributeBinding {
  // The classic renderer: every target is bound, whatever its weight, when they all fit the slots.
  AllTargets,
  // Only targets with a nonzero weight are bound (three.js's choice): fewer fetches per vertex.
  ActiveTargets,
};

// How dense-attribute lays out one target's deltas in the vertex input.
enum class AttributeLayout {
  // Two R16G16B16A16_SNORM attributes per target, position then normal (the classic renderer's).
  Classic,
  // One R32G32B32A32_UINT attribute per target holding both, unpacked in the shader: half the
  // attributes, which matters on lavapipe, whose vertex fetch costs jump past about 12 attributes
  // (../shared/docs/LAVAPIPE.md).
  Packed,
};

// One mesh's load for a pose: what a method's cost terms multiply.
struct MeshLoad {
  std::uint32_t vertices = 0;
  std::uint32_t targets = 0;
  std::uint32_t activeTargets = 0;  // |w| > threshold with at least one delta
  std::uint64_t activeDeltas = 0;
};
// Weights shorter than the target count leave the rest inactive; empty weights: every target at
// weight 1 (the most a pose can ask).
MeshLoad meshLoad(const MorphMesh& mesh, std::span<const float> weights, float threshold = 0.0f);

// Which part `auto` gives a method.
enum class AutoRole {
  Excluded,   // never chosen, not measured
  Floor,      // the unmorphed draw every other method's cost is measured from (none)
  Candidate,  // measured and chosen from
};

// The terms a method's cost model has: predicted ms per mesh =
//   fixed + perDelta * activeDeltas + perVertex * vertices + perVertexSlot * vertices * slots
enum CostTerm : std::uint8_t { kFixedTerm, kPerDeltaTerm, kPerVertexTerm, kPerVertexSlotTerm, kCostTermCount };

struct MethodCostTraits {
  AutoRole role = AutoRole::Excluded;
  std::array<bool, kCostTermCount> terms = {true, false, true, false};  // which terms the fit uses
  // The targets it reads per vertex (perVertexSlot's factor) for a load on a device with
  // `slotLimit` attribute slots; nullptr: none.
  double (*slotsPerVertex)(const MeshLoad& load, std::uint32_t slotLimit, AttributeBinding binding) = nullptr;
  // Weights that activate nothing record no pass and draw the base: such a mesh costs nothing.
  bool idleIsFree = false;
};

}  // namespace sparsemorph
