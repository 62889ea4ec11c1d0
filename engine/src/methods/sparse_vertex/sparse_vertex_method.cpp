// The `sparse-vertex` method: the sparse deltas stored vertex-major, fetched in the vertex stage,
// only the active targets' (shaders/sparse_vertex_interface.h). No compute pass: a frame costs
// one texel fetch per mask word and one per active delta of each drawn vertex, where the compute
// path pays a fill, a compaction, an indirect accumulate and their barriers (on lavapipe, fence
// waits), and lavapipe vectorizes texel fetches where it runs storage-buffer loads lane by lane
// (shared/docs/LAVAPIPE.md). Finalized (setting path=finalized), its pose pass writes the posed
// vertices for engines that draw a mesh in several passes; read-backs use that pass too.
#include <algorithm>
#include <iterator>
#include <cstring>
#include <memory>

#include "methods/sparse_vertex/still_triangles.h"
#include "morph/delta_encoding.h"
#include "morph/weights_check.h"
#include "sparse_vertex_interface.h"
#include "sparsemorph/error.h"
#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/vulkan/device_info.h"
#include "util/text_format.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/vk_check.h"
#include "vulkan/vk_objects.h"

#include "mesh_sparse_vertex.vert.spv.h"
#include "sparse_vertex_pose.comp.spv.h"

namespace sparsemorph {
namespace {

constexpr std::string_view kPaths[] = {"fused", "finalized"};
constexpr MethodSetting kSettings[] = {
    {"path", "fused|finalized", "fused: the vertex stage sums the active deltas; finalized: a pose pass writes the vertices"}};

constexpr VkShaderStageFlags kStages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_COMPUTE_BIT;

// What every morph of one mesh shares: the vertex table and the records on the device, the
// targets' steps, the method's set layout and the pose pipeline.
struct SparseVertexMesh {
  GpuMesh base;
  std::string name;
  std::uint32_t vertexCount = 0;
  std::uint32_t targetCount = 0;
  std::uint32_t maskWords = 0;
  std::uint32_t recordTexels = 1;
  std::vector<glm::vec4> steps;        // per target: position, normal, tangent step
  std::vector<std::uint32_t> stored;   // per target: its records
  std::uint64_t records = 0;
  vk::GpuBuffer table;                 // R32G32B32A32_UINT: per vertex [offset, mask words], whole texels
  vk::GpuBuffer recordBuffer;          // R32G32B32A32_UINT records
  vk::GpuBuffer stepBuffer;            // R32G32B32A32_SFLOAT: `steps`, for mapped weights
  vk::GpuBuffer firsts;                // each row's first texel, where rows are longer than one
  VkBuffer vertexData = VK_NULL_HANDLE;  // the first texels as a vertex buffer (the table itself for one-texel rows)
  vk::BufferView tableView;
  vk::BufferView tableWordView;        // the same table as R32_UINT words
  vk::BufferView recordView;
  StillTriangles split;  // the triangles no record moves, drawn without the gather
  TriangleGroups groups;  // host weights: the triangles the frame's active targets leave still, per frame
  vk::BufferView stepView;
  vk::DescriptorSetLayout setLayout;   // the method's set: vertex stage and pose pass
  vk::DescriptorSetLayout poseLayout;  // the pose pass's own set
  vk::PipelineLayout posePipelineLayout;
  vk::Pipeline pose[2];  // the pose pass for host weights, and for mapped weights

  explicit SparseVertexMesh(GpuMesh gpu) : base(std::move(gpu)) {}
};

// A vertex's row in the table: its offset and mask words, rounded up to whole 16-byte texels.
std::uint32_t rowWords(std::uint32_t maskWords) { return (maskWords + 4) / 4 * 4; }

struct Encoded {
  std::vector<std::uint32_t> table;
  std::vector<std::uint32_t> records;
};

// Vertex-major: each vertex's records in target order, and its mask bits in the same order, so
// that a record's index is the vertex's offset plus the mask bits below its target.
Encoded encode(const MorphMesh& mesh, SparseVertexMesh& m) {
  const std::uint32_t stride = rowWords(m.maskWords);
  std::vector<detail::TargetQuantizers> q;
  q.reserve(mesh.targets.size());
  std::vector<std::uint32_t> count(mesh.vertexCount(), 0);
  for (const MorphTarget& t : mesh.targets) {
    const auto& tq = q.emplace_back(t, m.recordTexels > 1);
    for (const SparseDelta& d : t.deltas) count[d.vertex] += tq.isZero(d) ? 0 : 1;
  }
  Encoded e;
  e.table.assign(std::size_t(m.vertexCount) * stride, 0u);
  std::vector<std::uint32_t> cursor(m.vertexCount);
  std::uint64_t offset = 0;
  for (std::uint32_t v = 0; v < m.vertexCount; ++v) {
    e.table[std::size_t(v) * stride] = cursor[v] = static_cast<std::uint32_t>(offset);
    offset += count[v];
  }
  m.records = offset;
  // A record's six 16-bit values would fit three words, but three-word texels (R32G32B32_UINT)
  // measured no faster on lavapipe than four (the scan preset, AMD EPYC): 16-byte records.
  constexpr std::uint32_t w = 4;
  e.records.assign(std::max<std::uint64_t>(offset, 1) * w * m.recordTexels, 0u);
  for (std::uint32_t t = 0; t < mesh.targetCount(); ++t) {
    const detail::TargetQuantizers& tq = q[t];
    m.steps.emplace_back(tq.position.step, tq.normal.step, tq.tangent.step, 0.0f);
    m.stored.push_back(0u);
    for (const SparseDelta& d : mesh.targets[t].deltas) {
      if (tq.isZero(d)) continue;
      ++m.stored.back();
      e.table[std::size_t(d.vertex) * stride + 1 + t / 32] |= 1u << (t % 32);
      std::uint32_t* r = &e.records[std::size_t(cursor[d.vertex]++) * w * m.recordTexels];
      const auto half = [](std::uint32_t lo, std::uint32_t hi) { return (lo & 0xFFFFu) | (hi << 16); };
      r[0] = half(tq.position.quantize(d.position.x), tq.position.quantize(d.position.y));
      r[1] = half(tq.position.quantize(d.position.z), tq.normal.quantize(d.normal.x));
      r[2] = half(tq.normal.quantize(d.normal.y), tq.normal.quantize(d.normal.z));
      if (m.recordTexels > 1) {
        r[w] = half(tq.tangent.quantize(d.tangent.x), tq.tangent.quantize(d.tangent.y));
        r[w + 1] = tq.tangent.quantize(d.tangent.z) & 0xFFFFu;
      }
    }
  }
  return e;
}

void checkTexels(const SparseVertexMesh& m, std::uint64_t texels, const char* what) {
  const VkPhysicalDeviceProperties props = describeDevice(m.base.device()).properties;
  if (texels > props.limits.maxTexelBufferElements) {
    throw Error(m.name + ": the sparse-vertex " + what + " needs " + std::to_string(texels) +
                " texels; the device's maxTexelBufferElements is " + std::to_string(props.limits.maxTexelBufferElements) +
                " on '" + props.deviceName + "'");
  }
}

// The shader variant (the specialization constant SM_SV_SPEC_VARIANT) for this mesh and weights. `pairs`: a vertex takes its
// records two at a time (sparse_vertex_gather.glsl), for poses with more than about one active
// record a vertex.
int variantOf(const SparseVertexMesh& m, bool mapped, bool pairs = false) {
  return (mapped ? SM_SV_VARIANT_MAPPED : 0) | (m.recordTexels > 1 ? SM_SV_VARIANT_TANGENTS : 0) |
         (m.maskWords > 3 ? SM_SV_VARIANT_WIDE : 0) | (pairs && m.maskWords <= 3 ? SM_SV_VARIANT_PAIRS : 0);
}

// Above this many active records a vertex, on average, records two at a time cost less: measured
// on lavapipe (AMD EPYC) 10% less on the scan preset (3.2 a vertex), 15% more on the bundled
// head (0.1 a vertex), where every vertex pays one loop body at least (RESULTS.md).
constexpr double kPairsAboveRecordsPerVertex = 1.0;

// The still triangles are drawn apart (a second draw) only where they are at least this share of
// the mesh's: measured on lavapipe (AMD EPYC, wall clock, interleaved x3), the ARKit-sized face's
// frame split (33% still) cost 0.09-0.10 ms against one draw's 0.06-0.07; face-14's (64%) and the
// bundled head's (72%) saved 0.1-0.15 ms a frame.
constexpr double kSplitMinStillFraction = 0.5;

void createPipelines(SparseVertexMesh& m) {
  const VkDevice device = m.base.device().device;
  VkDescriptorSetLayoutBinding bindings[SM_SV_BINDING_COUNT];
  for (std::uint32_t b = 0; b < SM_SV_BINDING_COUNT; ++b) {
    const VkDescriptorType type =
        b == SM_SV_BINDING_PARAMS ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    bindings[b] = {b, type, 1, kStages, nullptr};
  }
  m.setLayout = vk::createDescriptorSetLayout(device, bindings);
  VkDescriptorSetLayoutBinding pose[SM_SV_POSE_BINDING_COUNT];
  for (std::uint32_t b = 0; b < SM_SV_POSE_BINDING_COUNT; ++b) {
    pose[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  }
  m.poseLayout = vk::createDescriptorSetLayout(device, pose);
  const VkDescriptorSetLayout sets[2] = {m.setLayout.get(), m.poseLayout.get()};
  VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  info.setLayoutCount = 2;
  info.pSetLayouts = sets;
  VkPipelineLayout raw = VK_NULL_HANDLE;
  VK_CHECK(vkCreatePipelineLayout(device, &info, nullptr, &raw));
  m.posePipelineLayout = vk::PipelineLayout(device, raw);
  for (int mapped = 0; mapped < 2; ++mapped) {
    const std::int32_t variant = variantOf(m, mapped != 0);
    const VkSpecializationMapEntry entry{SM_SV_SPEC_VARIANT, 0, sizeof variant};
    const VkSpecializationInfo spec{1, &entry, sizeof variant, &variant};
    m.pose[mapped] = vk::createComputePipeline(m.base.device(), m.posePipelineLayout.get(), k_sparse_vertex_pose_comp_spv, &spec);
  }
}

void splitTriangles(SparseVertexMesh& m, const MorphMesh& mesh, const std::vector<std::uint32_t>& table) {
  const std::uint32_t stride = rowWords(m.maskWords);
  m.split = splitStillTriangles(
      m.base.device(), mesh.indices,
      [&](std::uint32_t v) {
        for (std::uint32_t w = 0; w < m.maskWords; ++w) {
          if (table[std::size_t(v) * stride + 1 + w] != 0) return true;
        }
        return false;
      },
      m.name + " sparse-vertex");
  if (m.maskWords > 3) return;  // the frame's split takes up to three mask words; past them, the stored split
  m.groups = groupTriangles(mesh.indices, [&](std::uint32_t v) {
    TriangleGroups::Mask mask{};
    for (std::uint32_t w = 0; w < m.maskWords; ++w) mask[w] = table[std::size_t(v) * stride + 1 + w];
    return mask;
  });
}

std::shared_ptr<SparseVertexMesh> buildMesh(const MethodSetup& s) {
  auto m = std::make_shared<SparseVertexMesh>(s.gpu);
  const MorphMesh& mesh = s.mesh;
  m->name = s.gpu.name();
  m->vertexCount = mesh.vertexCount();
  m->targetCount = mesh.targetCount();
  m->maskWords = std::max<std::uint32_t>((m->targetCount + 31) / 32, 1);
  m->recordTexels = mesh.tangents.empty() ? 1 : 2;
  checkTexels(*m, std::uint64_t(m->vertexCount) * rowWords(m->maskWords), "vertex table");  // its word view
  checkTexels(*m, mesh.totalDeltaCount() * m->recordTexels, "records");
  const Encoded e = encode(mesh, *m);
  const GpuDevice& device = s.gpu.device();
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  m->table = vk::GpuBuffer(device, std::max<std::size_t>(e.table.size(), 4) * 4,
                           usage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, vk::MemoryUse::DeviceLocal,
                           m->name + " sparse-vertex table");
  if (!e.table.empty()) m->table.upload(std::as_bytes(std::span(e.table)));
  // The vertex stage reads each row's first texel as a vertex input: the vertex input stage
  // fetches it, where a fetch in the shader costs lavapipe about 50 ns a vertex.
  m->vertexData = m->table.get();
  if (const std::uint32_t row = rowWords(m->maskWords); row > 4) {
    std::vector<std::uint32_t> firsts(std::max<std::size_t>(std::size_t(m->vertexCount) * 4, 4), 0u);
    for (std::size_t v = 0; v < m->vertexCount; ++v) std::memcpy(&firsts[4 * v], &e.table[v * row], 16);
    m->firsts = vk::GpuBuffer(device, firsts.size() * 4, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                              vk::MemoryUse::DeviceLocal, m->name + " sparse-vertex first texels");
    m->firsts.upload(std::as_bytes(std::span(firsts)));
    m->vertexData = m->firsts.get();
  }
  m->recordBuffer = vk::GpuBuffer(device, e.records.size() * 4, usage, vk::MemoryUse::DeviceLocal,
                                  m->name + " sparse-vertex records");
  m->recordBuffer.upload(std::as_bytes(std::span(e.records)));
  std::vector<glm::vec4> steps = m->steps;
  if (steps.empty()) steps.emplace_back(0.0f);
  m->stepBuffer = vk::GpuBuffer(device, steps.size() * sizeof(glm::vec4), usage, vk::MemoryUse::DeviceLocal,
                                m->name + " sparse-vertex steps");
  m->stepBuffer.upload(std::as_bytes(std::span(steps)));
  m->tableView = vk::createBufferView(device, m->table, VK_FORMAT_R32G32B32A32_UINT);
  m->tableWordView = vk::createBufferView(device, m->table, VK_FORMAT_R32_UINT);
  m->recordView = vk::createBufferView(device, m->recordBuffer, VK_FORMAT_R32G32B32A32_UINT);
  m->stepView = vk::createBufferView(device, m->stepBuffer, VK_FORMAT_R32G32B32A32_SFLOAT);
  splitTriangles(*m, mesh, e.table);
  createPipelines(*m);
  return m;
}

class SparseVertexMorph final : public MeshMorph {
 public:
  SparseVertexMorph(const MethodSetup& s, std::shared_ptr<const SparseVertexMesh> mesh)
      : MeshMorph(s.gpu.geometry()), mesh_(std::move(mesh)), fused_(settingChoice(s.settings("sparse-vertex"), "sparse-vertex", "path", kPaths, 0) == 0) {
    const GpuDevice& device = mesh_->base.device();
    const std::string& name = mesh_->name;
    maxGroupsX_ = describeDevice(device).properties.limits.maxComputeWorkGroupCount[0];
    const VkBufferUsageFlags texel = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
    active_ = vk::GpuBuffer(device, std::size_t(mesh_->maskWords) * 4, texel, vk::MemoryUse::PerFrame,
                            name + " sparse-vertex active mask");
    scales_ = vk::GpuBuffer(device, std::max<std::size_t>(mesh_->targetCount, 1) * sizeof(glm::vec4), texel,
                            vk::MemoryUse::PerFrame, name + " sparse-vertex scales");
    params_ = vk::GpuBuffer(device, sizeof(gpu::SparseVertexParams), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT,
                            vk::MemoryUse::PerFrame, name + " sparse-vertex parameters");
    weights_ = vk::GpuBuffer(device, std::max<std::size_t>(mesh_->targetCount, 1) * sizeof(float), texel,
                             vk::MemoryUse::PerFrame, name + " sparse-vertex mapped weights");
    std::memset(active_.mapped(), 0, active_.size());
    std::memset(scales_.mapped(), 0, scales_.size());
    std::memset(weights_.mapped(), 0, weights_.size());
    gpu::SparseVertexParams params{};
    params.maskWords = mesh_->maskWords;
    params.recordTexels = mesh_->recordTexels;
    params.vertexCount = mesh_->vertexCount;
    std::memcpy(params_.mapped(), &params, sizeof params);
    activeView_ = vk::createBufferView(device, active_, VK_FORMAT_R32_UINT);
    scalesView_ = vk::createBufferView(device, scales_, VK_FORMAT_R32G32B32A32_SFLOAT);
    weightsView_ = vk::createBufferView(device, weights_, VK_FORMAT_R32_SFLOAT);
    writeSet();
    program_ = {.spirv = k_mesh_sparse_vertex_vert_spv, .setLayout = mesh_->setLayout.get(), .set = set_.set,
                .specialization = {{SM_SV_SPEC_VARIANT, variantOf(*mesh_, false)}}, .vertexData = mesh_->vertexData};
    if (!fused_) createPose();
  }

  std::string_view name() const override { return "sparse-vertex"; }
  MorphStage stage() const override { return fused_ ? MorphStage::VertexShader : MorphStage::Compute; }

  void setWeights(std::span<const float> weights) override {
    detail::checkWeights(mesh_->name + ": setWeights", mesh_->targetCount, weights,
                         [](std::size_t i) { return std::to_string(i); });
    auto* mask = static_cast<std::uint32_t*>(active_.mapped());
    auto* scales = static_cast<glm::vec4*>(scales_.mapped());
    std::fill(mask, mask + mesh_->maskWords, 0u);
    idle_ = true;
    std::uint64_t records = 0;
    for (std::uint32_t t = 0; t < mesh_->targetCount; ++t) {
      const float w = weights[t];
      scales[t] = w * mesh_->steps[t];
      if (w != 0.0f && mesh_->stored[t] > 0) {
        mask[t / 32] |= 1u << (t % 32);
        idle_ = false;
        records += mesh_->stored[t];
      }
    }
    setVariant(false, records);
    if (!idle_) splitForFrame({mask[0], mesh_->maskWords > 1 ? mask[1] : 0u, mesh_->maskWords > 2 ? mask[2] : 0u});
    // The first words again in the parameter block, where every lane reads them as one uniform.
    auto* params = static_cast<gpu::SparseVertexParams*>(params_.mapped());
    std::memcpy(params->activeWords, mask, std::min<std::size_t>(mesh_->maskWords, SM_SV_UNIFORM_WORDS) * 4);
  }

  // The weights texel buffer, read as written: every mask bit is taken and each record's weight
  // is read in the shader; the host no longer knows which targets are active (never idle).
  std::span<float> mappedWeights() override {
    setVariant(true, mesh_->records);
    idle_ = false;
    return {static_cast<float*>(weights_.mapped()), mesh_->targetCount};
  }

  // Finalized: the pose pass writes the posed vertices; fused: nothing (the vertex stage sums).
  void record(VkCommandBuffer cmd) const override {
    if (!fused_ && !idle_) recordPose(cmd, VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT,
                                      VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_SHADER_READ_BIT);
  }

  VertexInputs vertexInputs() const override {
    if (idle_) return {VertexInputs::Kind::Vertices, mesh_->base.baseVertexBuffer()};  // costs what none costs
    if (!fused_) return {VertexInputs::Kind::Vertices, output_.get()};
    VertexInputs in{VertexInputs::Kind::Program, mesh_->base.baseVertexBuffer()};
    in.program = &program_;
    const auto pays = [&](std::uint32_t plain) { return plain >= kSplitMinStillFraction * geometry().indexCount; };
    if (!mapped_ && frameSplit_ && mesh_->groups.indices.size() == geometry().indexCount) {
      if (pays(framePlain_)) {
        in.splitIndices = frameIndices_.get();
        in.plainIndexCount = framePlain_;
      }
    } else if (pays(mesh_->split.plainIndexCount)) {
      mesh_->split.applyTo(in, geometry().indexCount);
    }
    return in;
  }

  // Fused: the shader variant for mapped or host-set weights, records one or two at a time
  // (setVariant switches between them with the weights).
  std::vector<VertexInputs> vertexInputVariants() const override {
    if (!fused_) return {VertexInputs{VertexInputs::Kind::Vertices, output_.get()}};
    variantPrograms_.clear();
    for (const bool mapped : {false, true}) {
      for (const bool pairs : {false, true}) {
        VertexProgram p = program_;
        p.specialization = {{SM_SV_SPEC_VARIANT, variantOf(*mesh_, mapped, pairs)}};
        variantPrograms_.push_back(p);
      }
    }
    std::vector<VertexInputs> out;
    for (const VertexProgram& p : variantPrograms_) {
      VertexInputs in{VertexInputs::Kind::Program, mesh_->base.baseVertexBuffer()};
      in.program = &p;
      out.push_back(in);
    }
    return out;
  }

  std::vector<MorphVertex> readBack() override {
    if (!output_.get()) createPose();
    vk::submitOneShot(mesh_->base.device(), [&](VkCommandBuffer cmd) {
      recordPose(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    });
    const std::vector<std::byte> bytes = output_.download(std::uint64_t(mesh_->vertexCount) * sizeof(MorphVertex));
    std::vector<MorphVertex> out(mesh_->vertexCount);
    std::memcpy(out.data(), bytes.data(), bytes.size());
    return out;
  }

  MethodReport report() const override {
    MethodReport r;
    r.deviceBytes = mesh_->table.size() + mesh_->firsts.size() + mesh_->recordBuffer.size() + mesh_->stepBuffer.size() +
                    mesh_->split.indices.size() + frameIndices_.size() + active_.size() + scales_.size() + params_.size() + weights_.size() +
                    output_.size() + tangentsOut_.size();
    // Per vertex its row of offset and mask words; per active delta its record and its scales.
    r.traffic = {.fixedBytes = std::uint64_t(mesh_->vertexCount) * rowWords(mesh_->maskWords) * 4,
                 .perActiveDelta = 16 * std::uint64_t(mesh_->recordTexels) + 16};
    return r;
  }

 private:
  // The frame's split (TriangleGroups): the triangles that none of `active`'s targets moves first,
  // drawn without the gather. Written again only when the active mask changes (an animation
  // keeps one for many frames: 11 masks in the bundled head's 33 keys); the frame that last drew
  // this morph is finished (setWeights' contract), so the host may write the buffer in place.
  void splitForFrame(const TriangleGroups::Mask& active) {
    if (mesh_->groups.empty() || !fused_) return;
    if (frameSplit_ && active == frameMask_) return;
    if (!frameIndices_.get()) {
      frameIndices_ = vk::GpuBuffer(mesh_->base.device(), mesh_->groups.indices.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                    vk::MemoryUse::PerFrame, mesh_->name + " sparse-vertex frame split indices");
    }
    framePlain_ = mesh_->groups.split(active, static_cast<std::uint32_t*>(frameIndices_.mapped()));
    frameMask_ = active;
    frameSplit_ = true;
  }

  // `records`: the records the pose reads (mapped weights: every one).
  void setVariant(bool mapped, std::uint64_t records) {
    static_cast<gpu::SparseVertexParams*>(params_.mapped())->mapped = mapped ? 1u : 0u;
    mapped_ = mapped;
    const bool pairs = double(records) > kPairsAboveRecordsPerVertex * mesh_->vertexCount;
    program_.specialization = {{SM_SV_SPEC_VARIANT, variantOf(*mesh_, mapped, pairs)}};  // another pipeline in the renderer's cache
  }

  void writeSet() {
    const GpuDevice& device = mesh_->base.device();
    const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, SM_SV_BINDING_COUNT - 1},
                                           {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1}};
    set_ = vk::allocateSingleSet(device.device, mesh_->setLayout.get(), sizes);
    const VkBufferView table = mesh_->tableView.get(), records = mesh_->recordView.get();
    const VkBufferView active = activeView_.get(), scales = scalesView_.get();
    const VkBufferView weights = weightsView_.get(), steps = mesh_->stepView.get();
    const VkBufferView words = mesh_->tableWordView.get();
    const VkDescriptorBufferInfo params{params_.get(), 0, VK_WHOLE_SIZE};
    const VkDescriptorType texel = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    const vk::DescriptorWrite writes[SM_SV_BINDING_COUNT] = {
        {SM_SV_BINDING_VERTICES, texel, {}, nullptr, {&table, 1}},
        {SM_SV_BINDING_RECORDS, texel, {}, nullptr, {&records, 1}},
        {SM_SV_BINDING_ACTIVE, texel, {}, nullptr, {&active, 1}},
        {SM_SV_BINDING_SCALES, texel, {}, nullptr, {&scales, 1}},
        {SM_SV_BINDING_PARAMS, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, {&params, 1}},
        {SM_SV_BINDING_WEIGHTS, texel, {}, nullptr, {&weights, 1}},
        {SM_SV_BINDING_STEPS, texel, {}, nullptr, {&steps, 1}},
        {SM_SV_BINDING_WORDS, texel, {}, nullptr, {&words, 1}}};
    vk::writeDescriptors(device, set_.set, writes);
  }

  // The pose pass's output (MorphVertex, and morphed tangents where the mesh has them) and set.
  void createPose() {
    const GpuDevice& device = mesh_->base.device();
    const std::string& name = mesh_->name;
    const VkBufferUsageFlags usage =
        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    output_ = vk::GpuBuffer(device, std::max<std::uint64_t>(mesh_->vertexCount, 1) * sizeof(MorphVertex), usage,
                            vk::MemoryUse::DeviceLocal, name + " sparse-vertex posed vertices");
    const bool tangents = mesh_->base.hasTangents();
    tangentsOut_ = vk::GpuBuffer(device, tangents ? std::uint64_t(mesh_->vertexCount) * 16 : 16, usage,
                                 vk::MemoryUse::DeviceLocal, name + " sparse-vertex posed tangents");
    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, SM_SV_POSE_BINDING_COUNT};
    poseSet_ = vk::allocateSingleSet(device.device, mesh_->poseLayout.get(), {&size, 1});
    const VkDescriptorBufferInfo infos[SM_SV_POSE_BINDING_COUNT] = {
        {mesh_->base.baseVertexBuffer(), 0, VK_WHOLE_SIZE},
        {output_.get(), 0, VK_WHOLE_SIZE},
        {tangents ? mesh_->base.baseTangentBuffer() : tangentsOut_.get(), 0, VK_WHOLE_SIZE},
        {tangentsOut_.get(), 0, VK_WHOLE_SIZE}};
    vk::DescriptorWrite writes[SM_SV_POSE_BINDING_COUNT];
    for (std::uint32_t b = 0; b < SM_SV_POSE_BINDING_COUNT; ++b) writes[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&infos[b], 1}};
    vk::writeDescriptors(device, poseSet_.set, writes);
  }

  void recordPose(VkCommandBuffer cmd, VkPipelineStageFlags dstStage, VkAccessFlags dstAccess) const {
    const VkDescriptorSet sets[2] = {set_.set, poseSet_.set};
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, mesh_->pose[mapped_ ? 1 : 0].get());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, mesh_->posePipelineLayout.get(), 0, 2, sets, 0, nullptr);
    const std::uint32_t groups = (mesh_->vertexCount + SM_SV_POSE_WG_SIZE - 1) / SM_SV_POSE_WG_SIZE;
    vkCmdDispatch(cmd, std::clamp<std::uint32_t>(groups, 1, maxGroupsX_), 1, 1);  // the shader loops past it
    VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_SHADER_WRITE_BIT, dstAccess};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, dstStage, 0, 1, &barrier, 0, nullptr, 0, nullptr);
  }

  std::shared_ptr<const SparseVertexMesh> mesh_;
  bool fused_;
  mutable std::vector<VertexProgram> variantPrograms_;  // vertexInputVariants()' programs
  std::uint32_t maxGroupsX_ = 65535;  // maxComputeWorkGroupCount[0]: the pose dispatch is clamped to it
  bool idle_ = true;
  vk::GpuBuffer active_, scales_, params_, weights_;
  vk::BufferView activeView_, scalesView_, weightsView_;
  vk::SingleDescriptorSet set_;
  VertexProgram program_;
  bool mapped_ = false;
  vk::GpuBuffer output_, tangentsOut_;
  vk::SingleDescriptorSet poseSet_;
  vk::GpuBuffer frameIndices_;  // the frame's split of the mesh's indices (splitForFrame)
  TriangleGroups::Mask frameMask_{};
  std::uint32_t framePlain_ = 0;
  bool frameSplit_ = false;
};

std::unique_ptr<MeshMorph> createSparseVertex(const MethodSetup& s) {
  auto mesh = s.gpu.methodData<SparseVertexMesh>("sparse-vertex", [&] { return buildMesh(s); });
  return std::make_unique<SparseVertexMorph>(s, std::move(mesh));
}

}  // namespace

MethodInfo sparseVertexMethod() {
  return {.name = "sparse-vertex",
          .summary = "sparse deltas fetched in the vertex stage, active targets only, no compute pass",
          .create = createSparseVertex,
          .cost = {.role = AutoRole::Candidate, .terms = {true, true, true, false}, .idleIsFree = true},
          .settings = kSettings};
}

}  // namespace sparsemorph
