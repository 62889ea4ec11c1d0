// Structs and constants shared by the dense baselines (engine/src/dense_morph.cpp) and their
// shaders (dense_compute.comp, mesh_dense_attribute.vert). Valid C++20 and GLSL 4.60.
//
// Both baselines read one dense record per (vertex, target): 16 bytes holding the delta position
// and delta normal as 16-bit multiples of the target's own steps, the same quantization the
// sparse records use (morph_interface.h), so every method is exactly as precise and the dense
// ones read as few bytes as they can (one 16-byte load per vertex and target, the cheapest form
// on lavapipe, ../shared/docs/LAVAPIPE.md):
//   x: position x (low 16), y (high 16)   y: position z (low 16), 0
//   z: normal x (low 16), y (high 16)     w: normal z (low 16), 0
// As vertex attributes these are two R16G16B16A16_SNORM values at offsets 0 and 8 (w unused);
// snorm16 decodes q to q / 32767, so a slot's weight is w * step * 32767.
#ifndef SPARSEMORPH_DENSE_INTERFACE_H
#define SPARSEMORPH_DENSE_INTERFACE_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/vec4.hpp>
namespace sparsemorph::gpu {
using uint = std::uint32_t;
using vec4 = glm::vec4;
#endif

#define SM_DENSE_WG_SIZE 64
#define SM_DENSE_RECORD_BYTES 16
#define SM_DENSE_BINDING_BASE 0    // vec2[3 * vertexCount]: MorphVertex
#define SM_DENSE_BINDING_ACTIVE 1  // uniform DenseActiveList
#define SM_DENSE_BINDING_OUTPUT 2  // vec2[3 * vertexCount]: MorphVertex
#define SM_DENSE_BINDING_DELTAS 3  // uvec4 records[], an array of SM_DENSE_MAX_SEGMENTS bindings, whole targets each
#define SM_DENSE_MAX_SEGMENTS 8
#define SM_DENSE_FEW_SEGMENTS 2  // the build for 4 storage buffers a stage (dense_compute.comp, SM_DENSE_FEW)
#define SM_DENSE_MAX_ACTIVE 1024   // entries the host may list per evaluation (16 KiB uniform block)

// dense-attribute: target slots bound as vertex attribute pairs after position, normal and uv,
// its vertex program's own inputs: from the renderer's first program location and binding
// (SM_RENDER_LOCATION_PROGRAM, SM_RENDER_BINDING_PROGRAM in render_interface.h; static_asserts in
// methods/dense_attribute/dense_attribute_method.cpp), slot i's records at FIRST_BINDING + i.
#define SM_DENSE_ATTRIBUTE_SLOTS 14
#define SM_DENSE_ATTRIBUTE_FIRST_LOCATION 4
#define SM_DENSE_ATTRIBUTE_FIRST_BINDING 3
#define SM_DENSE_SET_SLOT_WEIGHTS 0  // set 1 of its vertex program: uniform DenseSlotWeights

struct DenseActiveEntry {
  uint segment;         // binding holding the target's records
  uint firstRecord;     // the target's record for vertex 0 within it
  float positionScale;  // weight * positionStep
  float normalScale;    // weight * normalStep
};

struct DenseActiveList {
  DenseActiveEntry entries[SM_DENSE_MAX_ACTIVE];
};

struct DenseParams {  // push constants of dense_compute.comp
  uint vertexCount;
  uint activeCount;
  uint pad0;
  uint pad1;
};

// Uniform block of the dense-attribute vertex shader: slot i's (position, normal) scale pair is
// weight[i / 2].xy for even i, .zw for odd i.
#define SM_DENSE_SLOT_WEIGHT_VEC4S ((SM_DENSE_ATTRIBUTE_SLOTS + 1) / 2)
struct DenseSlotWeights {
  vec4 weight[SM_DENSE_SLOT_WEIGHT_VEC4S];
};

#ifdef __cplusplus
}  // namespace sparsemorph::gpu
#endif
#endif
