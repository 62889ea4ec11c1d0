#pragma once
// Which of a mesh's targets a sparse method stores as dense rows (one entry per vertex of the
// target's vertex range, no indices, summed by every vertex of it) and which as sparse records
// (one a moved vertex, with its index). A target that moves more than `denseAbove` of the mesh's
// vertices is dense: a sparse record costs a gather (the vertex stage) or an atomic (compute) per
// delta that a dense row does not, and a dense row costs each vertex a fetch whether the target
// moves it or not; the crossover is measured per device class (benchmarks/RESULTS.md, "Each
// target in its cheapest encoding"). Pure CPU code, tested directly.
#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "morph/delta_encoding.h"
#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph::detail {

// The default crossover for a device of this type: the share of the mesh's vertices above which
// a target costs less as a dense row.
double defaultDenseAbove(VkPhysicalDeviceType type);

struct TargetPlan {
  std::uint32_t stored = 0;      // its deltas that do not quantize to zero (what a sparse record list holds)
  bool dense = false;            // stored as a dense row
  std::uint32_t firstVertex = 0; // the row's range: the first and last vertex the target moves
  std::uint32_t vertices = 0;    // the range's length (0 where it moves none)
};

struct EncodingPlan {
  std::vector<TargetPlan> targets;
  std::uint32_t denseTargets = 0;
  std::uint32_t sparseTargets = 0;  // targets with records (a target that moves nothing is neither)
  std::uint64_t denseEntries = 0;   // row entries of the dense targets
  std::uint64_t sparseEntries = 0;  // records of the sparse ones
};

// `quantizers`: one per target (the deltas that quantize to zero are left out either way). A
// target goes dense where it moves more than `denseAbove` of the mesh's vertices and at least
// `minFill` of its range's (a row holds every vertex of the range). At most `maxDense` targets go
// dense, the densest first (ties: the lower index). denseAbove >= 1: none; <= 0 with minFill 0:
// every target that moves a vertex.
EncodingPlan planEncodings(const MorphMesh& mesh, const std::vector<TargetQuantizers>& quantizers, double denseAbove,
                           std::uint32_t maxDense, double minFill = 0.0);

// The compute path's minFill: its dense pass reads every vertex of a row's range, where sparse
// records are read only where a target moves a vertex, but each with two atomics where a dense
// row adds one per vertex for all its rows. Half full, a row reads two records for each sparse
// one it replaces and saves both atomics: an atomic costs more than a load on every device
// (../shared/docs/LAVAPIPE.md: a 64-bit atomic 1.15-1.26x a storage load on lavapipe, a texel
// read 0.6x), and the rows' memory stays within twice the records'.
constexpr double kComputeMinFill = 0.5;

}  // namespace sparsemorph::detail
