#version 460
// The sparse method's vertex program (fused): the base vertices plus the evaluator's accumulator,
// decoded here, so that no compute pass runs over all vertices. Its inputs are its own
// (methods/sparse/sparse_method.cpp): the accumulator words at the program's first binding, the
// member's MorphState in set 1.
// Built 64-bit and 32-bit (sparse_variant.glsl): the accumulator's two forms, the same values.
#extension GL_GOOGLE_include_directive : require
#include "sparse_variant.glsl"
#include "morph_interface.h"
#include "morph_decode.glsl"
#include "mesh_vertex_interface.glsl"

#define SM_FUSED_SET_STATE 0  // set 1: uniform MorphState

#ifdef SM_INT32
// The vertex's position and normal sums, three 32-bit step counts each (the first 24 bytes).
layout(location = SM_RENDER_LOCATION_PROGRAM) in ivec3 inPositionSteps;
layout(location = SM_RENDER_LOCATION_PROGRAM + 1) in ivec3 inNormalSteps;
#else
layout(location = SM_RENDER_LOCATION_PROGRAM) in uvec4 inAccum;  // the first 16 bytes of the vertex's sums
#define inPositionSteps sm_steps(inAccum.xy)
#define inNormalSteps sm_steps(inAccum.zw)
#endif

// std140 gives MorphState (scalars only) the same layout as the compact pass's std430 writes.
layout(set = SM_RENDER_PROGRAM_SET, binding = SM_FUSED_SET_STATE, std140) uniform State { MorphState state; };

void main() {
  vec3 position = inPosition;
  vec3 normal = inNormal;
  float heat = 0.0;
  if (state.activeCount != 0u) {  // uniform: with all weights zero the base is drawn as it is
    position = sm_morph_position(position, inPositionSteps, state.positionUnit);
    // The state's positionUnit spans the sum of the active targets' largest components over the
    // accumulator's range: the largest move the pose allows.
    heat = length(position - inPosition) / (state.positionUnit * float(SM_ACCUM_RANGE));
    normal = sm_morph_direction(normal, inNormalSteps, state.normalUnit);
  }
  sm_emit_vertex(position, normal, heat);
}
