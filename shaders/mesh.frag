#version 460
// Shading that shows shape: Lambert + Blinn-Phong with a key and a fill light fixed in view space,
// or the normal as colour. Output is linear; the host encodes sRGB when it writes 8-bit files.
#extension GL_GOOGLE_include_directive : require
#include "render_interface.h"

layout(constant_id = SM_RENDER_SPEC_SHADING) const int kShading = SM_SHADING_LIT;
layout(constant_id = SM_RENDER_SPEC_TEXTURED) const int kTextured = 1;

layout(push_constant) uniform Push { RenderPush push; };
layout(set = 0, binding = SM_RENDER_SET_TEXTURE) uniform sampler2D baseColorTexture;  // sRGB; white where there is none
layout(location = SM_RENDER_VARYING_NORMAL) in vec3 vNormal;
layout(location = SM_RENDER_VARYING_UV) in vec2 vUv;
layout(location = SM_RENDER_VARYING_HEAT) in float vHeat;
layout(location = 0) out vec4 outColor;

void main() {
  vec3 n = normalize(vNormal);
  if (!gl_FrontFacing) n = -n;
  if (kShading == SM_SHADING_WIRE) {
    outColor = vec4(0.02, 0.025, 0.03, 1.0);
    return;
  }
  if (kShading == SM_SHADING_NORMALS) {
    outColor = vec4(n * 0.5 + 0.5, 1.0);
    return;
  }
  const vec3 key = normalize(vec3(-0.45, 0.55, 0.70));
  const vec3 fill = normalize(vec3(0.65, -0.15, 0.45));
  const vec3 toViewer = vec3(0.0, 0.0, 1.0);
  const float diffuse = 0.06 + 0.85 * max(dot(n, key), 0.0) + 0.30 * max(dot(n, fill), 0.0);
  const float specular = 0.22 * pow(max(dot(n, normalize(key + toViewer)), 0.0), 48.0);
  // glTF: factor x texture. Without a texture the white texel is skipped, not sampled.
  const vec4 albedo = kTextured != 0 ? push.baseColor * texture(baseColorTexture, vUv) : push.baseColor;
  vec3 colour = albedo.rgb;
  if (kShading == SM_SHADING_HEAT) {
    // Unmoved stays grey; then blue, green, yellow, red as the move nears the pose's largest.
    const float h = clamp(vHeat * 1.5, 0.0, 1.0);
    const vec3 ramp = h < 0.33 ? mix(vec3(0.1, 0.2, 0.9), vec3(0.1, 0.8, 0.3), h / 0.33)
                    : h < 0.66 ? mix(vec3(0.1, 0.8, 0.3), vec3(0.95, 0.85, 0.1), (h - 0.33) / 0.33)
                               : mix(vec3(0.95, 0.85, 0.1), vec3(0.9, 0.1, 0.05), (h - 0.66) / 0.34);
    colour = vHeat > 0.0 ? ramp : vec3(0.45);
  }
  outColor = vec4(colour * diffuse + vec3(specular), albedo.a);
}
