#version 460
// The finalized path: see mesh_vertex.glsl.
#define SM_FUSED 0
#extension GL_GOOGLE_include_directive : require
#include "mesh_vertex.glsl"
