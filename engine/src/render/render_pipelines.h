#pragma once
// The renderer's graphics pipelines: one per PipelineKey, for the formats of the caller's rendering.
#include <compare>
#include <cstdint>
#include <span>

#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/render/mesh_renderer.h"
#include "vulkan/vk_handles.h"

namespace sparsemorph::render {

// What a mesh's pipeline depends on, beside the renderer's options.
struct PipelineKey {
  VertexInputs::Kind kind = VertexInputs::Kind::Vertices;
  std::uint32_t variant = 0;  // AddAccumulator: the accumulator stride; AddAttributes: bound slots
  bool wire = false;          // the wireframe overlay pass
  bool uvs = false;           // the mesh has uvs (else one zero uv at stride 0)
  bool cullBack = false;      // single-sided: back faces culled (glTF's default; doubleSided off)
  bool clockwise = false;     // front faces wind clockwise (a mirroring transform, determinant < 0)
  bool textured = false;      // a base-colour texture is sampled (else the factor alone)
  bool skinned = false;       // linear blend skinning in the vertex stage
  // Program: the method's vertex shader and set-1 layout, as numbers (ordered, unlike pointers).
  std::uintptr_t program = 0;
  std::uint64_t programSet = 0;
  bool programData = false;  // the program reads VertexProgram::vertexData as a vertex input
  bool packedSlots = false;  // AddAttributes: one attribute per slot (AttributeLayout::Packed)
  auto operator<=>(const PipelineKey&) const = default;
};

// `item` gives the faces: culled unless it is double-sided, and their winding from the sign of
// the model matrix's determinant (glTF 2.0, "Meshes": a negative determinant flips the winding).
PipelineKey pipelineKeyOf(const VertexInputs& inputs, const DrawItem& item, bool uvs, bool wire);

struct PipelineShaders {
  VkShaderModule vertices = VK_NULL_HANDLE;        // mesh_finalized.vert
  VkShaderModule addAccumulator = VK_NULL_HANDLE;  // mesh_fused.vert
  std::span<const vk::ShaderModule> addAttributes;  // mesh_dense_attribute.vert, index = slots - 1
  std::span<const vk::ShaderModule> addPacked;      // mesh_dense_packed.vert, index = slots - 1
  VkShaderModule fragment = VK_NULL_HANDLE;        // mesh.frag
  VkShaderModule program = VK_NULL_HANDLE;         // Program: the method's vertex shader
};

// Through `cache` (the device's pipeline cache; may be null).
vk::Pipeline createMeshPipeline(VkDevice device, VkPipelineCache cache, VkPipelineLayout layout, const PipelineKey& key,
                                const PipelineShaders& shaders, const MeshRendererOptions& options);

}  // namespace sparsemorph::render
