#pragma once
// Procedural meshes with localized random targets, for the demo, tests and benchmarks.
#include <cstdint>
#include <vector>

#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph {

struct ProceduralParams {
  std::uint32_t vertices = 25000;
  std::uint32_t targets = 50;
  double density = 0.08;  // fraction of vertices each target moves, (0, 1]
  // Above density: each target's fraction is drawn (seeded) from [density, densityMax], as in
  // scanned faces whose targets move 20-60% of the vertices. 0: every target at density.
  double densityMax = 0.0;
  std::uint64_t seed = 1;
  bool normalDeltas = true;
  bool tangents = false;  // base tangents (w = +1) and tangent deltas that follow the normal's tilt
};

// A lat-long sphere of exactly `vertices` vertices (triangulated where the grid is complete).
// Each target moves one contiguous band of max(1, round(density * vertices)) vertices (its own
// density with densityMax) with a
// smooth bump along the normal and a matching normal change: localized, like a blink or a smile.
// Same params, same mesh, on every run and machine.
MorphMesh makeProceduralMesh(const ProceduralParams& params);

// `active` distinct targets get weights drawn uniformly from [minWeight, maxWeight] (values whose
// magnitude is below 1e-3 are pushed away from zero so they stay active); the rest are zero.
std::vector<float> makeRandomWeights(std::uint32_t targetCount, std::uint32_t active, std::uint64_t seed,
                                     float minWeight = -0.5f, float maxWeight = 1.5f);

}  // namespace sparsemorph
