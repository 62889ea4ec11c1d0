#version 460
// The dense-compute baseline: every vertex loops over the active targets (a list the host builds,
// as engines with dense storage do) and sums their dense deltas, one 16-byte load per vertex and
// target (dense_interface.h). No atomics; fixed order.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "dense_interface.h"
#include "morph_interface.h"

layout(local_size_x = SM_DENSE_WG_SIZE) in;

layout(set = 0, binding = SM_DENSE_BINDING_BASE, std430) readonly buffer Base { vec2 base[]; };
layout(set = 0, binding = SM_DENSE_BINDING_ACTIVE, std140) uniform Active { DenseActiveList activeList; };
layout(set = 0, binding = SM_DENSE_BINDING_OUTPUT, std430) writeonly buffer Output { vec2 outputs[]; };
// The segments' array: SM_DENSE_MAX_SEGMENTS bindings, or SM_DENSE_FEW_SEGMENTS in the build for
// devices that allow fewer storage buffers a stage (with base and output: 4, the spec's minimum).
#ifdef SM_DENSE_FEW
layout(set = 0, binding = SM_DENSE_BINDING_DELTAS, std430) readonly buffer Deltas { uvec4 records[]; } deltas[SM_DENSE_FEW_SEGMENTS];
#else
layout(set = 0, binding = SM_DENSE_BINDING_DELTAS, std430) readonly buffer Deltas { uvec4 records[]; } deltas[SM_DENSE_MAX_SEGMENTS];
#endif
layout(push_constant) uniform Push { DenseParams params; };

void morphVertex(uint v) {
  // MorphVertex (24 bytes) as three vec2: fewer, wider accesses than six floats.
  const vec2 a = base[3u * v];
  const vec2 b = base[3u * v + 1u];
  const vec2 c = base[3u * v + 2u];
  vec3 position = vec3(a, b.x);
  vec3 normal = vec3(b.y, c);
  vec3 dp = vec3(0.0);
  vec3 dn = vec3(0.0);
  for (uint i = 0u; i < params.activeCount; ++i) {
    const DenseActiveEntry e = activeList.entries[i];
    const uvec4 r = deltas[e.segment].records[e.firstRecord + v];
    dp += e.positionScale * vec3(sm_unpack_lo16(r.x), sm_unpack_hi16(r.x), sm_unpack_lo16(r.y));
    dn += e.normalScale * vec3(sm_unpack_lo16(r.z), sm_unpack_hi16(r.z), sm_unpack_lo16(r.w));
  }
  position += dp;
  if (dn != vec3(0.0)) {
    const vec3 m = normal + dn;
    const float len2 = dot(m, m);
    if (len2 > 0.0) normal = m * inversesqrt(len2);
  }
  outputs[3u * v] = position.xy;
  outputs[3u * v + 1u] = vec2(position.z, normal.x);
  outputs[3u * v + 2u] = normal.yz;
}

void main() {
  const uint stride = gl_NumWorkGroups.x * SM_DENSE_WG_SIZE;
  for (uint v = gl_GlobalInvocationID.x; v < params.vertexCount; v += stride) morphVertex(v);
}
