#include "methods/sparse_vertex/sparse_vertex_mesh.h"

#include <algorithm>
#include <cstring>

#include "sparsemorph/error.h"
#include "sparsemorph/vulkan/device_info.h"
#include "vulkan/vk_check.h"

#include "sparse_vertex_pose.comp.spv.h"
#include "sparse_vertex_pose.comp.storage.plain.spv.h"
#include "sparse_vertex_pose.comp.storage.spv.h"

namespace sparsemorph::sparse_vertex {
namespace {

constexpr VkShaderStageFlags kStages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_COMPUTE_BIT;

// Texels as the shaders read them: the table's rows in 16-byte texels (a wide row's mask words
// too, sparse_vertex_gather.glsl), a record a texel (two with tangents). Past one texel view
// (maxTexelBufferElements: 65,536 on SwiftShader and in the spec's minimum) both are read from
// the same buffers bound as storage, which the storage range bounds then.
void planBindings(SparseVertexMesh& m, std::uint64_t tableBytes, std::uint64_t recordBytes) {
  const DeviceInfo info = describeDevice(m.base.device());
  const VkPhysicalDeviceLimits& limits = info.properties.limits;
  m.storageRecords = std::max(tableBytes, recordBytes) / 16 > limits.maxTexelBufferElements;
  if (!m.storageRecords) return;
  const std::string where = " on '" + std::string(info.properties.deviceName) + "'";
  // The pose pass then binds its own storage buffers (2, or 4 with tangents), the table and the records.
  if (limits.maxPerStageDescriptorStorageBuffers < m.poseBindings() + 2) {
    throw Error(m.name + ": the sparse-vertex table and records need " + std::to_string(std::max(tableBytes, recordBytes) / 16) +
                " texels, past the device's maxTexelBufferElements (" + std::to_string(limits.maxTexelBufferElements) +
                "), and two storage bindings then, beside the pose pass's " + std::to_string(m.poseBindings()) +
                "; the device allows " + std::to_string(limits.maxPerStageDescriptorStorageBuffers) + " a stage" + where);
  }
  if (std::max(tableBytes, recordBytes) > limits.maxStorageBufferRange) {
    throw Error(m.name + ": the sparse-vertex " + (tableBytes > recordBytes ? "table needs " : "records and dense rows need ") +
                std::to_string(std::max(tableBytes, recordBytes)) + " bytes in one binding; the device's maxStorageBufferRange is " +
                std::to_string(limits.maxStorageBufferRange) + where);
  }
}

void createPipelines(SparseVertexMesh& m) {
  const VkDevice device = m.base.device().device;
  VkDescriptorSetLayoutBinding bindings[SM_SV_BINDING_COUNT];
  for (std::uint32_t b = 0; b < SM_SV_BINDING_COUNT; ++b) {
    const VkDescriptorType type = b == SM_SV_BINDING_PARAMS                        ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER
                                  : (b == SM_SV_BINDING_RECORDS || b == SM_SV_BINDING_VERTICES) && m.storageRecords
                                      ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER
                                                                                   : VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    bindings[b] = {b, type, 1, kStages, nullptr};
  }
  m.setLayout = vk::createDescriptorSetLayout(device, bindings);
  VkDescriptorSetLayoutBinding pose[SM_SV_POSE_BINDING_COUNT];
  for (std::uint32_t b = 0; b < SM_SV_POSE_BINDING_COUNT; ++b) {
    pose[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  }
  m.poseLayout = vk::createDescriptorSetLayout(device, std::span(pose, m.poseBindings()));
  const VkDescriptorSetLayout sets[2] = {m.setLayout.get(), m.poseLayout.get()};
  VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  info.setLayoutCount = 2;
  info.pSetLayouts = sets;
  VkPipelineLayout raw = VK_NULL_HANDLE;
  VK_CHECK(vkCreatePipelineLayout(device, &info, nullptr, &raw));
  m.posePipelineLayout = vk::PipelineLayout(device, raw);
  for (int mapped = 0; mapped < 2; ++mapped) {
    // The dense loop runs to denseCount: one pipeline for every frame's list.
    const auto constants = specializationOf(m, {.mapped = mapped != 0, .dense = !m.dense.empty()});
    const std::int32_t values[2] = {constants[0].second, constants[1].second};
    const VkSpecializationMapEntry entries[2] = {{constants[0].first, 0, 4}, {constants[1].first, 4, 4}};
    const VkSpecializationInfo spec{2, entries, sizeof values, values};
    using Module = std::span<const std::uint32_t>;
    const Module module = !m.storageRecords                       ? Module(k_sparse_vertex_pose_comp_spv)
                          : m.poseBindings() < SM_SV_POSE_BINDING_COUNT ? Module(k_sparse_vertex_pose_comp_storage_plain_spv)
                                                                        : Module(k_sparse_vertex_pose_comp_storage_spv);
    m.pose[mapped] = vk::createComputePipeline(m.base.device(), m.posePipelineLayout.get(), module, &spec);
  }
}

// `moves`: per vertex, every target that moves it (dense rows' too).
void splitTriangles(SparseVertexMesh& m, const MorphMesh& mesh, const std::vector<std::uint32_t>& moves) {
  const std::uint32_t words = m.maskWords;
  m.split = splitStillTriangles(
      m.base.device(), mesh.indices,
      [&](std::uint32_t v) {
        for (std::uint32_t w = 0; w < words; ++w) {
          if (moves[std::size_t(v) * words + w] != 0) return true;
        }
        return false;
      },
      m.name + " sparse-vertex");
  if (words > 3) return;  // the frame's split takes up to three mask words; past them, the stored split
  m.groups = groupTriangles(mesh.indices, [&](std::uint32_t v) {
    TriangleGroups::Mask mask{};
    for (std::uint32_t w = 0; w < words; ++w) mask[w] = moves[std::size_t(v) * words + w];
    return mask;
  });
}

}  // namespace

std::vector<std::pair<std::uint32_t, std::int32_t>> specializationOf(const SparseVertexMesh& m, const Variant& v) {
  const int bits = (v.mapped ? SM_SV_VARIANT_MAPPED : 0) | (m.recordTexels > 1 ? SM_SV_VARIANT_TANGENTS : 0) |
                   (m.maskWords > 3 ? SM_SV_VARIANT_WIDE : 0) | (v.pairs && m.maskWords <= 3 ? SM_SV_VARIANT_PAIRS : 0) |
                   (v.dense ? SM_SV_VARIANT_DENSE : 0) | (v.noSparse ? SM_SV_VARIANT_NO_SPARSE : 0);
  return {{SM_SV_SPEC_VARIANT, bits}, {SM_SV_SPEC_DENSE_LENGTH, std::int32_t(v.dense ? v.denseLength : 0)}};
}

std::uint32_t denseLengthFor(std::uint32_t count) {
  for (const std::uint32_t n : kDenseLengths) {
    if (n >= count) return n;
  }
  return 0;
}

std::shared_ptr<SparseVertexMesh> buildSparseVertexMesh(const MethodSetup& s, double denseAbove) {
  auto m = std::make_shared<SparseVertexMesh>(s.gpu);
  const MorphMesh& mesh = s.mesh;
  m->name = s.gpu.name();
  m->vertexCount = mesh.vertexCount();
  m->targetCount = mesh.targetCount();
  m->maskWords = std::max<std::uint32_t>((m->targetCount + 31) / 32, 1);
  m->recordTexels = mesh.tangents.empty() ? 1 : 2;
  detail::SparseVertexData e = detail::encodeSparseVertex(mesh, denseAbove, SM_SV_MAX_DENSE);
  planBindings(*m, std::uint64_t(m->vertexCount) * detail::rowWords(m->maskWords) * 4,
               (e.sparseRecords + e.denseEntries) * m->recordTexels * 16);
  m->steps = std::move(e.steps);
  m->stored = std::move(e.stored);
  m->dense = std::move(e.dense);
  m->denseOf = std::move(e.denseOf);
  m->records = e.sparseRecords;
  m->denseEntries = e.denseEntries;
  const GpuDevice& device = s.gpu.device();
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  m->table = vk::GpuBuffer(device, std::max<std::size_t>(e.table.size(), 4) * 4,
                           usage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                           vk::MemoryUse::DeviceLocal,
                           m->name + " sparse-vertex table");
  if (!e.table.empty()) m->table.upload(std::as_bytes(std::span(e.table)));
  // The vertex stage reads each row's first texel as a vertex input: the vertex input stage
  // fetches it, where a fetch in the shader costs lavapipe about 50 ns a vertex.
  m->vertexData = m->table.get();
  if (const std::uint32_t row = detail::rowWords(m->maskWords); row > 4) {
    std::vector<std::uint32_t> firsts(std::max<std::size_t>(std::size_t(m->vertexCount) * 4, 4), 0u);
    for (std::size_t v = 0; v < m->vertexCount; ++v) std::memcpy(&firsts[4 * v], &e.table[v * row], 16);
    m->firsts = vk::GpuBuffer(device, firsts.size() * 4, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                              vk::MemoryUse::DeviceLocal, m->name + " sparse-vertex first texels");
    m->firsts.upload(std::as_bytes(std::span(firsts)));
    m->vertexData = m->firsts.get();
  }
  m->recordBuffer = vk::GpuBuffer(device, std::max<std::size_t>(e.records.size(), 4) * 4, usage | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                  vk::MemoryUse::DeviceLocal,
                                  m->name + " sparse-vertex records");
  m->recordBuffer.upload(std::as_bytes(std::span(e.records)));
  std::vector<glm::vec4> steps = m->steps;
  if (steps.empty()) steps.emplace_back(0.0f);
  m->stepBuffer = vk::GpuBuffer(device, steps.size() * sizeof(glm::vec4), usage, vk::MemoryUse::DeviceLocal,
                                m->name + " sparse-vertex steps");
  m->stepBuffer.upload(std::as_bytes(std::span(steps)));
  if (!m->storageRecords) {
    m->tableView = vk::createBufferView(device, m->table, VK_FORMAT_R32G32B32A32_UINT);
    m->recordView = vk::createBufferView(device, m->recordBuffer, VK_FORMAT_R32G32B32A32_UINT);
  }
  m->stepView = vk::createBufferView(device, m->stepBuffer, VK_FORMAT_R32G32B32A32_SFLOAT);
  splitTriangles(*m, mesh, e.moves);
  createPipelines(*m);
  return m;
}

}  // namespace sparsemorph::sparse_vertex
