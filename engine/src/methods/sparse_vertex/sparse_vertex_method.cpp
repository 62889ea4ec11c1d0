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

#include "methods/sparse_vertex/sparse_vertex_encoding.h"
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
    {"path", "fused|finalized", "fused: the vertex stage sums the active deltas; finalized: a pose pass writes the vertices"},
    {"dense-above", "a fraction 0-1",
     "targets moving more than this share of the vertices are dense rows (default: the device class's measured crossover; 1: none)"}};

// The crossover of the mesh's device unless the setting names one.
double denseAboveOf(const MethodSetup& s) {
  const double fallback = detail::defaultDenseAbove(describeDevice(s.gpu.device()).properties.deviceType);
  return settingNumber(s.settings("sparse-vertex"), "sparse-vertex", "dense-above", fallback, 0.0, 1.0);
}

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
  std::vector<std::uint32_t> stored;   // per target: its deltas that are not zero (records or row entries)
  std::vector<detail::DenseRow> dense;  // the dense targets' rows, after the records
  std::vector<std::uint32_t> denseOf;   // per target: its entry in `dense`, or UINT32_MAX
  std::uint64_t records = 0;           // the sparse targets' records
  std::uint64_t denseEntries = 0;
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

void checkTexels(const SparseVertexMesh& m, std::uint64_t texels, const char* what) {
  const VkPhysicalDeviceProperties props = describeDevice(m.base.device()).properties;
  if (texels > props.limits.maxTexelBufferElements) {
    throw Error(m.name + ": the sparse-vertex " + what + " needs " + std::to_string(texels) +
                " texels; the device's maxTexelBufferElements is " + std::to_string(props.limits.maxTexelBufferElements) +
                " on '" + props.deviceName + "'");
  }
}

// A shader variant: the specialization constants SM_SV_SPEC_VARIANT and SM_SV_SPEC_DENSE_LENGTH.
// `pairs`: a vertex takes its records two at a time (sparse_vertex_gather.glsl), for poses with
// more than about one active record a vertex. `dense`: some dense entry is listed, `denseLength`
// the fixed length of their loop (0: to denseCount); `noSparse`: no sparse target is active.
struct Variant {
  bool mapped = false, pairs = false, dense = false, noSparse = false;
  std::uint32_t denseLength = 0;
};

std::vector<std::pair<std::uint32_t, std::int32_t>> specializationOf(const SparseVertexMesh& m, const Variant& v) {
  const int bits = (v.mapped ? SM_SV_VARIANT_MAPPED : 0) | (m.recordTexels > 1 ? SM_SV_VARIANT_TANGENTS : 0) |
                   (m.maskWords > 3 ? SM_SV_VARIANT_WIDE : 0) | (v.pairs && m.maskWords <= 3 ? SM_SV_VARIANT_PAIRS : 0) |
                   (v.dense ? SM_SV_VARIANT_DENSE : 0) | (v.noSparse ? SM_SV_VARIANT_NO_SPARSE : 0);
  return {{SM_SV_SPEC_VARIANT, bits}, {SM_SV_SPEC_DENSE_LENGTH, std::int32_t(v.dense ? v.denseLength : 0)}};
}

// The fixed dense-loop lengths (sparse_vertex_interface.h): the shortest that holds `count`
// entries, 0 past the longest (the loop runs to denseCount).
constexpr std::uint32_t kDenseLengths[] = {SM_SV_DENSE_LENGTHS};
std::uint32_t denseLengthFor(std::uint32_t count) {
  for (const std::uint32_t n : kDenseLengths) {
    if (n >= count) return n;
  }
  return 0;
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
    // The dense loop runs to denseCount: one pipeline for every frame's list.
    const auto constants = specializationOf(m, {.mapped = mapped != 0, .dense = !m.dense.empty()});
    const std::int32_t values[2] = {constants[0].second, constants[1].second};
    const VkSpecializationMapEntry entries[2] = {{constants[0].first, 0, 4}, {constants[1].first, 4, 4}};
    const VkSpecializationInfo spec{2, entries, sizeof values, values};
    m.pose[mapped] = vk::createComputePipeline(m.base.device(), m.posePipelineLayout.get(), k_sparse_vertex_pose_comp_spv, &spec);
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

std::shared_ptr<SparseVertexMesh> buildMesh(const MethodSetup& s, double denseAbove) {
  auto m = std::make_shared<SparseVertexMesh>(s.gpu);
  const MorphMesh& mesh = s.mesh;
  m->name = s.gpu.name();
  m->vertexCount = mesh.vertexCount();
  m->targetCount = mesh.targetCount();
  m->maskWords = std::max<std::uint32_t>((m->targetCount + 31) / 32, 1);
  m->recordTexels = mesh.tangents.empty() ? 1 : 2;
  checkTexels(*m, std::uint64_t(m->vertexCount) * detail::rowWords(m->maskWords), "vertex table");  // its word view
  checkTexels(*m, mesh.totalDeltaCount() * m->recordTexels, "records");
  detail::SparseVertexData e = detail::encodeSparseVertex(mesh, denseAbove, SM_SV_MAX_DENSE);
  checkTexels(*m, (e.sparseRecords + e.denseEntries) * m->recordTexels, "records and dense rows");
  m->steps = std::move(e.steps);
  m->stored = std::move(e.stored);
  m->dense = std::move(e.dense);
  m->denseOf = std::move(e.denseOf);
  m->records = e.sparseRecords;
  m->denseEntries = e.denseEntries;
  const GpuDevice& device = s.gpu.device();
  const VkBufferUsageFlags usage = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  m->table = vk::GpuBuffer(device, std::max<std::size_t>(e.table.size(), 4) * 4,
                           usage | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, vk::MemoryUse::DeviceLocal,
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
  splitTriangles(*m, mesh, e.moves);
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
                .specialization = specializationOf(*mesh_, {}), .vertexData = mesh_->vertexData};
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
    auto* params = static_cast<gpu::SparseVertexParams*>(params_.mapped());
    idle_ = true;
    std::uint64_t records = 0;
    std::uint32_t dense = 0;
    for (std::uint32_t t = 0; t < mesh_->targetCount; ++t) {
      const float w = weights[t];
      scales[t] = w * mesh_->steps[t];
      if (w == 0.0f || mesh_->stored[t] == 0) continue;
      // Dense targets' bits too: the table has none for them (no record is fetched), and the
      // frame's split must keep the triangles they move out of the still ones.
      mask[t / 32] |= 1u << (t % 32);
      idle_ = false;
      if (const std::uint32_t d = mesh_->denseOf[t]; d != UINT32_MAX) {
        params->denseRows[dense] = rowOf(mesh_->dense[d]);
        params->denseScales[dense++] = scales[t];
      } else {
        records += mesh_->stored[t];
      }
    }
    const std::uint32_t length = denseLengthFor(dense);
    for (std::uint32_t d = dense; d < length; ++d) {  // padding: empty ranges, nothing added
      params->denseRows[d] = glm::uvec4(0u);
      params->denseScales[d] = glm::vec4(0.0f);
    }
    params->denseCount = dense;
    setVariant({.pairs = pairsFor(records), .dense = dense > 0, .noSparse = records == 0, .denseLength = length});
    if (!idle_) splitForFrame({mask[0], mesh_->maskWords > 1 ? mask[1] : 0u, mesh_->maskWords > 2 ? mask[2] : 0u});
    // The first words again in the parameter block, where every lane reads them as one uniform.
    std::memcpy(params->activeWords, mask, std::min<std::size_t>(mesh_->maskWords, SM_SV_UNIFORM_WORDS) * 4);
  }

  // The weights texel buffer, read as written: every mask bit is taken and each record's weight
  // is read in the shader; the host no longer knows which targets are active (never idle).
  std::span<float> mappedWeights() override {
    auto* params = static_cast<gpu::SparseVertexParams*>(params_.mapped());
    const auto dense = static_cast<std::uint32_t>(mesh_->dense.size());
    const std::uint32_t length = denseLengthFor(dense);
    for (std::uint32_t d = 0; d < std::max(dense, length); ++d) {
      params->denseRows[d] = d < dense ? rowOf(mesh_->dense[d]) : glm::uvec4(0u);
    }
    params->denseCount = dense;
    setVariant({.mapped = true, .pairs = pairsFor(mesh_->records), .dense = dense > 0, .denseLength = length});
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
    const auto add = [&](const Variant& v) {
      VertexProgram p = program_;
      p.specialization = specializationOf(*mesh_, v);
      variantPrograms_.push_back(p);
    };
    // Host weights: every dense-loop length up to the one that holds all dense rows.
    const auto dense = static_cast<std::uint32_t>(mesh_->dense.size());
    const std::uint32_t fits = denseLengthFor(dense);  // 0: past the longest
    std::vector<std::uint32_t> lengths;
    for (const std::uint32_t n : kDenseLengths) {
      if (dense > 0 && (fits == 0 || n <= fits)) lengths.push_back(n);
    }
    if (dense > 0 && fits == 0) lengths.push_back(0);
    for (const bool pairs : {false, true}) {
      add({.pairs = pairs});
      for (const std::uint32_t n : lengths) add({.pairs = pairs, .dense = true, .denseLength = n});
    }
    for (const std::uint32_t n : lengths) add({.dense = true, .noSparse = true, .denseLength = n});
    for (const bool pairs : {false, true}) {  // mapped weights: every dense row listed
      add({.mapped = true, .pairs = pairs, .dense = dense > 0, .denseLength = denseLengthFor(dense)});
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
    const std::uint64_t recordBytes = 16ull * mesh_->recordTexels;
    r.encodings = {.denseTargets = static_cast<std::uint32_t>(mesh_->dense.size()),
                   .sparseTargets = static_cast<std::uint32_t>(
                       std::count_if(mesh_->stored.begin(), mesh_->stored.end(), [](std::uint32_t n) { return n > 0; }) -
                       std::ptrdiff_t(mesh_->dense.size())),
                   .denseBytes = mesh_->denseEntries * recordBytes,
                   .sparseBytes = mesh_->records * recordBytes};
    r.traffic = {.fixedBytes = std::uint64_t(mesh_->vertexCount) * detail::rowWords(mesh_->maskWords) * 4,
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
  bool pairsFor(std::uint64_t records) const {
    return double(records) > kPairsAboveRecordsPerVertex * mesh_->vertexCount;
  }

  void setVariant(const Variant& v) {
    static_cast<gpu::SparseVertexParams*>(params_.mapped())->mapped = v.mapped ? 1u : 0u;
    mapped_ = v.mapped;
    program_.specialization = specializationOf(*mesh_, v);  // another pipeline in the renderer's cache
  }

  static glm::uvec4 rowOf(const detail::DenseRow& row) {
    return {row.firstRecord, row.firstVertex, row.vertices, row.target};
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
  const double denseAbove = denseAboveOf(s);
  auto mesh = s.gpu.methodData<SparseVertexMesh>("sparse-vertex " + std::to_string(denseAbove),
                                                 [&] { return buildMesh(s, denseAbove); });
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
