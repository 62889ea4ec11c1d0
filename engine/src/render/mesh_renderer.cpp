#include "sparsemorph/render/mesh_renderer.h"

#include <algorithm>
#include <iterator>
#include <cstring>
#include <map>
#include <vector>

#include <glm/gtc/matrix_access.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include "mesh.frag.spv.h"
#include "mesh_vertices.vert.spv.h"
#include "render/render_pipelines.h"
#include "render_interface.h"
#include "sparsemorph/error.h"
#include "sparsemorph/vulkan/device_info.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/gpu_image.h"
#include "vulkan/vk_check.h"
#include "vulkan/vk_objects.h"

namespace sparsemorph {

namespace {

constexpr VkShaderStageFlags kPushStages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;

// What the caller enabled, not only what the device supports: a pipeline made without it would
// draw on some drivers and be invalid on all. The renderer's own vertex stage uses no 64-bit
// integers, so a device without shaderInt64 draws every method that does not need it itself.
void checkDevice(const GpuDevice& d, const MeshRendererOptions& options) {
  requireFeatures(d, {.dynamicRendering = true}, "the renderer");
  if (options.wireframe) requireFeatures(d, {.fillModeNonSolid = true}, "the wireframe overlay");
  if (options.framesInFlight == 0) throw Error("MeshRendererOptions::framesInFlight must be at least 1");
}

// Per frame in flight: the joint matrices and the descriptor sets, kept and grown.
struct FrameResources {
  vk::GpuBuffer joints;  // SkinHeader + joint matrices per skinned item, at storage-offset alignment
  vk::DescriptorPool pool;
  std::uint32_t poolSets = 0;
};

}  // namespace

struct MeshRenderer::Impl {
  GpuDevice device;
  MeshRendererOptions options;
  vk::DescriptorSetLayout setLayout;
  vk::PipelineLayout layout;
  vk::ShaderModule verticesShader;
  vk::ShaderModule fragmentShader;
  std::map<render::PipelineKey, vk::Pipeline> pipelines;
  // Methods' own vertex stages (VertexInputs::Kind::Program): a module per shader, a pipeline
  // layout (set 0 as the renderer's, set 1 the method's, the same push range) per set-1 layout
  // (by PipelineKey::programSet: a compatible-layout id or the handle).
  std::map<const std::uint32_t*, vk::ShaderModule> programShaders;
  std::map<std::pair<bool, std::uint64_t>, vk::PipelineLayout> programLayouts;
  VkPhysicalDeviceLimits limits{};
  vk::GpuBuffer zeroUv;            // bound with stride 0 for meshes without uvs
  vk::Sampler sampler;
  std::map<const TextureImage*, vk::GpuImage> textures;  // uploaded once per TextureImage
  std::map<const SkinWeights*, vk::GpuBuffer> influences;  // uploaded once per SkinWeights
  vk::GpuBuffer placeholderStorage;  // SM_RENDER_SET_INFLUENCES / JOINTS of unskinned items
  VkDeviceSize storageAlignment = 256;
  vk::GpuImage white;                                    // for items without a texture
  std::vector<FrameResources> frames;

  Impl(const GpuDevice& d, const MeshRendererOptions& o) : device(d), options(o), frames(o.framesInFlight) {
    checkDevice(d, o);
    limits = describeDevice(d).properties.limits;
    storageAlignment = std::max<VkDeviceSize>(limits.minStorageBufferOffsetAlignment, 16);
    const VkDescriptorSetLayoutBinding bindings[3] = {
        {SM_RENDER_SET_TEXTURE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
        {SM_RENDER_SET_INFLUENCES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr},
        {SM_RENDER_SET_JOINTS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr}};
    setLayout = vk::createDescriptorSetLayout(d.device, bindings);
    layout = vk::createPipelineLayout(d.device, setLayout.get(), {kPushStages, 0, sizeof(gpu::RenderPush)});
    verticesShader = vk::createShaderModule(d.device, k_mesh_vertices_vert_spv);
    fragmentShader = vk::createShaderModule(d.device, k_mesh_frag_spv);
    zeroUv = vk::GpuBuffer(d, 16, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                           vk::MemoryUse::DeviceLocal, "the zero-uv buffer");
    zeroUv.upload(std::vector<std::byte>(16, std::byte{0}));
    placeholderStorage = vk::GpuBuffer(d, 80, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::DeviceLocal,
                                       "the placeholder skin buffer");
    sampler = createSampler();
    const std::uint8_t whitePixel[4] = {255, 255, 255, 255};
    white = vk::uploadSampledImage(d, 1, 1, whitePixel, "white texture");
  }

  vk::Sampler createSampler() const {
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = VK_FILTER_LINEAR;
    info.minFilter = VK_FILTER_LINEAR;
    info.addressModeU = VK_SAMPLER_ADDRESS_MODE_REPEAT;  // glTF's default wrap
    info.addressModeV = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    info.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    info.maxLod = 0.0f;
    VkSampler raw = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSampler(device.device, &info, nullptr, &raw));
    return vk::Sampler(device.device, raw);
  }

  VkImageView textureView(const TextureImage* texture) {
    if (!texture) return white.view.get();
    auto it = textures.find(texture);
    if (it == textures.end()) {
      if (!texture->error.empty()) throw Error(texture->error);
      if (texture->width == 0 || texture->height == 0 ||
          texture->rgba.size() != std::size_t(texture->width) * texture->height * 4) {
        throw Error(texture->source + ": texture has no pixels");
      }
      it = textures.emplace(texture, vk::uploadSampledImage(device, texture->width, texture->height, texture->rgba,
                                                            "base-colour texture " + texture->source))
               .first;
    }
    return it->second.view.get();
  }

  // The pipeline layout an item draws with: the renderer's, or set 0 + the method's set 1.
  VkPipelineLayout layoutOf(const VertexInputs& in) {
    if (in.kind != VertexInputs::Kind::Program || !in.program) return layout.get();
    const bool byId = in.program->compatibleLayout != 0;
    const std::pair<bool, std::uint64_t> key{byId, byId ? in.program->compatibleLayout : (std::uint64_t)(in.program->setLayout)};
    auto it = programLayouts.find(key);
    if (it == programLayouts.end()) {
      const VkDescriptorSetLayout sets[2] = {setLayout.get(), in.program->setLayout};
      static_assert(SM_RENDER_PROGRAM_SET == 1);
      VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
      const VkPushConstantRange push{kPushStages, 0, sizeof(gpu::RenderPush)};
      info.setLayoutCount = 2;
      info.pSetLayouts = sets;
      info.pushConstantRangeCount = 1;
      info.pPushConstantRanges = &push;
      VkPipelineLayout raw = VK_NULL_HANDLE;
      VK_CHECK(vkCreatePipelineLayout(device.device, &info, nullptr, &raw));
      it = programLayouts.emplace(key, vk::PipelineLayout(device.device, raw)).first;
    }
    return it->second.get();
  }

  VkPipeline pipeline(const render::PipelineKey& key, const VertexInputs& in) {
    if (auto it = pipelines.find(key); it != pipelines.end()) return it->second.get();
    render::PipelineShaders shaders{verticesShader.get(), fragmentShader.get()};
    if (key.kind == VertexInputs::Kind::Program) {
      auto it = programShaders.find(in.program->spirv.data());
      if (it == programShaders.end()) {
        it = programShaders.emplace(in.program->spirv.data(), vk::createShaderModule(device.device, in.program->spirv)).first;
      }
      shaders.program = it->second.get();
    }
    return pipelines.emplace(key, render::createMeshPipeline(device.device, device.pipelineCache, layoutOf(in), key, shaders, options))
        .first->second.get();
  }

  static const MeshMorph& morphOf(const DrawItem& item) {
    if (!item.morph) throw Error("render: a draw item has no morph");
    return *item.morph;
  }

  // The item's still triangles are drawn apart (VertexInputs::splitIndices).
  static bool splits(const VertexInputs& in) {
    return in.splitIndices != VK_NULL_HANDLE && in.kind == VertexInputs::Kind::Program;
  }

  // What one item's draw needs this frame, looked up once: its vertex inputs, the fill (and
  // wireframe) pipeline, its texture; `set` is written by writeSets().
  struct ItemDraw {
    VertexInputs in;
    VkPipeline pipelines[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};  // fill, wireframe
    // A split draw (splits()): the plain pipelines for the triangles nothing moves.
    VkPipeline plainPipelines[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};
    VkImageView texture = VK_NULL_HANDLE;
    VkBuffer influences = VK_NULL_HANDLE;  // skinned items
    std::uint32_t influencesPerVertex = 0;
    std::span<const glm::mat4> joints;
    VkDeviceSize jointOffset = 0;  // into the frame's joint buffer, set by writeJoints()
    VkDescriptorSet set = VK_NULL_HANDLE;
    VkPipelineLayout layout = VK_NULL_HANDLE;  // the renderer's, or with a method's set 1
  };
  std::vector<ItemDraw> draws;  // kept between frames: no allocation per frame once grown

  // Creates what is missing (pipelines, textures) and fills `draws`, one entry per item.
  void prepare(std::span<const DrawItem> items) {
    draws.resize(items.size());
    for (std::size_t i = 0; i < items.size(); ++i) {
      const MeshMorph& morph = morphOf(items[i]);
      const bool uvs = morph.geometry().uvs != VK_NULL_HANDLE;
      ItemDraw& d = draws[i];
      d.in = morph.vertexInputs();
      d.pipelines[0] = pipeline(render::pipelineKeyOf(d.in, items[i], uvs, false, limits), d.in);
      d.pipelines[1] =
          options.wireframe ? pipeline(render::pipelineKeyOf(d.in, items[i], uvs, true, limits), d.in) : VK_NULL_HANDLE;
      d.layout = layoutOf(d.in);
      if (splits(d.in)) {
        const VertexInputs plain{VertexInputs::Kind::Vertices, d.in.vertices};
        d.plainPipelines[0] = pipeline(render::pipelineKeyOf(plain, items[i], uvs, false, limits), plain);
        d.plainPipelines[1] =
            options.wireframe ? pipeline(render::pipelineKeyOf(plain, items[i], uvs, true, limits), plain) : VK_NULL_HANDLE;
      }
      d.texture = textureView(items[i].baseColorTexture);
      d.influences = d.in.skinned ? VK_NULL_HANDLE : influenceBuffer(items[i]);  // skinned by the morph's own pass
      d.influencesPerVertex = d.influences != VK_NULL_HANDLE ? items[i].skin->influences : 0;
      d.joints = items[i].joints;
    }
  }

  // A skinned item's influences on the device, uploaded on first use; checked against its mesh
  // and its joints so that the vertex stage reads nothing out of bounds.
  VkBuffer influenceBuffer(const DrawItem& item) {
    if (!item.skin || item.skin->empty()) return VK_NULL_HANDLE;
    const SkinWeights& skin = *item.skin;
    checkSkinCoverage(skin, item.morph->geometry().vertexCount, "render: a skinned item");
    if (skin.maxJoint >= item.joints.size()) {
      throw Error("render: a skinned item names joint " + std::to_string(skin.maxJoint) + " but has " +
                  std::to_string(item.joints.size()) + " joint matrices");
    }
    auto it = influences.find(&skin);
    if (it == influences.end()) {
      const std::vector<std::uint32_t> packed = packInfluences(skin);
      vk::GpuBuffer buffer(device, std::max<VkDeviceSize>(packed.size() * 4, 16),
                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryUse::DeviceLocal,
                           "skin influences");
      buffer.upload(std::as_bytes(std::span(packed)));
      it = influences.emplace(&skin, std::move(buffer)).first;
    }
    return it->second.get();
  }

  // Frame f's joint buffer: each skinned item's header and matrices, at draws[i].jointOffset.
  void writeJoints(FrameResources& frame) {
    VkDeviceSize size = 0;
    for (std::size_t i = 0; i < draws.size(); ++i) {
      if (draws[i].influences == VK_NULL_HANDLE) continue;
      draws[i].jointOffset = size;
      size += (sizeof(gpu::SkinHeader) + draws[i].joints.size_bytes() + storageAlignment - 1) / storageAlignment * storageAlignment;
    }
    if (size == 0) return;
    if (frame.joints.size() < size) {
      frame.joints = vk::GpuBuffer(device, size, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::PerFrame,
                                   "the joint-matrix buffer");
    }
    for (std::size_t i = 0; i < draws.size(); ++i) {
      if (draws[i].influences == VK_NULL_HANDLE) continue;
      char* at = static_cast<char*>(frame.joints.mapped()) + draws[i].jointOffset;
      const gpu::SkinHeader header{draws[i].influencesPerVertex, static_cast<std::uint32_t>(draws[i].joints.size()), 0, 0};
      std::memcpy(at, &header, sizeof header);
      const auto& joints = draws[i].joints;
      if (!joints.empty()) std::memcpy(at + sizeof header, joints.data(), joints.size_bytes());
    }
  }

  // The per-item descriptor sets of frame `f` (into draws[i].set): the texture and the skin.
  void writeSets(std::uint32_t f) {
    FrameResources& frame = frames.at(f);
    const auto setCount = static_cast<std::uint32_t>(std::max<std::size_t>(draws.size(), 1));
    if (frame.poolSets < setCount) {
      const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, setCount},
                                             {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 * setCount}};
      frame.pool = vk::createDescriptorPool(device.device, setCount, sizes);
      frame.poolSets = setCount;
    }
    VK_CHECK(vkResetDescriptorPool(device.device, frame.pool.get(), 0));
    writeJoints(frame);
    for (std::size_t i = 0; i < draws.size(); ++i) {
      draws[i].set = vk::allocateSet(device.device, frame.pool.get(), setLayout.get());
      const VkDescriptorImageInfo image{sampler.get(), draws[i].texture, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
      const bool skinned = draws[i].influences != VK_NULL_HANDLE;
      const VkDescriptorBufferInfo influence = skinned ? VkDescriptorBufferInfo{draws[i].influences, 0, VK_WHOLE_SIZE}
                                                       : VkDescriptorBufferInfo{placeholderStorage.get(), 0, VK_WHOLE_SIZE};
      const VkDescriptorBufferInfo joints =
          skinned ? VkDescriptorBufferInfo{frame.joints.get(), draws[i].jointOffset, sizeof(gpu::SkinHeader) + draws[i].joints.size_bytes()}
                  : VkDescriptorBufferInfo{placeholderStorage.get(), 0, VK_WHOLE_SIZE};
      const vk::DescriptorWrite writes[3] = {
          {SM_RENDER_SET_TEXTURE, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, {}, &image},
          {SM_RENDER_SET_INFLUENCES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&influence, 1}},
          {SM_RENDER_SET_JOINTS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&joints, 1}}};
      vk::writeDescriptors(device, limits, draws[i].set, writes);  // every frame: the limits read once
    }
  }

  // The base (or morphed vertices), the uvs, and a program's own buffers at its bindings.
  void bindVertexInputs(VkCommandBuffer cmd, const VertexInputs& in, VkBuffer uvs) const {
    const VkDeviceSize zero = 0;
    vkCmdBindVertexBuffers(cmd, SM_RENDER_BINDING_VERTICES, 1, &in.vertices, &in.verticesOffset);
    const VkBuffer uvBuffer = uvs != VK_NULL_HANDLE ? uvs : zeroUv.get();
    vkCmdBindVertexBuffers(cmd, SM_RENDER_BINDING_UV, 1, &uvBuffer, &zero);
    if (in.kind != VertexInputs::Kind::Program || !in.program) return;
    if (in.program->vertexData != VK_NULL_HANDLE) {
      vkCmdBindVertexBuffers(cmd, SM_RENDER_BINDING_PROGRAM, 1, &in.program->vertexData, &zero);
    }
    const std::vector<VkVertexInputBindingDescription>& bindings = in.program->bindings;
    if (in.programBuffers.size() != bindings.size() || in.programOffsets.size() != bindings.size()) {
      throw Error("render: a vertex program has " + std::to_string(bindings.size()) + " bindings but its morph gives " +
                  std::to_string(in.programBuffers.size()) + " buffers and " + std::to_string(in.programOffsets.size()) +
                  " offsets");
    }
    // Runs of consecutive binding numbers in one call (dense-attribute's slots: one, not fourteen).
    for (std::size_t first = 0; first < bindings.size();) {
      std::size_t end = first + 1;
      while (end < bindings.size() && bindings[end].binding == bindings[end - 1].binding + 1) ++end;
      vkCmdBindVertexBuffers(cmd, bindings[first].binding, static_cast<std::uint32_t>(end - first), &in.programBuffers[first],
                             &in.programOffsets[first]);
      first = end;
    }
  }

  void drawItem(VkCommandBuffer cmd, const DrawItem& item, const ItemDraw& d, const CameraMatrices& camera,
                bool wire) const {
    const MeshGeometry& g = item.morph->geometry();
    const bool split = splits(d.in);
    gpu::RenderPush push;
    push.clipFromModel = camera.projection * camera.view * item.model;
    const glm::mat3 normalMatrix = glm::inverseTranspose(glm::mat3(camera.view * item.model));
    push.viewNormalRow0 = glm::vec4(glm::row(normalMatrix, 0), 0.0f);
    push.viewNormalRow1 = glm::vec4(glm::row(normalMatrix, 1), 0.0f);
    push.viewNormalRow2 = glm::vec4(glm::row(normalMatrix, 2), 0.0f);
    push.baseColor = item.baseColor;
    bindVertexInputs(cmd, d.in, g.uvs);
    // Binds a pipeline with its sets and push constants (set 0 and the push range are the same in
    // every layout of the renderer; set 1 is a program's).
    const auto use = [&](VkPipeline pipeline, VkPipelineLayout with, bool program) {
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, with, 0, 1, &d.set, 0, nullptr);
      if (program) {
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, with, SM_RENDER_PROGRAM_SET, 1,
                                &d.in.program->set, 0, nullptr);
      }
      vkCmdPushConstants(cmd, with, kPushStages, 0, sizeof push, &push);
    };
    if (split) {
      const std::uint32_t plain = std::min(d.in.plainIndexCount, g.indexCount);
      vkCmdBindIndexBuffer(cmd, d.in.splitIndices, 0, VK_INDEX_TYPE_UINT32);
      if (plain > 0) {
        use(d.plainPipelines[wire ? 1 : 0], layout.get(), false);
        vkCmdDrawIndexed(cmd, plain, 1, 0, 0, 0);
      }
      use(d.pipelines[wire ? 1 : 0], d.layout, true);
      if (g.indexCount > plain) vkCmdDrawIndexed(cmd, g.indexCount - plain, 1, plain, 0, 0);
      return;
    }
    use(d.pipelines[wire ? 1 : 0], d.layout, d.in.kind == VertexInputs::Kind::Program);
    if (g.indexCount > 0) {
      vkCmdBindIndexBuffer(cmd, g.indices, 0, VK_INDEX_TYPE_UINT32);
      vkCmdDrawIndexed(cmd, g.indexCount, 1, 0, 0, 0);
    } else {
      vkCmdDraw(cmd, g.vertexCount / 3 * 3, 1, 0, 0);
    }
  }
};

MeshRenderer::MeshRenderer(const GpuDevice& device, const MeshRendererOptions& options)
    : impl_(std::make_unique<Impl>(device, options)) {}
MeshRenderer::~MeshRenderer() = default;

void MeshRenderer::prepare(std::span<const DrawItem> items) {
  impl_->prepare(items);
  // Every variant the morph may switch to as weights change, and the plain-vertices pipelines (a
  // morph whose weights go idle draws its base with them; a split draw its still triangles):
  // creating one mid-animation would stall that frame.
  for (const DrawItem& item : items) {
    const MeshMorph& morph = Impl::morphOf(item);
    const bool uvs = morph.geometry().uvs != VK_NULL_HANDLE;
    std::vector<VertexInputs> variants = morph.vertexInputVariants();
    variants.push_back({VertexInputs::Kind::Vertices});
    for (const VertexInputs& in : variants) {
      impl_->pipeline(render::pipelineKeyOf(in, item, uvs, false, impl_->limits), in);
      if (impl_->options.wireframe) impl_->pipeline(render::pipelineKeyOf(in, item, uvs, true, impl_->limits), in);
    }
  }
}

std::size_t MeshRenderer::pipelineCount() const { return impl_->pipelines.size(); }

void MeshRenderer::recordMorphs(VkCommandBuffer cmd, std::span<const DrawItem> items) {
  // One record per pass group (a batch of sparse morphs records all of them); each ends in a
  // barrier to the vertex stages. Groups are few, so a linear search is enough.
  std::vector<const void*> recorded;
  for (const DrawItem& item : items) {
    const MeshMorph& morph = Impl::morphOf(item);
    const void* group = morph.passGroup();
    if (std::find(recorded.begin(), recorded.end(), group) != recorded.end()) continue;
    recorded.push_back(group);
    morph.record(cmd);
  }
}

void MeshRenderer::record(VkCommandBuffer cmd, std::span<const DrawItem> items, const DrawView& view,
                          std::uint32_t frame) {
  if (frame >= impl_->frames.size()) {
    throw Error("render: frame index " + std::to_string(frame) + " with " + std::to_string(impl_->frames.size()) +
                " frames in flight");
  }
  impl_->prepare(items);  // lookups only, once prepare() made the pipelines and textures
  impl_->writeSets(frame);
  vkCmdSetViewport(cmd, 0, 1, &view.viewport);
  vkCmdSetScissor(cmd, 0, 1, &view.scissor);
  for (const bool wire : {false, true}) {
    if (wire && !impl_->options.wireframe) break;
    for (std::size_t i = 0; i < items.size(); ++i) impl_->drawItem(cmd, items[i], impl_->draws[i], view.camera, wire);
  }
}

const MeshRendererOptions& MeshRenderer::options() const { return impl_->options; }

}  // namespace sparsemorph
