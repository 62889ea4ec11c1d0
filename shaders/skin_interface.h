// The skin data shared by the C++ engine and the two shaders that skin (the renderer's vertex
// stage, mesh_skin.glsl, and the evaluator's finalize pass, morph_finalize.comp). Valid C++20 and
// GLSL 4.60; sizes checked in engine/src/morph/morph_interface_checks.cpp.
//
// Influences: one uvec2 (joint, weight as float bits) per influence, `influences` per vertex in a
// row. Joints: a SkinHeader, then `jointCount` joint matrices (world space, glTF's
// world(joint) * inverseBindMatrix). A jointCount of 0 skins nothing: every vertex stays as is.
#ifndef SPARSEMORPH_SKIN_INTERFACE_H
#define SPARSEMORPH_SKIN_INTERFACE_H

#ifdef __cplusplus
#include <cstdint>
namespace sparsemorph::gpu {
using uint = std::uint32_t;
#endif

// Joints a uniform block of the spec's minimum maxUniformBufferRange (16 KiB) holds after its
// SkinHeader: (16384 - 16) / 64.
#define SM_UNIFORM_JOINTS 255

struct SkinHeader {
  uint influences;  // per vertex
  uint jointCount;
  uint pad0;
  uint pad1;
};

#ifdef __cplusplus
}  // namespace sparsemorph::gpu
#endif
#endif
