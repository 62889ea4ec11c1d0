#pragma once
// The renderer's graphics pipelines: one per PipelineKey, for the formats of the caller's rendering.
#include <compare>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/render/mesh_renderer.h"
#include "vulkan/vk_handles.h"

namespace sparsemorph::render {

// What a mesh's pipeline depends on, beside the renderer's options.
struct PipelineKey {
  VertexInputs::Kind kind = VertexInputs::Kind::Vertices;
  bool wire = false;          // the wireframe overlay pass
  bool uvs = false;           // the mesh has uvs (else one zero uv at stride 0)
  bool cullBack = false;      // single-sided: back faces culled (glTF's default; doubleSided off)
  bool clockwise = false;     // front faces wind clockwise (a mirroring transform, determinant < 0)
  bool textured = false;      // a base-colour texture is sampled (else the factor alone)
  bool skinned = false;       // linear blend skinning in the vertex stage
  // Program: the method's vertex shader and set-1 layout (its compatibleLayout id, else the
  // handle), as numbers (ordered, unlike pointers), and its own vertex inputs (programInputsOf).
  std::uintptr_t program = 0;
  std::uint64_t programSet = 0;
  bool programSetById = false;  // programSet is VertexProgram::compatibleLayout, not a handle
  std::vector<std::uint32_t> programInputs;
  std::vector<std::pair<std::uint32_t, std::int32_t>> programSpecialization;
  auto operator<=>(const PipelineKey&) const = default;
};

// `item` gives the faces: culled unless it is double-sided, and their winding from the sign of
// the model matrix's determinant (glTF 2.0, "Meshes": a negative determinant flips the winding).
PipelineKey pipelineKeyOf(const VertexInputs& inputs, const DrawItem& item, bool uvs, bool wire,
                          const VkPhysicalDeviceLimits& limits);

// A program's own vertex bindings and attributes (vertexData as its one uvec4 binding), checked
// against the renderer's numbering and the device's limits, as the words PipelineKey keeps.
std::vector<std::uint32_t> programInputsOf(const VertexProgram& program, const VkPhysicalDeviceLimits& limits);

struct PipelineShaders {
  VkShaderModule vertices = VK_NULL_HANDLE;  // mesh_vertices.vert
  VkShaderModule fragment = VK_NULL_HANDLE;  // mesh.frag
  VkShaderModule program = VK_NULL_HANDLE;   // Program: the method's vertex shader
};

// Through `cache` (the device's pipeline cache; may be null).
vk::Pipeline createMeshPipeline(VkDevice device, VkPipelineCache cache, VkPipelineLayout layout, const PipelineKey& key,
                                const PipelineShaders& shaders, const MeshRendererOptions& options);

}  // namespace sparsemorph::render
