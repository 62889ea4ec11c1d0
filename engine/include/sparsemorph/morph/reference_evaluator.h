#pragma once
// The CPU reference evaluator: the oracle every GPU result is checked against, and the precision
// every method guarantees against it.
//
// Layer `morph/` owns the data model (morph_mesh.h), its validation and building, the GPU delta
// encoding and the sparse evaluator (methods/sparse/morph_evaluator.h). It uses `vulkan/` and nothing above.
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph {

// A target takes part when its weight is finite and |weight| > threshold (the GPU's rule).
bool isActiveWeight(float weight, float threshold);

// Throws Error when weights.size() != mesh.targetCount() or a weight is NaN/Inf or past
// MeshLimits::maxAbsWeight. `what` names the caller in the message.
void validateWeights(const MorphMesh& mesh, std::span<const float> weights, const char* what);

struct ReferencePose {
  std::vector<glm::dvec3> positionDeltas;   // sum_i w_i * dp_i, per vertex
  std::vector<glm::dvec3> normalDeltas;     // sum_i w_i * dn_i, per vertex
  std::vector<glm::dvec3> positions;        // base + positionDeltas
  std::vector<glm::dvec3> normals;          // normalize(base + normalDeltas), see below
  std::vector<std::uint8_t> normalTouched;  // 1 where some active target has a normal delta
  // Meshes with tangents: xyz morphed and renormalized like the normal, w kept.
  std::vector<glm::dvec3> tangentDeltas;
  std::vector<glm::dvec4> tangents;
  std::vector<std::uint8_t> tangentTouched;
};

// final_v = base_v + sum_i w_i * delta_i,v, accumulated in double. A vertex that no active target
// moves keeps its base normal as given; any other normal is renormalized, and a zero-length result
// keeps the base normal (the GPU does the same).
ReferencePose evaluateReference(const MorphMesh& mesh, std::span<const float> weights, float threshold = 0.0f);

// The precision the GPU evaluator guarantees, per vertex and component, for these weights:
//   |gpu delta - reference delta| <= B * (2^-15 + (K + 1) * 2^-19)
// where B = sum over active targets of |w_i| * (largest |delta component| of target i) and K is
// the number of active targets. The 2^-15 term is the 16-bit storage of deltas (half a step of
// max/32767); the second is the 21-bit fixed-point accumulator (at most one step of rounding per
// active target, one step being about B / 2^20). Morphed positions add the rounding of one fp32
// addition: position tolerance = bound + 2^-23 * |position|.
struct PrecisionBound {
  double position = 0.0;
  double normal = 0.0;
  double tangent = 0.0;
};
PrecisionBound precisionBound(const MorphMesh& mesh, std::span<const float> weights, float threshold = 0.0f);

// The one tolerance rule for a GPU component against the reference: the stated bound plus the
// rounding of the last fp32 operation on a value of that size, 2^-roundingBits * |value|. A
// morphed position is one fp32 addition (23 bits); a decoded delta sum, 22.
double precisionTolerance(double bound, double value, int roundingBits = 23);
// |gpu - reference| <= precisionTolerance(bound, reference, roundingBits); false for NaN.
bool withinPrecision(double gpu, double reference, double bound, int roundingBits = 23);

}  // namespace sparsemorph
