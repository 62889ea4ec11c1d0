// Linear blend skinning of one vertex (glTF 2.0, "Skins"): the weighted sum of its joints'
// matrices. The includer names where the two buffers are bound (skin_interface.h has their
// layout) by defining SM_SKIN_SET, SM_SKIN_BINDING_INFLUENCES and SM_SKIN_BINDING_JOINTS.
#include "skin_interface.h"

layout(set = SM_SKIN_SET, binding = SM_SKIN_BINDING_INFLUENCES, std430) readonly buffer SkinInfluences {
  uvec2 influence[];
};
#ifdef SM_SKIN_UNIFORM_JOINTS
// The joints as a uniform block (std140 lays a SkinHeader and mat4s out as std430 does), for a
// pass that must leave the storage buffers to others: at most SM_UNIFORM_JOINTS of them.
layout(set = SM_SKIN_SET, binding = SM_SKIN_BINDING_JOINTS, std140) uniform SkinJoints {
  SkinHeader skinHeader;
  mat4 joint[SM_UNIFORM_JOINTS];
};
#else
layout(set = SM_SKIN_SET, binding = SM_SKIN_BINDING_JOINTS, std430) readonly buffer SkinJoints {
  SkinHeader skinHeader;
  mat4 joint[];
};
#endif

// The blended matrix of vertex v. False when no influence with a weight names one of the joints:
// the vertex is left where it is, as the host does (scene/skinning.h).
bool sm_skin_matrix(uint v, out mat4 m) {
  const uint n = skinHeader.influences;
  const uint first = v * n;
  m = mat4(0.0);
  bool follows = false;
  for (uint k = 0u; k < n; ++k) {
    const uvec2 e = influence[first + k];
    const float w = uintBitsToFloat(e.y);
    if (w != 0.0 && e.x < skinHeader.jointCount) {
      m += w * joint[e.x];
      follows = true;
    }
  }
  return follows;
}

// A normal follows the inverse transpose; a tangent (xyz) the matrix itself. Both renormalized;
// a degenerate result keeps the direction it had.
vec3 sm_skin_normal(mat4 m, vec3 normal) {
  const vec3 n = transpose(inverse(mat3(m))) * normal;
  const float len2 = dot(n, n);
  return len2 > 0.0 ? n * inversesqrt(len2) : normal;
}

vec3 sm_skin_tangent(mat4 m, vec3 tangent) {
  const vec3 t = mat3(m) * tangent;
  const float len2 = dot(t, t);
  return len2 > 0.0 ? t * inversesqrt(len2) : tangent;
}
