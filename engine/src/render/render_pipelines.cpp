#include "render/render_pipelines.h"

#include <cstddef>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "render_interface.h"
#include "sparsemorph/error.h"
#include "vulkan/vk_check.h"

namespace sparsemorph::render {

static_assert(sizeof(gpu::RenderPush) == 128 && offsetof(gpu::RenderPush, viewNormalRow0) == 64 &&
              offsetof(gpu::RenderPush, baseColor) == 112);
static_assert(sizeof(MorphVertex) == 24 && offsetof(MorphVertex, normal) == 12);
static_assert(SM_RENDER_LOCATION_PROGRAM > SM_RENDER_LOCATION_UV && SM_RENDER_BINDING_PROGRAM > SM_RENDER_BINDING_UV);

namespace {

struct VertexLayout {
  std::vector<VkVertexInputBindingDescription> bindings;
  std::vector<VkVertexInputAttributeDescription> attributes;
};

// Binding VERTICES: MorphVertex (base or morphed). UV: uvs, or one zero uv for every vertex
// (stride 0). From PROGRAM on: a program's own bindings and attributes (key.programInputs).
VertexLayout vertexLayout(const PipelineKey& key) {
  VertexLayout l;
  l.bindings.push_back({SM_RENDER_BINDING_VERTICES, sizeof(MorphVertex), VK_VERTEX_INPUT_RATE_VERTEX});
  l.attributes.push_back({SM_RENDER_LOCATION_POSITION, SM_RENDER_BINDING_VERTICES, VK_FORMAT_R32G32B32_SFLOAT,
                          offsetof(MorphVertex, position)});
  l.attributes.push_back({SM_RENDER_LOCATION_NORMAL, SM_RENDER_BINDING_VERTICES, VK_FORMAT_R32G32B32_SFLOAT,
                          offsetof(MorphVertex, normal)});
  l.bindings.push_back({SM_RENDER_BINDING_UV, key.uvs ? 8u : 0u, VK_VERTEX_INPUT_RATE_VERTEX});
  l.attributes.push_back({SM_RENDER_LOCATION_UV, SM_RENDER_BINDING_UV, VK_FORMAT_R32G32_SFLOAT, 0});
  const std::vector<std::uint32_t>& w = key.programInputs;
  std::size_t at = 0;
  const auto next = [&] { return at < w.size() ? w[at++] : 0u; };
  for (std::uint32_t n = next(); n > 0; --n) {
    const std::uint32_t binding = next(), stride = next();
    l.bindings.push_back({binding, stride, static_cast<VkVertexInputRate>(next())});
  }
  for (std::uint32_t n = next(); n > 0; --n) {
    const std::uint32_t location = next(), binding = next();
    const auto format = static_cast<VkFormat>(next());
    l.attributes.push_back({location, binding, format, next()});
  }
  return l;
}

VkShaderModule vertexShaderOf(const PipelineKey& key, const PipelineShaders& shaders) {
  if (key.kind != VertexInputs::Kind::Program) return shaders.vertices;
  if (shaders.program == VK_NULL_HANDLE) throw Error("render: a method's vertex program has no shader");
  return shaders.program;
}

// Everything fixed-function: triangles, depth test, no blending; lines pulled towards the camera
// in the wireframe pass so that they win the depth test against their own faces.
struct FixedState {
  VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
  VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
  VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
  VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
  VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
  VkPipelineColorBlendAttachmentState blendAttachment{};
  VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
  VkDynamicState dynamicStates[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};

  FixedState(const PipelineKey& key, VkSampleCountFlagBits samples) {
    const bool wire = key.wire;
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    raster.polygonMode = wire ? VK_POLYGON_MODE_LINE : VK_POLYGON_MODE_FILL;
    raster.depthBiasEnable = wire ? VK_TRUE : VK_FALSE;
    raster.depthBiasConstantFactor = -2.0f;
    raster.depthBiasSlopeFactor = -1.0f;
    // Culling back faces halves the triangles lavapipe sets up and bins, most of a draw's cost
    // there. The projection flips y, so a counter-clockwise face on screen is Vulkan's CCW.
    raster.cullMode = key.cullBack ? VK_CULL_MODE_BACK_BIT : VK_CULL_MODE_NONE;
    raster.frontFace = key.clockwise ? VK_FRONT_FACE_CLOCKWISE : VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    multisample.rasterizationSamples = samples;
    depth.depthTestEnable = VK_TRUE;
    depth.depthWriteEnable = VK_TRUE;
    depth.depthCompareOp = VK_COMPARE_OP_LESS;
    blendAttachment.colorWriteMask =
        VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    blend.attachmentCount = 1;
    blend.pAttachments = &blendAttachment;
    dynamic.dynamicStateCount = 2;
    dynamic.pDynamicStates = dynamicStates;
  }
};

}  // namespace

std::vector<std::uint32_t> programInputsOf(const VertexProgram& program, const VkPhysicalDeviceLimits& limits) {
  std::vector<VkVertexInputBindingDescription> bindings = program.bindings;
  std::vector<VkVertexInputAttributeDescription> attributes = program.attributes;
  if (program.vertexData != VK_NULL_HANDLE) {
    if (!bindings.empty()) throw Error("render: a vertex program gives both vertexData and bindings");
    bindings.push_back({SM_RENDER_BINDING_PROGRAM, 16, VK_VERTEX_INPUT_RATE_VERTEX});
    attributes.push_back({SM_RENDER_LOCATION_PROGRAM, SM_RENDER_BINDING_PROGRAM, VK_FORMAT_R32G32B32A32_UINT, 0});
  }
  std::vector<std::uint32_t> words{static_cast<std::uint32_t>(bindings.size())};
  for (const VkVertexInputBindingDescription& b : bindings) {
    if (b.binding < SM_RENDER_BINDING_PROGRAM || b.binding >= limits.maxVertexInputBindings ||
        b.stride > limits.maxVertexInputBindingStride) {
      throw Error("render: a vertex program's binding " + std::to_string(b.binding) + " (stride " +
                  std::to_string(b.stride) + ") is outside " + std::to_string(SM_RENDER_BINDING_PROGRAM) + ".." +
                  std::to_string(limits.maxVertexInputBindings - 1) + " or past the stride limit " +
                  std::to_string(limits.maxVertexInputBindingStride));
    }
    words.insert(words.end(), {b.binding, b.stride, static_cast<std::uint32_t>(b.inputRate)});
  }
  words.push_back(static_cast<std::uint32_t>(attributes.size()));
  for (const VkVertexInputAttributeDescription& a : attributes) {
    if (a.location < SM_RENDER_LOCATION_PROGRAM || a.location >= limits.maxVertexInputAttributes) {
      throw Error("render: a vertex program's attribute location " + std::to_string(a.location) + " is outside " +
                  std::to_string(SM_RENDER_LOCATION_PROGRAM) + ".." + std::to_string(limits.maxVertexInputAttributes - 1));
    }
    words.insert(words.end(), {a.location, a.binding, static_cast<std::uint32_t>(a.format), a.offset});
  }
  return words;
}

PipelineKey pipelineKeyOf(const VertexInputs& inputs, const DrawItem& item, bool uvs, bool wire,
                          const VkPhysicalDeviceLimits& limits) {
  PipelineKey key{inputs.kind, wire, uvs, !item.doubleSided, glm::determinant(glm::mat3(item.model)) < 0.0f,
                  item.baseColorTexture != nullptr, item.skin != nullptr && !item.skin->empty() && !inputs.skinned};
  if (inputs.kind == VertexInputs::Kind::Program) {
    if (!inputs.program || inputs.program->spirv.empty() || inputs.program->setLayout == VK_NULL_HANDLE) {
      throw Error("render: a morph's vertex inputs name a vertex program without a shader or a set layout");
    }
    key.program = reinterpret_cast<std::uintptr_t>(inputs.program->spirv.data());
    key.programSetById = inputs.program->compatibleLayout != 0;
    key.programSet = key.programSetById ? inputs.program->compatibleLayout
                                        : (std::uint64_t)(inputs.program->setLayout);  // a non-dispatchable handle
    key.programInputs = programInputsOf(*inputs.program, limits);
    for (const auto& [id, value] : inputs.program->specialization) {
      if (id < SM_RENDER_SPEC_PROGRAM) {
        throw Error("render: a vertex program's specialization constant " + std::to_string(id) + " is one of the renderer's (below " +
                    std::to_string(SM_RENDER_SPEC_PROGRAM) + ")");
      }
    }
    key.programSpecialization = inputs.program->specialization;
  }
  return key;
}

vk::Pipeline createMeshPipeline(VkDevice device, VkPipelineCache cache, VkPipelineLayout layout, const PipelineKey& key,
                                const PipelineShaders& shaders, const MeshRendererOptions& options) {
  const std::int32_t shading = key.wire                                 ? SM_SHADING_WIRE
                               : options.shading == Shading::Normals ? SM_SHADING_NORMALS
                               : options.shading == Shading::Heat    ? SM_SHADING_HEAT
                                                                     : SM_SHADING_LIT;
  const std::int32_t constants[2] = {shading, key.textured ? 1 : 0};
  const VkSpecializationMapEntry fragmentEntries[2] = {{SM_RENDER_SPEC_SHADING, 0, sizeof(std::int32_t)},
                                                       {SM_RENDER_SPEC_TEXTURED, 4, sizeof(std::int32_t)}};
  const VkSpecializationInfo fragmentSpec{2, fragmentEntries, sizeof constants, constants};
  VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                               {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = vertexShaderOf(key, shaders);
  stages[0].pName = "main";
  // The renderer's constant (skinned), then the program's own.
  std::vector<std::int32_t> vertexValues{key.skinned ? 1 : 0};
  std::vector<VkSpecializationMapEntry> vertexEntries{{SM_RENDER_SPEC_SKINNED, 0, sizeof(std::int32_t)}};
  for (const auto& [id, value] : key.programSpecialization) {
    vertexEntries.push_back({id, static_cast<std::uint32_t>(vertexValues.size() * sizeof(std::int32_t)), sizeof(std::int32_t)});
    vertexValues.push_back(value);
  }
  const VkSpecializationInfo vertexSpec{static_cast<std::uint32_t>(vertexEntries.size()), vertexEntries.data(),
                                        vertexValues.size() * sizeof(std::int32_t), vertexValues.data()};
  stages[0].pSpecializationInfo = &vertexSpec;
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = shaders.fragment;
  stages[1].pName = "main";
  stages[1].pSpecializationInfo = &fragmentSpec;

  const VertexLayout vertex = vertexLayout(key);
  VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
  vertexInput.vertexBindingDescriptionCount = static_cast<std::uint32_t>(vertex.bindings.size());
  vertexInput.pVertexBindingDescriptions = vertex.bindings.data();
  vertexInput.vertexAttributeDescriptionCount = static_cast<std::uint32_t>(vertex.attributes.size());
  vertexInput.pVertexAttributeDescriptions = vertex.attributes.data();
  const FixedState fixed(key, options.target.samples);
  VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
  rendering.colorAttachmentCount = 1;
  rendering.pColorAttachmentFormats = &options.target.color;
  rendering.depthAttachmentFormat = options.target.depth;
  VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rendering};
  info.stageCount = 2;
  info.pStages = stages;
  info.pVertexInputState = &vertexInput;
  info.pInputAssemblyState = &fixed.assembly;
  info.pViewportState = &fixed.viewport;
  info.pRasterizationState = &fixed.raster;
  info.pMultisampleState = &fixed.multisample;
  info.pDepthStencilState = &fixed.depth;
  info.pColorBlendState = &fixed.blend;
  info.pDynamicState = &fixed.dynamic;
  info.layout = layout;
  VkPipeline raw = VK_NULL_HANDLE;
  VK_CHECK(vkCreateGraphicsPipelines(device, cache, 1, &info, nullptr, &raw));
  return vk::Pipeline(device, raw);
}

}  // namespace sparsemorph::render
