// Linear blend skinning in the vertex stage, after the morph (glTF 2.0, "Skins"): the vertex by
// the weighted sum of its joints' world-space matrices, its normal by that sum's inverse
// transpose. Included by the renderer's vertex shaders; off (specialized away) for unskinned
// items and for vertices a method's own pass has skinned already (VertexInputs::skinned).
#include "render_interface.h"

#define SM_SKIN_SET 0
#define SM_SKIN_BINDING_INFLUENCES SM_RENDER_SET_INFLUENCES
#define SM_SKIN_BINDING_JOINTS SM_RENDER_SET_JOINTS
#include "skin_blend.glsl"

layout(constant_id = SM_RENDER_SPEC_SKINNED) const int kSkinned = 0;

void sm_skin(inout vec3 position, inout vec3 normal) {
  if (kSkinned == 0) return;
  mat4 m;
  if (!sm_skin_matrix(uint(gl_VertexIndex), m)) return;
  position = (m * vec4(position, 1.0)).xyz;
  normal = sm_skin_normal(m, normal);
}
