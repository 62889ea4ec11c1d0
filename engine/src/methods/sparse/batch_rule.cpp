// The batch rule (MorphBatch::fittingMembers): what one MorphBatch holds, planned by the same
// numbers its constructor lays members out and checks by (morph_batch.cpp).
#include <algorithm>
#include <vector>

#include "methods/sparse/evaluator_shared.h"
#include "sparsemorph/methods/sparse/morph_batch.h"

namespace sparsemorph {

std::size_t MorphBatch::fittingMembers(std::span<const MorphEvaluator* const> candidates) {
  if (candidates.empty()) return 0;
  const VkPhysicalDeviceLimits& limits = candidates[0]->shared_->limits;
  std::vector<const MorphEvaluator::Shared*> distinct;
  std::uint32_t segments = 0;
  VkDeviceSize accum = 0;
  std::uint64_t targets = 0, workgroups = 0;
  std::size_t n = 0;
  for (; n < candidates.size(); ++n) {
    const MorphEvaluator::Shared& mesh = *candidates[n]->shared_;
    const bool fresh = std::find(distinct.begin(), distinct.end(), &mesh) == distinct.end();
    const std::uint32_t more = fresh && mesh.memory.storedDeltas > 0 ? static_cast<std::uint32_t>(mesh.segments.size()) : 0;
    // The accumulator regions as layOut() places them, and the weights' active list.
    const VkDeviceSize bytes = accumulatorRegion(mesh);
    const bool fits = segments + more <= SM_MAX_SEGMENTS && accum + bytes <= limits.maxStorageBufferRange &&
                      (targets + mesh.targetCount()) * sizeof(gpu::ActiveTarget) <= limits.maxStorageBufferRange &&
                      n < limits.maxComputeWorkGroupCount[0] &&
                      workgroupsFitCounter(mesh, workgroups + mesh.maxWorkgroups, n + 1) &&
                      mesh.kernels == candidates[0]->shared_->kernels;
    if (!fits && n > 0) break;
    if (fresh) distinct.push_back(&mesh);
    segments += more;
    accum += bytes;
    targets += mesh.targetCount();
    workgroups += mesh.maxWorkgroups;
  }
  return std::max<std::size_t>(n, 1);
}

}  // namespace sparsemorph
