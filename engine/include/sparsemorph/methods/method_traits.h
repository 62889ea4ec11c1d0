#pragma once
// What a morph method says about itself beside its factory (MethodInfo in morph_method.h): how
// its cost grows, for `auto` (cost_model.h), and when a frame costs it nothing. The cost model
// and the tools read these; none of them names a method.
#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <string>

#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph {

// A method's own settings, key to value as the tools spell them after its name
// ("dense-attribute:binding=active,layout=packed"; MethodInfo::settings lists what a method takes).
using MethodSettings = std::map<std::string, std::string, std::less<>>;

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
  // `slotLimit` attribute slots, with the method's own settings; nullptr: none.
  double (*slotsPerVertex)(const MeshLoad& load, std::uint32_t slotLimit, const MethodSettings& settings) = nullptr;
  // Weights that activate nothing record no pass and draw the base: such a mesh costs nothing.
  bool idleIsFree = false;
  // The settings calibration measures it with (dense-attribute binds only the active targets,
  // so that its per-slot term varies apart from its per-vertex one); empty: its defaults.
  MethodSettings calibrationSettings = {};
};

}  // namespace sparsemorph
