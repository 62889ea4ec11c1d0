#version 460
// The fused path: see mesh_vertex.glsl.
#define SM_FUSED 1
#extension GL_GOOGLE_include_directive : require
#include "mesh_vertex.glsl"
