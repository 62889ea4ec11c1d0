// Structs and constants shared by the renderer (engine/src/render/) and its shaders (mesh_*.vert,
// mesh.frag). Valid C++20 and GLSL 4.60; checked by static_asserts in render/render_pipelines.cpp.
#ifndef SPARSEMORPH_RENDER_INTERFACE_H
#define SPARSEMORPH_RENDER_INTERFACE_H

#include "skin_interface.h"  // SkinHeader: the head of a skinned item's joint buffer range

#ifdef __cplusplus
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>
namespace sparsemorph::gpu {
using mat4 = glm::mat4;
using vec4 = glm::vec4;
using uint = std::uint32_t;
#endif

// Vertex inputs
#define SM_RENDER_LOCATION_POSITION 0
#define SM_RENDER_LOCATION_NORMAL 1
#define SM_RENDER_LOCATION_UV 3        // TEXCOORD_0 (a single zero uv for meshes without uvs)
#define SM_RENDER_LOCATION_PROGRAM 4   // Kind::Program: the first of the program's own attributes

// Vertex buffer bindings
#define SM_RENDER_BINDING_VERTICES 0    // MorphVertex: the base, or a method's morphed vertices
#define SM_RENDER_BINDING_UV 2          // vec2 uvs (stride 0 over one zero uv without them)
#define SM_RENDER_BINDING_PROGRAM 3     // Kind::Program: the first of the program's own bindings

// Descriptor set 0 (bindings 0 and 2 are free)
#define SM_RENDER_SET_TEXTURE 1       // sampler2D base colour (white without a texture)
#define SM_RENDER_SET_INFLUENCES 3    // skinned: uvec2 (joint, weight bits) per influence, influences per vertex in a row
#define SM_RENDER_SET_JOINTS 4        // skinned: SkinHeader, then the joint matrices (world space)

// Descriptor set 1: a method's own vertex stage (VertexInputs::Kind::Program) binds its resources here.
#define SM_RENDER_PROGRAM_SET 1

// Specialization constants
#define SM_RENDER_SPEC_SHADING 1       // SM_SHADING_*
#define SM_RENDER_SPEC_TEXTURED 2      // 1: sample the base-colour texture (skipped without one: a white texel)
#define SM_RENDER_SPEC_SKINNED 3       // 1: linear blend skinning after the morph (vertex stage)
#define SM_RENDER_SPEC_PROGRAM 16      // the first id a method's vertex program may use (VertexProgram::specialization)

#define SM_SHADING_LIT 0
#define SM_SHADING_NORMALS 1
#define SM_SHADING_WIRE 2              // the wireframe overlay pass: a flat dark line colour
#define SM_SHADING_HEAT 3              // lit, tinted by the vertex stage's heat (a program's; 0 otherwise)

// Vertex shader outputs (fragment inputs)
#define SM_RENDER_VARYING_NORMAL 0
#define SM_RENDER_VARYING_UV 1
#define SM_RENDER_VARYING_HEAT 2       // how far the morph moved the vertex over the most the pose allows: 0..sqrt(3)

struct RenderPush {  // 128 bytes: the guaranteed push-constant minimum
  mat4 clipFromModel;
  vec4 viewNormalRow0;  // rows of the view-space normal matrix (xyz)
  vec4 viewNormalRow1;
  vec4 viewNormalRow2;
  vec4 baseColor;       // linear RGBA (glTF baseColorFactor)
};

#ifdef __cplusplus
}  // namespace sparsemorph::gpu
#endif
#endif
