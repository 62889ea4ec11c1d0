#version 460
// A method's own vertex stage, as a test writes one (VertexInputs::Kind::Program): the base moved
// by an offset read from the method's descriptor set.
#extension GL_GOOGLE_include_directive : require
#include "mesh_vertex_interface.glsl"

layout(set = SM_RENDER_PROGRAM_SET, binding = 0, std140) uniform Offset { vec4 offset; };

void main() { sm_emit_vertex(inPosition + offset.xyz, inNormal, 0.0); }
