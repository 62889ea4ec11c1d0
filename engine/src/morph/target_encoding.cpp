#include "morph/target_encoding.h"

#include <algorithm>

namespace sparsemorph::detail {
namespace {

// Measured on lavapipe (AMD EPYC): RESULTS.md, "Each target in its cheapest encoding".
constexpr double kDenseAboveCpu = 0.1;
constexpr double kDenseAboveGpu = 0.25;

}  // namespace

double defaultDenseAbove(VkPhysicalDeviceType type) {
  // lavapipe (AMD EPYC): measured, RESULTS.md. A GPU's vertex stage pays a divergent gather loop
  // per warp wherever one lane has a record, and reads a dense row coalesced: a dense row pays
  // off there at a density no higher than on a CPU; no GPU was measured, so the CPU's crossover
  // is not assumed below a quarter of the mesh.
  if (type == VK_PHYSICAL_DEVICE_TYPE_CPU) return kDenseAboveCpu;
  return kDenseAboveGpu;
}

EncodingPlan planEncodings(const MorphMesh& mesh, const std::vector<TargetQuantizers>& quantizers, double denseAbove,
                           std::uint32_t maxDense, double minFill) {
  EncodingPlan plan;
  plan.targets.resize(mesh.targets.size());
  const double vertexCount = std::max<double>(mesh.vertexCount(), 1.0);
  std::vector<std::uint32_t> candidates;
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    TargetPlan& p = plan.targets[t];
    std::uint32_t lo = UINT32_MAX, hi = 0;
    for (const SparseDelta& d : mesh.targets[t].deltas) {
      if (quantizers[t].isZero(d)) continue;
      ++p.stored;
      lo = std::min(lo, d.vertex);
      hi = std::max(hi, d.vertex);
    }
    if (p.stored == 0) continue;
    p.firstVertex = lo;
    p.vertices = hi - lo + 1;
    if (denseAbove < 1.0 && p.stored > denseAbove * vertexCount && p.stored >= minFill * p.vertices) {
      candidates.push_back(static_cast<std::uint32_t>(t));
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(), [&](std::uint32_t a, std::uint32_t b) {
    return plan.targets[a].stored > plan.targets[b].stored;
  });
  if (candidates.size() > maxDense) candidates.resize(maxDense);
  for (const std::uint32_t t : candidates) plan.targets[t].dense = true;
  for (const TargetPlan& p : plan.targets) {
    if (p.stored == 0) continue;
    if (p.dense) {
      ++plan.denseTargets;
      plan.denseEntries += p.vertices;
    } else {
      ++plan.sparseTargets;
      plan.sparseEntries += p.stored;
    }
  }
  return plan;
}

}  // namespace sparsemorph::detail
