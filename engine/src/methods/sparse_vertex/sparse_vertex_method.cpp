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

#include "methods/sparse_vertex/sparse_vertex_mesh.h"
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
#include "mesh_sparse_vertex.vert.storage.spv.h"

namespace sparsemorph {
namespace {

using namespace sparse_vertex;  // the mesh's data and the shader variants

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

// Above this many active records a vertex, on average, records two at a time cost less: measured
// on lavapipe (AMD EPYC) 10% less on the scan preset (3.2 a vertex), 15% more on the bundled
// head (0.1 a vertex), where every vertex pays one loop body at least (RESULTS.md).
constexpr double kPairsAboveRecordsPerVertex = 1.0;

// The still triangles are drawn apart (a second draw) only where they are at least this share of
// the mesh's: measured on lavapipe (AMD EPYC, wall clock, interleaved x3), the ARKit-sized face's
// frame split (33% still) cost 0.09-0.10 ms against one draw's 0.06-0.07; face-14's (64%) and the
// bundled head's (72%) saved 0.1-0.15 ms a frame.
constexpr double kSplitMinStillFraction = 0.5;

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
    program_ = {.spirv = mesh_->storageRecords ? std::span<const std::uint32_t>(k_mesh_sparse_vertex_vert_storage_spv)
                                               : std::span<const std::uint32_t>(k_mesh_sparse_vertex_vert_spv), .setLayout = mesh_->setLayout.get(), .set = set_.set,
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
    const VkDescriptorPoolSize sizes[3] = {{VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, SM_SV_BINDING_COUNT - 3},
                                           {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1},
                                           {mesh_->storageRecords ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER
                                                                  : VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 2}};
    set_ = vk::allocateSingleSet(device.device, mesh_->setLayout.get(), sizes);
    const VkBufferView table = mesh_->tableView.get(), records = mesh_->recordView.get();
    const VkBufferView active = activeView_.get(), scales = scalesView_.get();
    const VkBufferView weights = weightsView_.get(), steps = mesh_->stepView.get();
    const VkDescriptorBufferInfo params = vk::wholeRange(params_);
    const VkDescriptorBufferInfo recordStorage = vk::wholeRange(mesh_->recordBuffer);
    const VkDescriptorBufferInfo tableStorage = vk::wholeRange(mesh_->table);
    const VkDescriptorType texel = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    const vk::DescriptorWrite tableWrite =
        mesh_->storageRecords ? vk::DescriptorWrite{SM_SV_BINDING_VERTICES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&tableStorage, 1}}
                              : vk::DescriptorWrite{SM_SV_BINDING_VERTICES, texel, {}, nullptr, {&table, 1}};
    const vk::DescriptorWrite recordWrite =
        mesh_->storageRecords ? vk::DescriptorWrite{SM_SV_BINDING_RECORDS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&recordStorage, 1}}
                              : vk::DescriptorWrite{SM_SV_BINDING_RECORDS, texel, {}, nullptr, {&records, 1}};
    const vk::DescriptorWrite writes[SM_SV_BINDING_COUNT] = {
        tableWrite,
        recordWrite,
        {SM_SV_BINDING_ACTIVE, texel, {}, nullptr, {&active, 1}},
        {SM_SV_BINDING_SCALES, texel, {}, nullptr, {&scales, 1}},
        {SM_SV_BINDING_PARAMS, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, {&params, 1}},
        {SM_SV_BINDING_WEIGHTS, texel, {}, nullptr, {&weights, 1}},
        {SM_SV_BINDING_STEPS, texel, {}, nullptr, {&steps, 1}}};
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
    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, mesh_->poseBindings()};
    poseSet_ = vk::allocateSingleSet(device.device, mesh_->poseLayout.get(), {&size, 1});
    const VkDescriptorBufferInfo infos[SM_SV_POSE_BINDING_COUNT] = {
        {mesh_->base.baseVertexBuffer(), 0, VK_WHOLE_SIZE},
        vk::wholeRange(output_),
        {tangents ? mesh_->base.baseTangentBuffer() : tangentsOut_.get(), 0, VK_WHOLE_SIZE},
        vk::wholeRange(tangentsOut_)};
    vk::DescriptorWrite writes[SM_SV_POSE_BINDING_COUNT];
    for (std::uint32_t b = 0; b < SM_SV_POSE_BINDING_COUNT; ++b) writes[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {&infos[b], 1}};
    vk::writeDescriptors(device, poseSet_.set, std::span(writes, mesh_->poseBindings()));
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
                                                 [&] { return buildSparseVertexMesh(s, denseAbove); });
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
