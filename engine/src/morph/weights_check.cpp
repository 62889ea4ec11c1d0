// The one weight check (count, NaN/Inf, magnitude), shared by the reference evaluator and every
// method's setWeights.
#include "morph/weights_check.h"

#include <cmath>
#include <sstream>

#include "sparsemorph/error.h"
#include "sparsemorph/morph/reference_evaluator.h"

namespace sparsemorph {

bool isActiveWeight(float weight, float threshold) { return std::isfinite(weight) && std::fabs(weight) > threshold; }

void validateWeights(const MorphMesh& mesh, std::span<const float> weights, const char* what) {
  detail::checkWeights((mesh.name.empty() ? std::string("mesh") : mesh.name) + ": " + what, mesh.targets.size(),
                       weights, [&](std::size_t i) { return mesh.targets[i].name; });
}

namespace detail {

void checkWeights(const std::string& where, std::size_t targetCount, std::span<const float> weights,
                  const std::function<std::string(std::size_t)>& targetName) {
  if (weights.size() != targetCount) {
    throw Error(where + ": got " + std::to_string(weights.size()) + " weights for " + std::to_string(targetCount) +
                " targets");
  }
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || std::fabs(weights[i]) > MeshLimits::maxAbsWeight) {
      std::ostringstream s;
      s << where << ": weight " << i << " ('" << targetName(i) << "') is " << weights[i]
        << "; weights must be finite with |w| <= " << MeshLimits::maxAbsWeight;
      throw Error(s.str());
    }
  }
}

}  // namespace detail

}  // namespace sparsemorph
