#version 460
// The dense-attribute baseline, the classic renderer's way: each bound target's dense delta
// position and delta normal are vertex attributes, summed here with their weights. Compiled once
// per slot count (SM_DENSE_SLOTS, 1..SM_DENSE_ATTRIBUTE_SLOTS) so that a pipeline fetches only the targets it binds.
#extension GL_GOOGLE_include_directive : require
#include "dense_interface.h"
#include "render_interface.h"
#include "mesh_skin.glsl"

#ifndef SM_DENSE_SLOTS
#error "SM_DENSE_SLOTS must be defined (the build compiles one module per slot count)"
#endif

layout(location = SM_RENDER_LOCATION_POSITION) in vec3 inPosition;
layout(location = SM_RENDER_LOCATION_NORMAL) in vec3 inNormal;
layout(location = SM_RENDER_LOCATION_UV) in vec2 inUv;
// Slot i: delta position at location FIRST + 2i, delta normal at FIRST + 2i + 1 (snorm16, xyz used).
layout(location = SM_DENSE_ATTRIBUTE_FIRST_LOCATION) in vec4 inDelta[2 * SM_DENSE_SLOTS];

layout(set = 0, binding = SM_RENDER_SET_SLOT_WEIGHTS, std140) uniform Slots { DenseSlotWeights slots; };
layout(push_constant) uniform Push { RenderPush push; };

layout(location = SM_RENDER_VARYING_NORMAL) out vec3 vNormal;
layout(location = SM_RENDER_VARYING_UV) out vec2 vUv;
layout(location = SM_RENDER_VARYING_HEAT) out float vHeat;  // only the fused sparse path knows it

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
  sm_skin(position, normal);  // after the morph, as the other paths
  gl_Position = push.clipFromModel * vec4(position, 1.0);
  vUv = inUv;
  vHeat = 0.0;
  vNormal = vec3(dot(push.viewNormalRow0.xyz, normal), dot(push.viewNormalRow1.xyz, normal),
                 dot(push.viewNormalRow2.xyz, normal));
}
