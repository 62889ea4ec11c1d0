// Linear blend skinning in the vertex stage, after the morph (glTF 2.0, "Skins"): the vertex by
// the weighted sum of its joints' world-space matrices, its normal by that sum's inverse
// transpose. Included by the renderer's vertex shaders; off (specialized away) for unskinned items.
#include "render_interface.h"

layout(constant_id = SM_RENDER_SPEC_SKINNED) const int kSkinned = 0;
layout(set = 0, binding = SM_RENDER_SET_INFLUENCES, std430) readonly buffer Influences { uvec2 influence[]; };
layout(set = 0, binding = SM_RENDER_SET_JOINTS, std430) readonly buffer Joints {
  SkinHeader skinHeader;
  mat4 joint[];
};

void sm_skin(inout vec3 position, inout vec3 normal) {
  if (kSkinned == 0) return;
  const uint n = skinHeader.influences;
  const uint first = uint(gl_VertexIndex) * n;
  mat4 m = mat4(0.0);
  bool follows = false;
  for (uint k = 0u; k < n; ++k) {
    const uvec2 e = influence[first + k];
    const float w = uintBitsToFloat(e.y);
    if (w != 0.0 && e.x < skinHeader.jointCount) {
      m += w * joint[e.x];
      follows = true;
    }
  }
  if (!follows) return;  // no weight at all: left where it is, as on the host
  position = (m * vec4(position, 1.0)).xyz;
  const vec3 n3 = transpose(inverse(mat3(m))) * normal;
  const float len2 = dot(n3, n3);
  if (len2 > 0.0) normal = n3 * inversesqrt(len2);
}
