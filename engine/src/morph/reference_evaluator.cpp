// The CPU reference evaluator (double accumulation) and the GPU precision bound.
#include "sparsemorph/morph/reference_evaluator.h"

#include <cmath>
#include <sstream>

#include <glm/geometric.hpp>

#include "sparsemorph/error.h"
#include "morph/weights_check.h"

namespace sparsemorph {

ReferencePose evaluateReference(const MorphMesh& mesh, std::span<const float> weights, float threshold) {
  validateWeights(mesh, weights, "reference evaluation");
  const std::size_t n = mesh.positions.size();
  ReferencePose pose;
  pose.positionDeltas.assign(n, glm::dvec3(0.0));
  pose.normalDeltas.assign(n, glm::dvec3(0.0));
  pose.normalTouched.assign(n, 0);
  const bool tangents = !mesh.tangents.empty();
  if (tangents) {
    pose.tangentDeltas.assign(n, glm::dvec3(0.0));
    pose.tangentTouched.assign(n, 0);
  }
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    if (!isActiveWeight(weights[t], threshold)) continue;
    const double w = weights[t];
    for (const SparseDelta& d : mesh.targets[t].deltas) {
      pose.positionDeltas[d.vertex] += w * glm::dvec3(d.position);
      pose.normalDeltas[d.vertex] += w * glm::dvec3(d.normal);
      if (d.normal != glm::vec3(0.0f)) pose.normalTouched[d.vertex] = 1;
      if (tangents) {
        pose.tangentDeltas[d.vertex] += w * glm::dvec3(d.tangent);
        if (d.tangent != glm::vec3(0.0f)) pose.tangentTouched[d.vertex] = 1;
      }
    }
  }
  pose.positions.resize(n);
  pose.normals.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    pose.positions[v] = glm::dvec3(mesh.positions[v]) + pose.positionDeltas[v];
    const glm::dvec3 base(mesh.normals[v]);
    const glm::dvec3 m = base + pose.normalDeltas[v];
    const double len2 = glm::dot(m, m);
    pose.normals[v] = (pose.normalTouched[v] && len2 > 0.0) ? m / std::sqrt(len2) : base;
  }
  if (tangents) {
    pose.tangents.resize(n);
    for (std::size_t v = 0; v < n; ++v) {
      const glm::dvec4 base(mesh.tangents[v]);
      const glm::dvec3 m = glm::dvec3(base) + pose.tangentDeltas[v];
      const double len2 = glm::dot(m, m);
      pose.tangents[v] = (pose.tangentTouched[v] && len2 > 0.0) ? glm::dvec4(m / std::sqrt(len2), base.w) : base;
    }
  }
  return pose;
}

PrecisionBound precisionBound(const MorphMesh& mesh, std::span<const float> weights, float threshold) {
  validateWeights(mesh, weights, "precision bound");
  double boundPosition = 0.0;
  double boundNormal = 0.0;
  double boundTangent = 0.0;
  double active = 0.0;
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    if (!isActiveWeight(weights[t], threshold) || mesh.targets[t].deltas.empty()) continue;
    float maxPosition = 0.0f;
    float maxNormal = 0.0f;
    float maxTangent = 0.0f;
    for (const SparseDelta& d : mesh.targets[t].deltas) {
      for (int c = 0; c < 3; ++c) {
        maxPosition = std::fmax(maxPosition, std::fabs(d.position[c]));
        maxNormal = std::fmax(maxNormal, std::fabs(d.normal[c]));
        maxTangent = std::fmax(maxTangent, std::fabs(d.tangent[c]));
      }
    }
    boundPosition += std::fabs(weights[t]) * maxPosition;
    boundNormal += std::fabs(weights[t]) * maxNormal;
    boundTangent += std::fabs(weights[t]) * maxTangent;
    active += 1.0;
  }
  const double factor = std::ldexp(1.0, -15) + (active + 1.0) * std::ldexp(1.0, -19);
  return {boundPosition * factor, boundNormal * factor, boundTangent * factor};
}

double precisionTolerance(double bound, double value, int roundingBits) {
  return bound + std::ldexp(std::fabs(value), -roundingBits);
}

bool withinPrecision(double gpu, double reference, double bound, int roundingBits) {
  return std::fabs(gpu - reference) <= precisionTolerance(bound, reference, roundingBits);
}

}  // namespace sparsemorph
