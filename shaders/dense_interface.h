// Structs and constants shared by the dense baselines (engine/src/dense_morph.cpp) and their
// shaders (dense_compute.comp, mesh_dense_attribute.vert). Valid C++20 and GLSL 4.60.
#ifndef SPARSEMORPH_DENSE_INTERFACE_H
#define SPARSEMORPH_DENSE_INTERFACE_H

#ifdef __cplusplus
#include <cstdint>
namespace sparsemorph::gpu {
using uint = std::uint32_t;
#endif

#define SM_DENSE_WG_SIZE 64
#define SM_DENSE_BINDING_BASE 0    // float[6 * vertexCount]
#define SM_DENSE_BINDING_DELTAS 1  // float[6 * vertexCount * targetCount], target-major
#define SM_DENSE_BINDING_ACTIVE 2  // DenseActiveList
#define SM_DENSE_BINDING_OUTPUT 3  // float[6 * vertexCount]
#define SM_DENSE_MAX_ACTIVE 4096   // entries the host may list per evaluation

// dense-attribute: target slots bound as vertex attribute pairs after position, normal and uv.
#define SM_DENSE_ATTRIBUTE_SLOTS 14
#define SM_DENSE_ATTRIBUTE_FIRST_LOCATION 4

struct DenseActiveEntry {
  uint target;
  float weight;
};

struct DenseActiveList {
  uint count;
  uint pad0;
  DenseActiveEntry entries[SM_DENSE_MAX_ACTIVE];
};

struct DenseParams {
  uint vertexCount;
  uint pad0;
  uint pad1;
  uint pad2;
};

struct DenseSlotWeights {  // uniform block of the dense-attribute vertex shader
  float weight[16];        // SM_DENSE_ATTRIBUTE_SLOTS used; a vec4-aligned size
};

#ifdef __cplusplus
}  // namespace sparsemorph::gpu
#endif
#endif
