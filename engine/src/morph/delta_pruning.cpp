#include "sparsemorph/morph/delta_pruning.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "morph/delta_encoding.h"
#include "sparsemorph/error.h"
#include "util/text_format.h"

namespace sparsemorph {

std::uint64_t storedDeltaCount(const MorphTarget& target, bool tangents) {
  const detail::TargetQuantizers q(target, tangents);
  return static_cast<std::uint64_t>(
      std::count_if(target.deltas.begin(), target.deltas.end(), [&](const SparseDelta& d) { return !q.isZero(d); }));
}

DeltaEpsilon parseDeltaEpsilon(const std::string& option, const std::string& text) {
  DeltaEpsilon e;
  std::string number = text;
  if (!number.empty() && number.back() == '%') {
    e.relative = true;
    number.pop_back();
  }
  char* end = nullptr;
  const double v = number.empty() ? NAN : std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || !std::isfinite(v) || v < 0.0) {
    throw Error(option + " takes a non-negative distance in model units (1e-5) or a percentage of the "
                "bounding-box diagonal (0.01%), not '" + text + "'");
  }
  e.value = e.relative ? v / 100.0 : v;
  return e;
}

namespace {

double diagonalOf(const MorphMesh& mesh) {
  if (mesh.positions.empty()) return 0.0;
  glm::dvec3 lo(mesh.positions[0]), hi(mesh.positions[0]);
  for (const glm::vec3& p : mesh.positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  return glm::length(hi - lo);
}

}  // namespace

PruneReport pruneSmallDeltas(MorphMesh& mesh, const DeltaEpsilon& epsilon) {
  PruneReport r;
  r.examined = mesh.totalDeltaCount();
  const double diagonal = diagonalOf(mesh);
  r.positionEpsilon = epsilon.relative ? epsilon.value * diagonal : epsilon.value;
  r.directionEpsilon = epsilon.relative ? epsilon.value : (diagonal > 0.0 ? epsilon.value / diagonal : 0.0);
  if (r.positionEpsilon <= 0.0) return r;
  const bool tangents = !mesh.tangents.empty();
  std::vector<double> positionError(mesh.vertexCount(), 0.0), normalError(mesh.vertexCount(), 0.0);
  for (MorphTarget& target : mesh.targets) {
    const auto small = [&](const SparseDelta& d) {
      const bool drop = glm::length(glm::dvec3(d.position)) < r.positionEpsilon &&
                        glm::length(glm::dvec3(d.normal)) < r.directionEpsilon &&
                        (!tangents || glm::length(glm::dvec3(d.tangent)) < r.directionEpsilon);
      if (drop && d.vertex < mesh.vertexCount()) {
        positionError[d.vertex] += glm::length(glm::dvec3(d.position));
        normalError[d.vertex] += glm::length(glm::dvec3(d.normal));
      }
      return drop;
    };
    const auto kept = std::remove_if(target.deltas.begin(), target.deltas.end(), small);  // keeps the order
    r.dropped += static_cast<std::uint64_t>(target.deltas.end() - kept);
    target.deltas.erase(kept, target.deltas.end());
  }
  for (std::size_t v = 0; v < positionError.size(); ++v) {
    r.maxPositionError = std::max(r.maxPositionError, positionError[v]);
    r.maxNormalError = std::max(r.maxNormalError, normalError[v]);
  }
  return r;
}

std::string describePrune(const PruneReport& r) {
  return util::formatNumbers("epsilon %.3g", r.positionEpsilon) +
         util::formatNumbers(" (%.3g%% of the diagonal)", 100.0 * r.directionEpsilon) + ": dropped " +
         std::to_string(r.dropped) + " of " + std::to_string(r.examined) + " deltas; worst error at weight 1: " +
         util::formatNumbers("position %.3g, ", r.maxPositionError) + util::formatNumbers("normal %.3g", r.maxNormalError);
}

}  // namespace sparsemorph
