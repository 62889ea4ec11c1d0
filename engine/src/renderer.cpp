#include "sparsemorph/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <tuple>

#include <glm/gtc/matrix_access.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/packing.hpp>

#include "gpu_buffer.h"
#include "morph_interface.h"
#include "render_interface.h"
#include "sparsemorph/error.h"
#include "vk_check.h"
#include "vk_objects.h"

#include "dense_attribute_variants.h"
#include "dense_interface.h"
#include "mesh.frag.spv.h"
#include "mesh_finalized.vert.spv.h"
#include "mesh_fused.vert.spv.h"

namespace sparsemorph {

static_assert(sizeof(gpu::RenderPush) == 128 && offsetof(gpu::RenderPush, viewNormalRow0) == 64 &&
              offsetof(gpu::RenderPush, baseColor) == 112);

void Bounds::add(const glm::vec3& p) {
  min = glm::min(min, p);
  max = glm::max(max, p);
}
void Bounds::add(const Bounds& b) {
  if (b.empty()) return;
  add(b.min);
  add(b.max);
}
Bounds Bounds::transformed(const glm::mat4& m) const {
  Bounds out;
  if (empty()) return out;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 corner((i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z);
    out.add(glm::vec3(m * glm::vec4(corner, 1.0f)));
  }
  return out;
}

Bounds conservativeBounds(const MorphMesh& mesh, std::span<const float> weights) {
  Bounds base;
  for (const glm::vec3& p : mesh.positions) base.add(p);
  glm::vec3 grow(0.0f);
  glm::vec3 shrink(0.0f);
  for (std::size_t t = 0; t < mesh.targets.size() && t < weights.size(); ++t) {
    const float w = weights[t];
    if (!std::isfinite(w) || w == 0.0f || mesh.targets[t].deltas.empty()) continue;
    glm::vec3 lo(0.0f), hi(0.0f);
    for (const SparseDelta& d : mesh.targets[t].deltas) {
      lo = glm::min(lo, d.position);
      hi = glm::max(hi, d.position);
    }
    grow += glm::max(lo * w, hi * w);
    shrink += glm::min(lo * w, hi * w);
  }
  if (!base.empty()) {
    base.min += shrink;
    base.max += grow;
  }
  return base;
}

CameraMatrices frameCamera(const Camera& camera, const Bounds& framing, float aspect) {
  const glm::vec3 center = framing.empty() ? glm::vec3(0.0f) : 0.5f * (framing.min + framing.max);
  const float radius = framing.empty() ? 1.0f : std::max(0.5f * glm::length(framing.max - framing.min), 1e-6f);
  const float fov = glm::radians(std::clamp(camera.fovDegrees, 1.0f, 170.0f));
  // The bounding sphere fits the narrower of the two fields of view.
  const float halfFov = std::min(fov * 0.5f, std::atan(std::tan(fov * 0.5f) * aspect));
  const float distance = camera.distance > 0.0f ? camera.distance : radius / std::sin(halfFov) * 1.02f;
  const float yaw = glm::radians(camera.yawDegrees);
  const float pitch = glm::radians(camera.pitchDegrees);
  const glm::vec3 dir(std::sin(yaw) * std::cos(pitch), std::sin(pitch), std::cos(yaw) * std::cos(pitch));
  CameraMatrices m;
  m.view = glm::lookAtRH(center + dir * distance, center, glm::vec3(0.0f, 1.0f, 0.0f));
  const float nearPlane = std::max(distance - radius * 1.5f, distance * 1e-3f);
  const float farPlane = distance + radius * 1.5f;
  m.projection = glm::perspectiveRH_ZO(fov, aspect, nearPlane, farPlane);
  m.projection[1][1] *= -1.0f;  // Vulkan's y points down
  return m;
}

namespace {

constexpr VkFormat kColorFormat = VK_FORMAT_R16G16B16A16_SFLOAT;  // linear, enough for EXR
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

struct GpuImage {
  vk::Image image;
  vk::DeviceMemory memory;
  vk::ImageView view;
};

GpuImage createImage(const GpuDevice& device, VkFormat format, VkImageUsageFlags usage, VkSampleCountFlagBits samples,
                     std::uint32_t width, std::uint32_t height, VkImageAspectFlags aspect, const char* label) {
  VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.imageType = VK_IMAGE_TYPE_2D;
  info.format = format;
  info.extent = {width, height, 1};
  info.mipLevels = 1;
  info.arrayLayers = 1;
  info.samples = samples;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = usage;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImage raw = VK_NULL_HANDLE;
  VK_CHECK(vkCreateImage(device.device, &info, nullptr, &raw));
  GpuImage out;
  out.image = vk::Image(device.device, raw);
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device.device, raw, &req);
  VkPhysicalDeviceMemoryProperties props;
  vkGetPhysicalDeviceMemoryProperties(device.physicalDevice, &props);
  std::uint32_t type = UINT32_MAX;
  for (std::uint32_t i = 0; i < props.memoryTypeCount && type == UINT32_MAX; ++i) {
    if ((req.memoryTypeBits & (1u << i)) && (props.memoryTypes[i].propertyFlags & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT))
      type = i;
  }
  for (std::uint32_t i = 0; i < props.memoryTypeCount && type == UINT32_MAX; ++i) {
    if (req.memoryTypeBits & (1u << i)) type = i;
  }
  VkMemoryAllocateInfo alloc{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  alloc.allocationSize = req.size;
  alloc.memoryTypeIndex = type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  const VkResult result = vkAllocateMemory(device.device, &alloc, nullptr, &memory);
  if (result != VK_SUCCESS) {
    throw Error(std::string("cannot allocate ") + vk::formatBytes(req.size) + " for the " + label + " (" +
                std::to_string(width) + "x" + std::to_string(height) + "): " + vk::resultName(result));
  }
  out.memory = vk::DeviceMemory(device.device, memory);
  VK_CHECK(vkBindImageMemory(device.device, raw, memory, 0));
  VkImageViewCreateInfo viewInfo{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  viewInfo.image = raw;
  viewInfo.viewType = VK_IMAGE_VIEW_TYPE_2D;
  viewInfo.format = format;
  viewInfo.subresourceRange = {aspect, 0, 1, 0, 1};
  VkImageView view = VK_NULL_HANDLE;
  VK_CHECK(vkCreateImageView(device.device, &viewInfo, nullptr, &view));
  out.view = vk::ImageView(device.device, view);
  return out;
}

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags srcStage, VkAccessFlags srcAccess, VkPipelineStageFlags dstStage,
                  VkAccessFlags dstAccess) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = srcAccess;
  b.dstAccessMask = dstAccess;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {aspect, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

}  // namespace

struct GpuTexture {
  GpuImage image;
};

struct OffscreenRenderer::Impl {
  GpuDevice device;
  RenderSettings settings;
  VkSampleCountFlagBits samples = VK_SAMPLE_COUNT_1_BIT;
  GpuImage color;  // resolved (or only) colour image
  GpuImage msaa;   // multisampled colour, when samples > 1
  GpuImage depth;
  vk::GpuBuffer readbackBuffer;
  vk::DescriptorSetLayout setLayout;
  vk::PipelineLayout layout;
  vk::ShaderModule fusedVertexShader;
  vk::ShaderModule finalizedVertexShader;
  vk::ShaderModule fragmentShader;
  // (vertex variant, accumulator stride or attribute slots, wire, has uvs); variants below
  std::map<std::tuple<int, std::uint32_t, bool, bool>, vk::Pipeline> pipelines;
  std::vector<vk::ShaderModule> denseAttributeShaders;  // index: bound slots - 1
  vk::GpuBuffer placeholderState;                       // binding 0 for items without a sparse instance
  VkDeviceSize uniformAlignment = 256;
  vk::DeviceObject<VkSampler, vkDestroySampler> sampler;
  vk::GpuBuffer zeroUv;                              // bound with stride 0 for meshes without uvs
  std::map<const TextureImage*, GpuImage> textures;  // uploaded once per TextureImage
  GpuImage white;                                    // for items without a texture
  vk::CommandRunner commands;
  vk::QueryPool timestamps;        // 3 per frame: start, morphed, drawn
  double timestampPeriodNs = 0.0;  // 0: no timestamps on this queue
  // Per-frame resources, kept and grown: the slot-weight uniforms and the descriptor sets.
  vk::GpuBuffer slotWeights;
  vk::DescriptorPool pool;
  std::uint32_t poolSets = 0;

  Impl(const GpuDevice& d, const RenderSettings& s) : device(d), settings(s) {
    if (s.width == 0 || s.height == 0 || s.width > 16384 || s.height > 16384) {
      throw Error("render size " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                  " is out of range (1 to 16384 each way)");
    }
    VkPhysicalDeviceProperties props;
    vkGetPhysicalDeviceProperties(d.physicalDevice, &props);
    VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v13};
    if (props.apiVersion >= VK_API_VERSION_1_3) vkGetPhysicalDeviceFeatures2(d.physicalDevice, &features);
    if (!v13.dynamicRendering) {
      throw Error(std::string("device '") + props.deviceName +
                  "' lacks Vulkan 1.3 dynamicRendering, which the renderer needs");
    }
    const VkSampleCountFlags supported =
        props.limits.framebufferColorSampleCounts & props.limits.framebufferDepthSampleCounts;
    if (s.samples != 1 && s.samples != 2 && s.samples != 4 && s.samples != 8) {
      throw Error("MSAA sample count " + std::to_string(s.samples) + " is not 1, 2, 4 or 8");
    }
    samples = static_cast<VkSampleCountFlagBits>(s.samples);
    VkPhysicalDeviceFeatures core;
    vkGetPhysicalDeviceFeatures(d.physicalDevice, &core);
    if (s.wireframe && !core.fillModeNonSolid) {
      throw Error(std::string("device '") + props.deviceName +
                  "' lacks fillModeNonSolid, which the wireframe overlay needs");
    }
    if (!(supported & samples)) {
      throw Error(std::string("device '") + props.deviceName + "' does not support " + std::to_string(s.samples) +
                  "x MSAA");
    }
    color = createImage(d, kColorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                        VK_SAMPLE_COUNT_1_BIT, s.width, s.height, VK_IMAGE_ASPECT_COLOR_BIT, "colour target");
    if (s.samples > 1) {
      msaa = createImage(d, kColorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSIENT_ATTACHMENT_BIT,
                         samples, s.width, s.height, VK_IMAGE_ASPECT_COLOR_BIT, "multisampled colour target");
    }
    depth = createImage(d, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, samples, s.width, s.height,
                        VK_IMAGE_ASPECT_DEPTH_BIT, "depth target");
    readbackBuffer = vk::GpuBuffer(d, std::uint64_t(s.width) * s.height * 8, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                   vk::MemoryUse::HostVisible, "the image read-back buffer");

    const VkDescriptorSetLayoutBinding bindings[3] = {
        {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr},  // MorphState
        {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
        {2, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr}};  // dense slot weights
    uniformAlignment =
        std::max<VkDeviceSize>(props.limits.minUniformBufferOffsetAlignment, sizeof(gpu::DenseSlotWeights));
    placeholderState = vk::GpuBuffer(d, 64, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, vk::MemoryUse::DeviceLocal,
                                     "the placeholder morph state");
    setLayout = vk::createDescriptorSetLayout(d.device, bindings);
    const VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                   sizeof(gpu::RenderPush)};
    layout = vk::createPipelineLayout(d.device, setLayout.get(), push);
    VkSamplerCreateInfo samplerInfo{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    samplerInfo.magFilter = VK_FILTER_LINEAR;
    samplerInfo.minFilter = VK_FILTER_LINEAR;
    samplerInfo.addressModeU = VK_SAMPLER_ADDRESS_MODE_REPEAT;  // glTF's default wrap
    samplerInfo.addressModeV = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    samplerInfo.addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    samplerInfo.maxLod = 0.0f;
    VkSampler rawSampler = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSampler(d.device, &samplerInfo, nullptr, &rawSampler));
    sampler = vk::DeviceObject<VkSampler, vkDestroySampler>(d.device, rawSampler);
    zeroUv = vk::GpuBuffer(d, 16, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                           vk::MemoryUse::DeviceLocal, "the zero-uv buffer");
    const std::vector<std::byte> zeros(16, std::byte{0});
    zeroUv.upload(zeros);
    TextureImage whitePixel;
    whitePixel.width = whitePixel.height = 1;
    whitePixel.rgba = {255, 255, 255, 255};
    white = uploadTexture(whitePixel);
    fusedVertexShader = vk::createShaderModule(d.device, k_mesh_fused_vert_spv);
    for (std::span<const std::uint32_t> code : kDenseAttributeVertexShaders) {
      denseAttributeShaders.push_back(vk::createShaderModule(d.device, code));
    }
    commands = vk::CommandRunner(d);
    std::uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d.physicalDevice, &families, nullptr);
    std::vector<VkQueueFamilyProperties> familyProps(families);
    vkGetPhysicalDeviceQueueFamilyProperties(d.physicalDevice, &families, familyProps.data());
    if (d.queueFamilyIndex < families && familyProps[d.queueFamilyIndex].timestampValidBits > 0) {
      timestampPeriodNs = props.limits.timestampPeriod;
      VkQueryPoolCreateInfo queryInfo{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
      queryInfo.queryType = VK_QUERY_TYPE_TIMESTAMP;
      queryInfo.queryCount = 3;
      VkQueryPool rawQueries = VK_NULL_HANDLE;
      VK_CHECK(vkCreateQueryPool(d.device, &queryInfo, nullptr, &rawQueries));
      timestamps = vk::QueryPool(d.device, rawQueries);
    }
    finalizedVertexShader = vk::createShaderModule(d.device, k_mesh_finalized_vert_spv);
    fragmentShader = vk::createShaderModule(d.device, k_mesh_frag_spv);
  }

  GpuImage uploadTexture(const TextureImage& texture) {
    if (!texture.error.empty()) throw Error(texture.error);
    if (texture.width == 0 || texture.height == 0 ||
        texture.rgba.size() != std::size_t(texture.width) * texture.height * 4) {
      throw Error(texture.source + ": texture has no pixels");
    }
    GpuImage image = createImage(device, VK_FORMAT_R8G8B8A8_SRGB,
                                 VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, VK_SAMPLE_COUNT_1_BIT,
                                 texture.width, texture.height, VK_IMAGE_ASPECT_COLOR_BIT, "base-colour texture");
    vk::GpuBuffer staging(device, texture.rgba.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, vk::MemoryUse::HostVisible,
                          "a texture staging buffer");
    staging.upload(std::as_bytes(std::span<const std::uint8_t>(texture.rgba)));
    vk::submitOneShot(device, [&](VkCommandBuffer cmd) {
      imageBarrier(cmd, image.image.get(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0,
                   VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
      VkBufferImageCopy region{};
      region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.imageExtent = {texture.width, texture.height, 1};
      vkCmdCopyBufferToImage(cmd, staging.get(), image.image.get(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
      imageBarrier(cmd, image.image.get(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                   VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
                   VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    });
    return image;
  }

  VkImageView textureView(const TextureImage* texture) {
    if (!texture) return white.view.get();
    auto it = textures.find(texture);
    if (it == textures.end()) it = textures.emplace(texture, uploadTexture(*texture)).first;
    return it->second.view.get();
  }

  // Vertex variants: 0 finalized / dense-compute output, 1 fused (parameter: accumulator stride),
  // 2 dense-attribute (parameter: bound slots).
  enum Variant { kFinalized = 0, kFused = 1, kDenseAttribute = 2 };

  VkPipeline pipeline(int variant, std::uint32_t parameter, bool wire, bool uvs) {
    const bool fused = variant == kFused;
    const auto key = std::make_tuple(variant, variant == kFinalized ? 0u : parameter, wire, uvs);
    const std::uint32_t accumulatorStride = parameter;
    if (auto it = pipelines.find(key); it != pipelines.end()) return it->second.get();
    const std::int32_t shading = wire                                   ? SM_SHADING_WIRE
                                 : settings.shading == Shading::Normals ? SM_SHADING_NORMALS
                                                                        : SM_SHADING_LIT;
    const VkSpecializationMapEntry fragmentEntry{SM_RENDER_SPEC_SHADING, 0, sizeof(std::int32_t)};
    const VkSpecializationInfo fragmentSpec{1, &fragmentEntry, sizeof shading, &shading};
    VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                                 {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = variant == kFused            ? fusedVertexShader.get()
                       : variant == kDenseAttribute ? denseAttributeShaders.at(parameter - 1).get()
                                                    : finalizedVertexShader.get();
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = fragmentShader.get();
    stages[1].pName = "main";
    stages[1].pSpecializationInfo = &fragmentSpec;

    // Binding 0: MorphVertex (base or finalized). Binding 1 (fused): the accumulator words.
    std::vector<VkVertexInputBindingDescription> bindings = {{0, sizeof(MorphVertex), VK_VERTEX_INPUT_RATE_VERTEX}};
    std::vector<VkVertexInputAttributeDescription> attributes = {
        {SM_RENDER_LOCATION_POSITION, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(MorphVertex, position)},
        {SM_RENDER_LOCATION_NORMAL, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(MorphVertex, normal)}};
    if (fused) {
      bindings.push_back({1, accumulatorStride * 8u, VK_VERTEX_INPUT_RATE_VERTEX});
      attributes.push_back({SM_RENDER_LOCATION_ACCUM, 1, VK_FORMAT_R32G32B32A32_UINT, 0});
    }
    // Binding 2: uvs, or one zero uv for every vertex (stride 0).
    bindings.push_back({2, uvs ? std::uint32_t(sizeof(glm::vec2)) : 0u, VK_VERTEX_INPUT_RATE_VERTEX});
    attributes.push_back({SM_RENDER_LOCATION_UV, 2, VK_FORMAT_R32G32_SFLOAT, 0});
    if (variant == kDenseAttribute) {
      // Bindings 3.. : one per bound slot, the target's dense records (dense_interface.h): delta
      // position and delta normal as two snorm16 vec4s. Only `parameter` slots are declared.
      for (std::uint32_t i = 0; i < parameter; ++i) {
        bindings.push_back({3 + i, SM_DENSE_RECORD_BYTES, VK_VERTEX_INPUT_RATE_VERTEX});
        attributes.push_back({SM_DENSE_ATTRIBUTE_FIRST_LOCATION + 2 * i, 3 + i, VK_FORMAT_R16G16B16A16_SNORM, 0});
        attributes.push_back({SM_DENSE_ATTRIBUTE_FIRST_LOCATION + 2 * i + 1, 3 + i, VK_FORMAT_R16G16B16A16_SNORM, 8});
      }
    }
    VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vertexInput.vertexBindingDescriptionCount = static_cast<std::uint32_t>(bindings.size());
    vertexInput.pVertexBindingDescriptions = bindings.data();
    vertexInput.vertexAttributeDescriptionCount = static_cast<std::uint32_t>(attributes.size());
    vertexInput.pVertexAttributeDescriptions = attributes.data();
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = wire ? VK_POLYGON_MODE_LINE : VK_POLYGON_MODE_FILL;
    // Lines pulled towards the camera so that they win the depth test against their own faces.
    raster.depthBiasEnable = wire ? VK_TRUE : VK_FALSE;
    raster.depthBiasConstantFactor = -2.0f;
    raster.depthBiasSlopeFactor = -1.0f;
    raster.cullMode = VK_CULL_MODE_NONE;  // open meshes and either winding show both sides
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.lineWidth = 1.0f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = samples;
    VkPipelineDepthStencilStateCreateInfo depthState{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depthState.depthTestEnable = VK_TRUE;
    depthState.depthWriteEnable = VK_TRUE;
    depthState.depthCompareOp = VK_COMPARE_OP_LESS;
    VkPipelineColorBlendAttachmentState blendAttachment{};
    blendAttachment.colorWriteMask =
        VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = 1;
    blend.pAttachments = &blendAttachment;
    const VkDynamicState dynamicStates[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = 2;
    dynamic.pDynamicStates = dynamicStates;
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachmentFormats = &kColorFormat;
    rendering.depthAttachmentFormat = kDepthFormat;
    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rendering};
    info.stageCount = 2;
    info.pStages = stages;
    info.pVertexInputState = &vertexInput;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depthState;
    info.pColorBlendState = &blend;
    info.pDynamicState = &dynamic;
    info.layout = layout.get();
    VkPipeline raw = VK_NULL_HANDLE;
    VK_CHECK(vkCreateGraphicsPipelines(device.device, VK_NULL_HANDLE, 1, &info, nullptr, &raw));
    return pipelines.emplace(key, vk::Pipeline(device.device, raw)).first->second.get();
  }

  std::pair<int, std::uint32_t> variantOf(const DrawItem& item) const {
    switch (item.method) {
      case MorphMethod::Sparse:
        return settings.fused ? std::make_pair(int(kFused), item.instance->accumulatorStride())
                              : std::make_pair(int(kFinalized), 0u);
      case MorphMethod::DenseAttribute: {
        const auto slots = static_cast<std::uint32_t>(item.dense->attributeSlots().size());
        if (slots > 0) return {kDenseAttribute, slots};  // no slots: the base as it is
        return {kFinalized, 0u};
      }
      case MorphMethod::None:
      case MorphMethod::DenseCompute:
      case MorphMethod::Cpu:
        return {kFinalized, 0u};
    }
    return {kFinalized, 0u};
  }

  // The vertex buffer at binding 0: the base (fused and dense-attribute add to it, none draws it
  // as it is) or a method's morphed vertices.
  static VkBuffer vertexBufferOf(const DrawItem& item, int variant) {
    if (variant != kFinalized) return item.evaluator->baseVertexBuffer();
    switch (item.method) {
      case MorphMethod::Sparse:
        return item.instance->outputVertexBuffer();
      case MorphMethod::DenseCompute:
        return item.dense->outputVertexBuffer();
      case MorphMethod::Cpu:
        return item.cpu->outputVertexBuffer();
      case MorphMethod::None:
      case MorphMethod::DenseAttribute:
        return item.evaluator->baseVertexBuffer();
    }
    return item.evaluator->baseVertexBuffer();
  }

  void drawItem(VkCommandBuffer cmd, const DrawItem& item, VkDescriptorSet set, const CameraMatrices& camera,
                bool wire) {
    const VkBuffer uv = item.evaluator->uvBuffer();
    const auto [variant, parameter] = variantOf(item);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline(variant, parameter, wire, uv != VK_NULL_HANDLE));
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout.get(), 0, 1, &set, 0, nullptr);
    gpu::RenderPush push;
    push.clipFromModel = camera.projection * camera.view * item.model;
    const glm::mat3 normalMatrix = glm::inverseTranspose(glm::mat3(camera.view * item.model));
    push.viewNormalRow0 = glm::vec4(glm::row(normalMatrix, 0), 0.0f);
    push.viewNormalRow1 = glm::vec4(glm::row(normalMatrix, 1), 0.0f);
    push.viewNormalRow2 = glm::vec4(glm::row(normalMatrix, 2), 0.0f);
    push.baseColor = item.baseColor;
    vkCmdPushConstants(cmd, layout.get(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push,
                       &push);
    const VkBuffer vertex = vertexBufferOf(item, variant);
    const VkDeviceSize zeroOffset = 0;
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertex, &zeroOffset);
    if (variant == kFused) {
      const VkBuffer accumulator = item.instance->accumulatorBuffer();
      vkCmdBindVertexBuffers(cmd, 1, 1, &accumulator, &zeroOffset);
    }
    if (variant == kDenseAttribute) {
      VkBuffer slotBuffers[SM_DENSE_ATTRIBUTE_SLOTS];
      VkDeviceSize slotOffsets[SM_DENSE_ATTRIBUTE_SLOTS];
      const auto slots = item.dense->attributeSlots();
      for (std::uint32_t i = 0; i < parameter; ++i) {
        slotBuffers[i] = slots[i].buffer;
        slotOffsets[i] = slots[i].offset;
      }
      vkCmdBindVertexBuffers(cmd, 3, parameter, slotBuffers, slotOffsets);
    }
    const VkBuffer uvBuffer = uv != VK_NULL_HANDLE ? uv : zeroUv.get();
    const VkDeviceSize zero = 0;
    vkCmdBindVertexBuffers(cmd, 2, 1, &uvBuffer, &zero);
    if (item.evaluator->indexCount() > 0) {
      vkCmdBindIndexBuffer(cmd, item.evaluator->indexBuffer(), 0, VK_INDEX_TYPE_UINT32);
      vkCmdDrawIndexed(cmd, item.evaluator->indexCount(), 1, 0, 0, 0);
    } else {
      vkCmdDraw(cmd, item.evaluator->vertexCount() / 3 * 3, 1, 0, 0);
    }
  }

  // Records, submits and waits for one frame; with `readback` the colour image ends in `readback`.
  FrameTimings frame(std::span<const DrawItem> items, const Bounds& framing, bool readback) {
    const auto wallStart = std::chrono::steady_clock::now();
    const float aspect = static_cast<float>(settings.width) / static_cast<float>(settings.height);
    const CameraMatrices camera = frameCamera(settings.camera, framing, aspect);
    for (const DrawItem& item : items) {
      if (!item.evaluator) throw Error("render: a draw item has no evaluator");
      if (item.method == MorphMethod::Sparse && !item.instance)
        throw Error("render: a sparse draw item has no instance");
      if ((item.method == MorphMethod::DenseCompute || item.method == MorphMethod::DenseAttribute) && !item.dense) {
        throw Error(std::string("render: a ") + methodName(item.method) + " draw item has no dense targets");
      }
      if (item.method == MorphMethod::Cpu && !item.cpu) throw Error("render: a cpu draw item has no CPU targets");
      const bool uvs = item.evaluator->uvBuffer() != VK_NULL_HANDLE;
      const auto [variant, parameter] = variantOf(item);
      pipeline(variant, parameter, false, uvs);  // created before recording
      if (settings.wireframe) pipeline(variant, parameter, true, uvs);
    }
    // Per-item dense-attribute slot weights (a zero block for the other methods). The buffer and
    // the descriptor pool are kept between frames and grown when there are more items.
    const auto setCount = static_cast<std::uint32_t>(std::max<std::size_t>(items.size(), 1));
    if (slotWeights.size() < uniformAlignment * setCount) {
      slotWeights = vk::GpuBuffer(device, uniformAlignment * setCount, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                                  vk::MemoryUse::HostVisible, "the slot-weight buffer");
    }
    std::memset(slotWeights.mapped(), 0, slotWeights.size());
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (items[i].method != MorphMethod::DenseAttribute) continue;
      gpu::DenseSlotWeights w{};
      const auto slots = items[i].dense->attributeSlots();
      for (std::size_t k = 0; k < slots.size(); ++k) {
        w.weight[2 * k] = slots[k].positionScale;
        w.weight[2 * k + 1] = slots[k].normalScale;
      }
      std::memcpy(static_cast<char*>(slotWeights.mapped()) + i * uniformAlignment, &w, sizeof w);
    }
    // One descriptor set per item: the instance's MorphState (units for decoding).
    if (poolSets < setCount) {
      const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, setCount},
                                             {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 2 * setCount}};
      VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
      poolInfo.maxSets = setCount;
      poolInfo.poolSizeCount = 2;
      poolInfo.pPoolSizes = sizes;
      VkDescriptorPool created = VK_NULL_HANDLE;
      VK_CHECK(vkCreateDescriptorPool(device.device, &poolInfo, nullptr, &created));
      pool = vk::DescriptorPool(device.device, created);
      poolSets = setCount;
    }
    VK_CHECK(vkResetDescriptorPool(device.device, pool.get(), 0));
    const VkDescriptorPool rawPool = pool.get();
    std::vector<VkDescriptorSet> sets(items.size());
    for (std::size_t i = 0; i < items.size(); ++i) {
      VkDescriptorSetLayout l = setLayout.get();
      VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
      alloc.descriptorPool = rawPool;
      alloc.descriptorSetCount = 1;
      alloc.pSetLayouts = &l;
      VK_CHECK(vkAllocateDescriptorSets(device.device, &alloc, &sets[i]));
      const VkDescriptorBufferInfo bufferInfo{
          items[i].instance ? items[i].instance->stateBuffer() : placeholderState.get(), 0, VK_WHOLE_SIZE};
      const VkDescriptorBufferInfo uniformInfo{slotWeights.get(), i * uniformAlignment, sizeof(gpu::DenseSlotWeights)};
      const VkDescriptorImageInfo imageInfo{sampler.get(), textureView(items[i].baseColorTexture),
                                            VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
      VkWriteDescriptorSet writes[3] = {{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET},
                                        {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET},
                                        {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET}};
      writes[0].dstSet = sets[i];
      writes[0].descriptorCount = 1;
      writes[0].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
      writes[0].pBufferInfo = &bufferInfo;
      writes[1].dstSet = sets[i];
      writes[1].dstBinding = 1;
      writes[1].descriptorCount = 1;
      writes[1].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
      writes[1].pImageInfo = &imageInfo;
      writes[2].dstSet = sets[i];
      writes[2].dstBinding = 2;
      writes[2].descriptorCount = 1;
      writes[2].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
      writes[2].pBufferInfo = &uniformInfo;
      vkUpdateDescriptorSets(device.device, 3, writes, 0, nullptr);
    }

    const bool timed = timestamps.get() != VK_NULL_HANDLE;
    commands.run([&](VkCommandBuffer cmd) {
      if (timed) {
        vkCmdResetQueryPool(cmd, timestamps.get(), 0, 3);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, timestamps.get(), 0);
      }
      RecordOptions morph;
      morph.finalize = !settings.fused;
      morph.dstStageMask = VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT;
      morph.dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_SHADER_READ_BIT;
      for (const DrawItem& item : items) {  // each ends in a compute -> vertex barrier
        if (item.method == MorphMethod::Sparse) item.instance->record(cmd, morph);
        if (item.method == MorphMethod::DenseCompute) item.dense->recordCompute(cmd);
      }
      if (timed) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, timestamps.get(), 1);

      const VkImage target = settings.samples > 1 ? msaa.image.get() : color.image.get();
      imageBarrier(cmd, target, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                   VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                   VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
      if (settings.samples > 1) {
        imageBarrier(cmd, color.image.get(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                     VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                     VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
      }
      imageBarrier(cmd, depth.image.get(), VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                   VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                   VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                   VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                   VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);

      VkRenderingAttachmentInfo colorAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
      colorAttachment.imageView = settings.samples > 1 ? msaa.view.get() : color.view.get();
      colorAttachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
      colorAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      colorAttachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
      std::memcpy(colorAttachment.clearValue.color.float32, &settings.background, sizeof(float) * 4);
      if (settings.samples > 1) {
        colorAttachment.resolveMode = VK_RESOLVE_MODE_AVERAGE_BIT;
        colorAttachment.resolveImageView = color.view.get();
        colorAttachment.resolveImageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
      }
      VkRenderingAttachmentInfo depthAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
      depthAttachment.imageView = depth.view.get();
      depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
      depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      depthAttachment.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
      depthAttachment.clearValue.depthStencil = {1.0f, 0};
      VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
      rendering.renderArea = {{0, 0}, {settings.width, settings.height}};
      rendering.layerCount = 1;
      rendering.colorAttachmentCount = 1;
      rendering.pColorAttachments = &colorAttachment;
      rendering.pDepthAttachment = &depthAttachment;
      vkCmdBeginRendering(cmd, &rendering);
      const VkViewport vp{0.0f, 0.0f, static_cast<float>(settings.width), static_cast<float>(settings.height),
                          0.0f, 1.0f};
      const VkRect2D scissor{{0, 0}, {settings.width, settings.height}};
      vkCmdSetViewport(cmd, 0, 1, &vp);
      vkCmdSetScissor(cmd, 0, 1, &scissor);
      for (const bool wire : {false, true}) {
        if (wire && !settings.wireframe) break;
        for (std::size_t i = 0; i < items.size(); ++i) drawItem(cmd, items[i], sets[i], camera, wire);
      }
      vkCmdEndRendering(cmd);
      if (timed) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, timestamps.get(), 2);
      if (!readback) return;

      imageBarrier(cmd, color.image.get(), VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                   VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                   VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
      VkBufferImageCopy region{};
      region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      region.imageExtent = {settings.width, settings.height, 1};
      vkCmdCopyImageToBuffer(cmd, color.image.get(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readbackBuffer.get(), 1,
                             &region);
      VkMemoryBarrier toHost{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_TRANSFER_WRITE_BIT,
                             VK_ACCESS_HOST_READ_BIT};
      vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &toHost, 0, nullptr,
                           0, nullptr);
    });
    FrameTimings timings;
    timings.wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wallStart).count();
    if (timed) {
      std::uint64_t ticks[3] = {};
      VK_CHECK(vkGetQueryPoolResults(device.device, timestamps.get(), 0, 3, sizeof ticks, ticks, sizeof(std::uint64_t),
                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
      const double toMs = timestampPeriodNs * 1e-6;
      timings.morphMs = static_cast<double>(ticks[1] - ticks[0]) * toMs;
      timings.drawMs = static_cast<double>(ticks[2] - ticks[1]) * toMs;
      timings.gpuTimestamps = true;
    }
    return timings;
  }

  Image render(std::span<const DrawItem> items, const Bounds& framing) {
    frame(items, framing, true);
    Image image;
    image.width = settings.width;
    image.height = settings.height;
    const std::size_t values = std::size_t(settings.width) * settings.height * 4;
    image.rgba.resize(values);
    std::vector<std::uint16_t> halves(values);
    std::memcpy(halves.data(), readbackBuffer.mapped(), values * sizeof(std::uint16_t));
    for (std::size_t i = 0; i < values; ++i) image.rgba[i] = glm::unpackHalf1x16(halves[i]);
    return image;
  }
};

OffscreenRenderer::OffscreenRenderer(const GpuDevice& device, const RenderSettings& settings)
    : impl_(std::make_unique<Impl>(device, settings)) {}
OffscreenRenderer::~OffscreenRenderer() = default;
Image OffscreenRenderer::render(std::span<const DrawItem> items, const Bounds& framing) {
  return impl_->render(items, framing);
}
FrameTimings OffscreenRenderer::drawFrame(std::span<const DrawItem> items, const Bounds& framing) {
  return impl_->frame(items, framing, false);
}
const RenderSettings& OffscreenRenderer::settings() const { return impl_->settings; }

}  // namespace sparsemorph
