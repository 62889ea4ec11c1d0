// The renderer's vertex interface, shared by its own vertex shaders and by a method's own vertex
// stage (VertexInputs::Kind::Program, methods/morph_method.h): the base vertex (binding VERTICES)
// and uv inputs, the push block, the varyings mesh.frag reads, and set 0's skin. A vertex shader
// computes the morphed position and normal (model space) and hands them to sm_emit_vertex(),
// which skins them (after the morph, as glTF orders it) and writes the outputs. A method's own
// resources go in descriptor set SM_RENDER_PROGRAM_SET.
#extension GL_GOOGLE_include_directive : require
#include "render_interface.h"
#include "mesh_skin.glsl"

layout(location = SM_RENDER_LOCATION_POSITION) in vec3 inPosition;
layout(location = SM_RENDER_LOCATION_NORMAL) in vec3 inNormal;
layout(location = SM_RENDER_LOCATION_UV) in vec2 inUv;

layout(push_constant) uniform Push { RenderPush push; };

layout(location = SM_RENDER_VARYING_NORMAL) out vec3 vNormal;  // view space
layout(location = SM_RENDER_VARYING_UV) out vec2 vUv;
// How far the morph moved this vertex relative to the largest move the pose allows: the heat
// map's input (0 where a path does not know it).
layout(location = SM_RENDER_VARYING_HEAT) out float vHeat;

void sm_emit_vertex(vec3 position, vec3 normal, float heat) {
  sm_skin(position, normal);  // after the morph; clipFromModel then holds no model transform
  gl_Position = push.clipFromModel * vec4(position, 1.0);
  vUv = inUv;
  vHeat = heat;
  vNormal = vec3(dot(push.viewNormalRow0.xyz, normal), dot(push.viewNormalRow1.xyz, normal),
                 dot(push.viewNormalRow2.xyz, normal));
}
