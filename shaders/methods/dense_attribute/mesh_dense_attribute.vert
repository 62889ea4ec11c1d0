#version 460
// dense-attribute, classic layout: two snorm16 attributes a target (mesh_dense_attribute.glsl).
#extension GL_GOOGLE_include_directive : require
#define SM_DENSE_PACKED 0
#include "mesh_dense_attribute.glsl"
