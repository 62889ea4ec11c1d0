#version 460
// Optional pass 3: base + decoded accumulator -> morphed vertex buffer (position, renormalized
// normal) that any pipeline can bind. The only pass that walks every vertex; renderers that add
// the accumulator in their vertex shader skip it. For a skinned mesh it then skins (glTF: the
// morph first, then the skin), so the buffer holds what is drawn, ready for any later pass.
// Built 64-bit and 32-bit (sparse_variant.glsl: the accumulator's two forms, the same values),
// each three ways, each declaring only the bindings it reads (a module's every declared binding
// must be in its pipeline layout, even one a constant disables; pass_layouts.h):
//   plain                 positions and normals: 3 storage buffers (the spec's minimum allows 4)
//   SM_FINALIZE_FULL      with tangents and the skin, each on a specialization constant: 7
//   SM_FINALIZE_TANGENTS  the tangents alone, after the plain build, for a tangent mesh on a
//                         device that binds fewer than 7: 3 (the same arithmetic)
//   SM_FINALIZE_SKIN      with either of the two above: the skin too, its joints a uniform block
//                         (at most SM_UNIFORM_JOINTS): 4 storage buffers
#extension GL_GOOGLE_include_directive : require
#include "sparse_variant.glsl"
#include "morph_interface.h"
#include "morph_decode.glsl"

layout(local_size_x = SM_FINALIZE_WG_SIZE) in;

// The member's state as a uniform block (std140 lays MorphState's scalars out as compact's std430
// writes).
layout(set = 0, binding = SM_BINDING_STATE, std140) uniform State { MorphState state; };
#define SM_ACCUM_QUALIFIER readonly
#include "accumulator_words.glsl"
// The mesh has tangents: three sums a vertex (and, in the full build, tangents written).
layout(constant_id = SM_SPEC_TANGENTS) const bool kTangents = false;
#ifndef SM_FINALIZE_TANGENTS
layout(set = 0, binding = SM_BINDING_BASE, std430) readonly buffer Base { float base[]; };
layout(set = 0, binding = SM_BINDING_OUTPUT, std430) writeonly buffer Output { float outputs[]; };
#endif
#if defined(SM_FINALIZE_FULL) || defined(SM_FINALIZE_SKIN)
#define SM_HAS_SKIN 1
#ifdef SM_FINALIZE_SKIN
#define SM_SKIN_UNIFORM_JOINTS 1
#endif
layout(constant_id = SM_SPEC_SKINNED) const bool kSkinned = false;
#define SM_SKIN_SET 0
#define SM_SKIN_BINDING_INFLUENCES SM_BINDING_INFLUENCES
#define SM_SKIN_BINDING_JOINTS SM_BINDING_JOINTS
#include "skin_blend.glsl"
#endif
#if defined(SM_FINALIZE_FULL) || defined(SM_FINALIZE_TANGENTS)
layout(set = 0, binding = SM_BINDING_BASE_TANGENTS, std430) readonly buffer BaseTangents { vec4 baseTangents[]; };
layout(set = 0, binding = SM_BINDING_OUTPUT_TANGENTS, std430) writeonly buffer OutputTangents { vec4 outputTangents[]; };
// Tangent xyz is morphed and renormalized like the normal; w (handedness) is kept.
vec4 morphedTangent(uint v) {
  vec4 tangent = baseTangents[v];
  tangent.xyz = sm_morph_direction(tangent.xyz, accumSteps(3u * v + 2u), state.tangentUnit);
  return tangent;
}
#endif
layout(push_constant) uniform Push { FinalizeParams params; };

#ifdef SM_FINALIZE_TANGENTS
void finalizeVertex(uint v) {
  vec4 tangent = morphedTangent(v);
#ifdef SM_HAS_SKIN
  mat4 m = mat4(1.0);
  if (kSkinned && params.skin != 0u && sm_skin_matrix(v, m)) tangent.xyz = sm_skin_tangent(m, tangent.xyz);
#endif
  outputTangents[v] = tangent;
}
#else
void finalizeVertex(uint v) {
  vec3 position = vec3(base[6u * v + 0u], base[6u * v + 1u], base[6u * v + 2u]);
  vec3 normal = vec3(base[6u * v + 3u], base[6u * v + 4u], base[6u * v + 5u]);
  const uint stride = kTangents ? 3u : 2u;
  // Untouched vertices keep their base values bit for bit (all weights zero: output == base).
  position = sm_morph_position(position, accumSteps(stride * v), state.positionUnit);
  normal = sm_morph_direction(normal, accumSteps(stride * v + 1u), state.normalUnit);
#ifdef SM_HAS_SKIN
  mat4 m = mat4(1.0);
  const bool skinned = kSkinned && params.skin != 0u && sm_skin_matrix(v, m);
  if (skinned) {
    position = (m * vec4(position, 1.0)).xyz;
    normal = sm_skin_normal(m, normal);
  }
#endif
  outputs[6u * v + 0u] = position.x;
  outputs[6u * v + 1u] = position.y;
  outputs[6u * v + 2u] = position.z;
  outputs[6u * v + 3u] = normal.x;
  outputs[6u * v + 4u] = normal.y;
  outputs[6u * v + 5u] = normal.z;
#ifdef SM_FINALIZE_FULL
  if (kTangents) {
    vec4 tangent = morphedTangent(v);
    if (skinned) tangent.xyz = sm_skin_tangent(m, tangent.xyz);  // then skinned by the matrix
    outputTangents[v] = tangent;
  }
#endif
}
#endif

void main() {
  // Grid-stride loop: the host dispatches at most maxComputeWorkGroupCount[0] workgroups.
  const uint stride = gl_NumWorkGroups.x * SM_FINALIZE_WG_SIZE;
  for (uint v = gl_GlobalInvocationID.x; v < params.vertexCount; v += stride) finalizeVertex(v);
}
