#version 460
// The dense-compute baseline: every vertex loops over the active targets (a list the host builds,
// as engines with dense storage do) and sums their dense fp32 deltas. No atomics; fixed order.
#extension GL_GOOGLE_include_directive : require
#include "dense_interface.h"

layout(local_size_x = SM_DENSE_WG_SIZE) in;

layout(set = 0, binding = SM_DENSE_BINDING_BASE, std430) readonly buffer Base { float base[]; };
layout(set = 0, binding = SM_DENSE_BINDING_DELTAS, std430) readonly buffer Deltas { float deltas[]; };
layout(set = 0, binding = SM_DENSE_BINDING_ACTIVE, std430) readonly buffer Active { DenseActiveList activeList; };
layout(set = 0, binding = SM_DENSE_BINDING_OUTPUT, std430) writeonly buffer Output { float outputs[]; };
layout(push_constant) uniform Push { DenseParams params; };

void morphVertex(uint v) {
  vec3 position = vec3(base[6u * v], base[6u * v + 1u], base[6u * v + 2u]);
  vec3 normal = vec3(base[6u * v + 3u], base[6u * v + 4u], base[6u * v + 5u]);
  vec3 dp = vec3(0.0);
  vec3 dn = vec3(0.0);
  for (uint i = 0u; i < activeList.count; ++i) {
    const float w = activeList.entries[i].weight;
    const uint o = 6u * (activeList.entries[i].target * params.vertexCount + v);
    dp += w * vec3(deltas[o], deltas[o + 1u], deltas[o + 2u]);
    dn += w * vec3(deltas[o + 3u], deltas[o + 4u], deltas[o + 5u]);
  }
  position += dp;
  if (dn != vec3(0.0)) {
    const vec3 m = normal + dn;
    const float len2 = dot(m, m);
    if (len2 > 0.0) normal = m * inversesqrt(len2);
  }
  outputs[6u * v] = position.x;
  outputs[6u * v + 1u] = position.y;
  outputs[6u * v + 2u] = position.z;
  outputs[6u * v + 3u] = normal.x;
  outputs[6u * v + 4u] = normal.y;
  outputs[6u * v + 5u] = normal.z;
}

void main() {
  const uint stride = gl_NumWorkGroups.x * SM_DENSE_WG_SIZE;
  for (uint v = gl_GlobalInvocationID.x; v < params.vertexCount; v += stride) morphVertex(v);
}
