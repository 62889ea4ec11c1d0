#version 460
// The dense-attribute baseline, the classic renderer's way: each bound target's dense delta
// position and delta normal are vertex attributes, summed here with their weights. Compiled once
// per slot count (SM_DENSE_SLOTS, 1..SM_DENSE_ATTRIBUTE_SLOTS) so that a pipeline fetches only the targets it binds.
#extension GL_GOOGLE_include_directive : require
#include "dense_interface.h"
#include "mesh_vertex_interface.glsl"

#ifndef SM_DENSE_SLOTS
#error "SM_DENSE_SLOTS must be defined (the build compiles one module per slot count)"
#endif

// Slot i: delta position at location FIRST + 2i, delta normal at FIRST + 2i + 1 (snorm16, xyz used).
layout(location = SM_DENSE_ATTRIBUTE_FIRST_LOCATION) in vec4 inDelta[2 * SM_DENSE_SLOTS];

layout(set = 0, binding = SM_RENDER_SET_SLOT_WEIGHTS, std140) uniform Slots { DenseSlotWeights slots; };

void main() {
  vec3 dp = vec3(0.0);
  vec3 dn = vec3(0.0);
  for (int i = 0; i < SM_DENSE_SLOTS; ++i) {
    const vec2 w = (i % 2 == 0) ? slots.weight[i / 2].xy : slots.weight[i / 2].zw;
    dp += w.x * inDelta[2 * i].xyz;
    dn += w.y * inDelta[2 * i + 1].xyz;
  }
  vec3 position = inPosition + dp;
  vec3 normal = inNormal;
  if (dn != vec3(0.0)) {
    const vec3 m = normal + dn;
    const float len2 = dot(m, m);
    if (len2 > 0.0) normal = m * inversesqrt(len2);
  }
  sm_emit_vertex(position, normal, 0.0);  // only the fused sparse path knows the heat
}
