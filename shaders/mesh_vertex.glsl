// The body of the renderer's two vertex shaders (mesh_fused.vert, mesh_finalized.vert), which
// define SM_FUSED before including it. Fused: the base vertices plus the evaluator's accumulator,
// decoded here (no compute pass over all vertices). Finalized: the finalized vertex buffer as is.
// Two shaders rather than a specialization constant, so the finalized one declares no accumulator
// input that its pipeline would not provide.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "morph_interface.h"
#include "morph_decode.glsl"
#include "mesh_vertex_interface.glsl"

#if SM_FUSED
layout(location = SM_RENDER_LOCATION_ACCUM) in uvec4 inAccum;  // the first 16 bytes of the vertex's sums
#endif

// std140 gives MorphState (scalars only) the same layout as the compact pass's std430 writes.
layout(set = 0, binding = SM_RENDER_SET_STATE, std140) uniform State { MorphState state; };

void main() {
  vec3 position = inPosition;
  vec3 normal = inNormal;
  float heat = 0.0;
#if SM_FUSED
  if (state.activeCount != 0u) {  // uniform: with all weights zero the base is drawn as it is
    position = sm_morph_position(position, inAccum.xy, state.positionUnit);
    // The state's positionUnit spans the sum of the active targets' largest components over the
    // accumulator's range: the largest move the pose allows.
    heat = length(position - inPosition) / (state.positionUnit * float(SM_ACCUM_RANGE));
    normal = sm_morph_direction(normal, inAccum.zw, state.normalUnit);
  }
#endif
  sm_emit_vertex(position, normal, heat);
}
