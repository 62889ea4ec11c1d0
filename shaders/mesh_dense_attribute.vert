#version 460
// The dense-attribute baseline, the classic renderer's way: each of up to 14 targets' dense delta
// position and delta normal are vertex attributes, summed here with their weights. Unused slots
// read a zero buffer with weight 0.
#extension GL_GOOGLE_include_directive : require
#include "dense_interface.h"
#include "render_interface.h"

layout(location = SM_RENDER_LOCATION_POSITION) in vec3 inPosition;
layout(location = SM_RENDER_LOCATION_NORMAL) in vec3 inNormal;
layout(location = SM_RENDER_LOCATION_UV) in vec2 inUv;
layout(location = SM_DENSE_ATTRIBUTE_FIRST_LOCATION) in vec3 inDeltaPosition[SM_DENSE_ATTRIBUTE_SLOTS];
layout(location = SM_DENSE_ATTRIBUTE_FIRST_LOCATION + SM_DENSE_ATTRIBUTE_SLOTS) in vec3 inDeltaNormal[SM_DENSE_ATTRIBUTE_SLOTS];

layout(set = 0, binding = 2, std140) uniform Slots { vec4 slotWeights[4]; };
layout(push_constant) uniform Push { RenderPush push; };

layout(location = 0) out vec3 vNormal;
layout(location = 1) out vec2 vUv;

void main() {
  vec3 dp = vec3(0.0);
  vec3 dn = vec3(0.0);
  for (int i = 0; i < SM_DENSE_ATTRIBUTE_SLOTS; ++i) {
    const float w = slotWeights[i / 4][i % 4];
    dp += w * inDeltaPosition[i];
    dn += w * inDeltaNormal[i];
  }
  const vec3 position = inPosition + dp;
  vec3 normal = inNormal;
  if (dn != vec3(0.0)) {
    const vec3 m = normal + dn;
    const float len2 = dot(m, m);
    if (len2 > 0.0) normal = m * inversesqrt(len2);
  }
  gl_Position = push.clipFromModel * vec4(position, 1.0);
  vUv = inUv;
  vNormal = vec3(dot(push.viewNormalRow0.xyz, normal), dot(push.viewNormalRow1.xyz, normal),
                 dot(push.viewNormalRow2.xyz, normal));
}
