#version 460
// The sparse-vertex method's vertex stage (VertexInputs::Kind::Program): the base plus the active
// targets' deltas that move this vertex, fetched here (sparse_vertex_gather.glsl); no compute pass.
#extension GL_GOOGLE_include_directive : require
#include "mesh_vertex_interface.glsl"
#define SM_SV_SET SM_RENDER_PROGRAM_SET
#include "sparse_vertex_gather.glsl"

// The vertex's first row texel (its offset and first mask words), from the vertex input stage.
layout(location = SM_RENDER_LOCATION_PROGRAM) in uvec4 inRow;

void main() {
  vec3 dp, dn, dt;
  sm_sv_gather(uint(gl_VertexIndex), inRow, dp, dn, dt);
  sm_emit_vertex(inPosition + dp, sm_sv_direction(inNormal, dn), 0.0);
}
