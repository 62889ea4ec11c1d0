// The body of the renderer's two vertex shaders (mesh_fused.vert, mesh_finalized.vert), which
// define SM_FUSED before including it. Fused: the base vertices plus the evaluator's accumulator,
// decoded here (no compute pass over all vertices). Finalized: the finalized vertex buffer as is.
// Two shaders rather than a specialization constant, so the finalized one declares no accumulator
// input that its pipeline would not provide.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "morph_interface.h"
#include "morph_decode.glsl"
#include "render_interface.h"
#include "mesh_skin.glsl"

layout(location = SM_RENDER_LOCATION_POSITION) in vec3 inPosition;
layout(location = SM_RENDER_LOCATION_NORMAL) in vec3 inNormal;
layout(location = SM_RENDER_LOCATION_UV) in vec2 inUv;
#if SM_FUSED
layout(location = SM_RENDER_LOCATION_ACCUM) in uvec4 inAccum;  // the first 16 bytes of the vertex's sums
#endif

// std140 gives MorphState (scalars only) the same layout as the compact pass's std430 writes.
layout(set = 0, binding = SM_RENDER_SET_STATE, std140) uniform State { MorphState state; };
layout(push_constant) uniform Push { RenderPush push; };

layout(location = SM_RENDER_VARYING_NORMAL) out vec3 vNormal;  // view space
layout(location = SM_RENDER_VARYING_UV) out vec2 vUv;
// How far the morph moved this vertex, relative to the largest move the pose's units allow (the
// state's positionUnit spans the sum of the active targets' largest components over the
// accumulator's range): the heat map's input. Only the fused path knows it; elsewhere 0.
layout(location = SM_RENDER_VARYING_HEAT) out float vHeat;

void main() {
  vec3 position = inPosition;
  vec3 normal = inNormal;
  vHeat = 0.0;
#if SM_FUSED
  if (state.activeCount != 0u) {  // uniform: with all weights zero the base is drawn as it is
    position = sm_morph_position(position, inAccum.xy, state.positionUnit);
    vHeat = length(position - inPosition) / (state.positionUnit * float(SM_ACCUM_RANGE));
    normal = sm_morph_direction(normal, inAccum.zw, state.normalUnit);
  }
#endif
  sm_skin(position, normal);  // after the morph; clipFromModel then holds no model transform
  gl_Position = push.clipFromModel * vec4(position, 1.0);
  vUv = inUv;
  vNormal = vec3(dot(push.viewNormalRow0.xyz, normal), dot(push.viewNormalRow1.xyz, normal),
                 dot(push.viewNormalRow2.xyz, normal));
}
