#version 460
// The sparse-vertex method's posed vertices, for engines that draw a mesh in several passes and
// for read-backs: the same gather as its vertex stage (sparse_vertex_gather.glsl), written out.
#extension GL_GOOGLE_include_directive : require
#define SM_SV_SET 0
#include "sparse_vertex_gather.glsl"

layout(local_size_x = SM_SV_POSE_WG_SIZE) in;
layout(set = 1, binding = SM_SV_POSE_BINDING_BASE, std430) readonly buffer Base { float base[]; };
layout(set = 1, binding = SM_SV_POSE_BINDING_OUTPUT, std430) writeonly buffer Output { float posed[]; };
// SM_SV_NO_TANGENTS: the storage build of a mesh without tangents declares neither tangent
// binding, so that with the table and the records the pass binds 4 storage buffers (the spec's
// minimum; every binding a module declares must be in its layout).
#ifndef SM_SV_NO_TANGENTS
layout(set = 1, binding = SM_SV_POSE_BINDING_TANGENTS, std430) readonly buffer Tangents { vec4 tangents[]; };
layout(set = 1, binding = SM_SV_POSE_BINDING_TANGENTS_OUT, std430) writeonly buffer TangentsOut { vec4 posedTangents[]; };
#endif

void pose(uint v) {
  vec3 dp, dn, dt;
  sm_sv_gather(v, sm_sv_first(v), dp, dn, dt);
  const vec3 position = vec3(base[6 * v], base[6 * v + 1], base[6 * v + 2]) + dp;
  const vec3 normal = sm_sv_direction(vec3(base[6 * v + 3], base[6 * v + 4], base[6 * v + 5]), dn);
  for (int c = 0; c < 3; ++c) {
    posed[6 * v + c] = position[c];
    posed[6 * v + 3 + c] = normal[c];
  }
  // A specialization constant, not a macro: `#if` would read it as 0 and never write them.
#ifndef SM_SV_NO_TANGENTS
  if (SM_SV_IS_TANGENTS) posedTangents[v] = vec4(sm_sv_direction(tangents[v].xyz, dt), tangents[v].w);
#endif
}

// A grid-stride loop: the dispatch is clamped to maxComputeWorkGroupCount[0] (65535 on many
// devices, fewer than a large mesh's workgroups), each invocation poses every stride-th vertex.
void main() {
  const uint stride = gl_NumWorkGroups.x * SM_SV_POSE_WG_SIZE;
  for (uint v = gl_GlobalInvocationID.x; v < svParams.vertexCount; v += stride) pose(v);
}
