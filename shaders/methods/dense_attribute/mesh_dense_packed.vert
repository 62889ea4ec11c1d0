#version 460
// dense-attribute, packed layout: one uvec4 attribute a target (mesh_dense_attribute.glsl).
#extension GL_GOOGLE_include_directive : require
#define SM_DENSE_PACKED 1
#include "mesh_dense_attribute.glsl"
