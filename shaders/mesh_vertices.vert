#version 460
// The renderer's own vertex stage: MorphVertex as they are (the base, or a method's morphed
// vertices), skinned after the morph where the item is skinned. Every morph that brings no
// vertex program of its own draws through it.
#extension GL_GOOGLE_include_directive : require
#include "mesh_vertex_interface.glsl"

void main() {
  sm_emit_vertex(inPosition, inNormal, 0.0);
}
