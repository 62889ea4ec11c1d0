// The `sparse` method: the GPU-driven sparse evaluator (morph/morph_evaluator.h). Fused, the
// vertex shader adds the accumulator to the base; finalized, the finalize pass writes the vertices.
// Morphs made together (createMorphs) are members of one MorphBatch: one set of passes for all.
#include <algorithm>
#include <memory>
#include <string>

#include "mesh_fused.vert.int32.spv.h"
#include "mesh_fused.vert.spv.h"
#include "methods/sparse/pass_layouts.h"
#include "morph_interface.h"
#include "render_interface.h"
#include "sparsemorph/error.h"
#include "sparsemorph/methods/morph_method.h"
#include "sparsemorph/methods/sparse/morph_batch.h"
#include "sparsemorph/vulkan/device_info.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/vk_objects.h"

namespace sparsemorph {
namespace {

constexpr std::string_view kName = "sparse";
constexpr std::string_view kPaths[] = {"fused", "finalized"};
constexpr MethodSetting kSettings[] = {
    {"path", "fused|finalized", "fused: the vertex stage adds the accumulator; finalized: a pass writes the vertices"},
    {"threshold", "a number >= 0", "weights at or below it in magnitude count as zero"},
    {"segment-bytes", "bytes", "the most delta bytes a storage binding holds (below a driver's stated range)"},
    {"workgroups", "a count", "the most accumulate workgroups a dispatch has in x (more spill into y)"},
    {"staging", "0|1", "1: upload through a staging buffer even where memory is host-visible (BAR memory)"},
    {"dense-above", "a fraction 0-1",
     "targets moving more than this share of the vertices are dense rows "
     "(default: the device class's measured crossover; 1: none)"},
    {"records", "default|plain|packed",
     "plain: 16 bytes a record; packed: batches at the bits they need, the same sums, decoded in the pass "
     "(meshes with tangents keep plain); default: packed on GPUs, plain on CPU devices"},
    {"kernels", "default|int64|int32|basic",
     "the passes' build: int64 atomics, int32 atomics (no 64-bit integers), basic (int32, no subgroup "
     "arithmetic, plain records); the same sums bit for bit; default: the first the device has"},
};
constexpr std::string_view kRecordChoices[] = {"default", "plain", "packed"};  // RecordEncoding's order
constexpr std::string_view kKernelChoices[] = {"default", "int64", "int32", "basic"};  // SparseKernels' order

bool fusedOf(const MethodSetup& s) { return settingChoice(s.settings(kName), kName, "path", kPaths, 0) == 0; }

// The evaluator's options from the method's settings (EvaluatorOptions' defaults where unset).
EvaluatorOptions evaluatorOptionsOf(const MethodSetup& s) {
  const MethodSettings& mine = s.settings(kName);
  EvaluatorOptions o;
  o.weightThreshold = float(settingNumber(mine, kName, "threshold", o.weightThreshold, 0.0, 1e6));
  o.maxSegmentBytes = std::uint64_t(settingNumber(mine, kName, "segment-bytes", double(o.maxSegmentBytes), 16.0, 1e15));
  o.maxWorkgroupsX = std::uint32_t(settingNumber(mine, kName, "workgroups", o.maxWorkgroupsX, 0.0, 4294967295.0));
  o.uploadThroughStaging = settingNumber(mine, kName, "staging", o.uploadThroughStaging ? 1.0 : 0.0, 0.0, 1.0) != 0.0;
  o.denseAbove = settingNumber(mine, kName, "dense-above", o.denseAbove, 0.0, 1.0);
  o.records = static_cast<RecordEncoding>(settingChoice(mine, kName, "records", kRecordChoices, 0));
  o.kernels = static_cast<SparseKernels>(settingChoice(mine, kName, "kernels", kKernelChoices, 0));
  return o;
}

// The mesh's evaluator: one per GpuMesh and evaluator options, shared by every sparse morph of it
// (a crowd uploads its deltas once), and gone with the last of them.
std::shared_ptr<const MorphEvaluator> sharedEvaluator(const MethodSetup& s) {
  const EvaluatorOptions o = evaluatorOptionsOf(s);
  const std::string key = "sparse " + std::to_string(o.weightThreshold) + " " + std::to_string(o.maxSegmentBytes) +
                          " " + std::to_string(o.maxWorkgroupsX) + (o.uploadThroughStaging ? " staged" : "") + " " +
                          std::to_string(o.denseAbove) + " records " + std::to_string(int(o.records)) +
                          " kernels " + std::to_string(int(o.kernels));
  return s.gpu.methodData<MorphEvaluator>(key, [&] {
    EvaluatorOptions options = o;
    options.skin = nullptr;  // the GpuMesh's influences
    return std::make_shared<MorphEvaluator>(s.gpu, s.mesh, options);
  });
}

// The fused vertex program's set 1 (shaders/methods/sparse/mesh_fused.vert): the member's
// MorphState as a uniform block. One layout per batch, identically defined in every batch, so
// that one pipeline draws every batch's members (VertexProgram::compatibleLayout).
constexpr std::uint64_t kFusedLayout = 0x5350415253450001ull;  // "SPARSE" 1
vk::DescriptorSetLayout fusedSetLayout(VkDevice device) {
  const VkDescriptorSetLayoutBinding state{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr};
  return vk::createDescriptorSetLayout(device, {&state, 1});
}

// What the members of one batch share: the batch and the fused program's set layout.
struct SparseGroup {
  std::shared_ptr<MorphBatch> batch;
  vk::DescriptorSetLayout fusedLayout;
};

class SparseMorph final : public MeshMorph {
 public:
  // `finalize`: some member of the batch draws finalized vertices (the batch's record runs it).
  SparseMorph(const MethodSetup& s, std::shared_ptr<const MorphEvaluator> evaluator, std::shared_ptr<SparseGroup> group,
              std::uint32_t member, bool finalize)
      : MeshMorph(s.gpu.geometry()),
        device_(s.gpu.device()),
        evaluator_(std::move(evaluator)),
        group_(std::move(group)),
        batch_(group_->batch.get()),
        member_(member),
        fused_(fusedOf(s)),
        finalize_(finalize) {
    if (fused_) makeFusedProgram();
  }

  std::string_view name() const override { return "sparse"; }
  MorphStage stage() const override { return MorphStage::Compute; }
  void setWeights(std::span<const float> weights) override { batch_->setWeights(member_, weights); }
  std::span<float> mappedWeights() override { return batch_->mappedWeights(member_); }
  // Finalized, a skinned mesh is skinned in the finalize pass; fused, the vertex stage skins.
  void setJoints(std::span<const glm::mat4> joints) override {
    if (!fused_ && evaluator_->skinJointCount() > 0) batch_->setJointMatrices(member_, joints);
  }
  const void* passGroup() const override { return batch_; }

  // Weights that activate nothing in the whole batch (the host knows: it set them) draw the base
  // as `none` does, with no pass recorded: an idle face costs nothing.
  void record(VkCommandBuffer cmd) const override {
    if (batch_->idle()) return;
    RecordOptions options;
    options.finalize = finalize_;
    options.dstStageMask = VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT;
    // Vertex attributes (finalized vertices, the fused accumulator), storage reads, and the
    // MorphState uniform block the fused vertex stage reads.
    options.dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_UNIFORM_READ_BIT;
    batch_->record(cmd, options);
  }

  VertexInputs vertexInputs() const override {
    if (batch_->idle(member_)) return {VertexInputs::Kind::Vertices, evaluator_->baseVertexBuffer()};
    return morphedInputs();
  }
  // Idle weights draw the plain base (which MeshRenderer::prepare makes anyway); any other the
  // finalized vertices or the fused accumulator.
  std::vector<VertexInputs> vertexInputVariants() const override { return {morphedInputs()}; }

  VertexInputs morphedInputs() const {
    if (!fused_) {
      VertexInputs in{VertexInputs::Kind::Vertices, batch_->outputVertexBuffer()};
      in.verticesOffset = batch_->outputOffset(member_);
      in.skinned = batch_->skinned(member_);
      return in;
    }
    VertexInputs in{VertexInputs::Kind::Program, evaluator_->baseVertexBuffer()};
    in.program = &program_;
    in.programBuffers = {&accumulator_, 1};
    in.programOffsets = {&accumulatorOffset_, 1};
    return in;
  }

  // The base plus the accumulator: its first 16 bytes a vertex at the program's first location,
  // the member's state in set 1. One pipeline per accumulator stride (2 words, 3 with tangents).
  void makeFusedProgram() {
    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1};
    set_ = vk::allocateSingleSet(device_.device, group_->fusedLayout.get(), {&size, 1});
    const VkDescriptorBufferInfo state{batch_->stateBuffer(), batch_->stateOffset(member_), sizeof(gpu::MorphState)};
    const vk::DescriptorWrite write{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, {&state, 1}};
    vk::writeDescriptors(device_, set_.set, {&write, 1});
    const bool int64 = batch_->kernels() == SparseKernels::Int64;
    program_.spirv = int64 ? std::span<const std::uint32_t>(k_mesh_fused_vert_spv)
                           : std::span<const std::uint32_t>(k_mesh_fused_vert_int32_spv);
    program_.setLayout = group_->fusedLayout.get();
    program_.set = set_.set;
    program_.compatibleLayout = kFusedLayout;
    const std::uint32_t sum = batch_->accumulatorSumBytes();
    program_.bindings = {{SM_RENDER_BINDING_PROGRAM, batch_->accumulatorStride(member_) * sum, VK_VERTEX_INPUT_RATE_VERTEX}};
    if (int64) {
      program_.attributes = {{SM_RENDER_LOCATION_PROGRAM, SM_RENDER_BINDING_PROGRAM, VK_FORMAT_R32G32B32A32_UINT, 0}};
    } else {  // the position and normal sums, three step counts each
      requireVertexFormat(VK_FORMAT_R32G32B32_SINT);
      program_.attributes = {{SM_RENDER_LOCATION_PROGRAM, SM_RENDER_BINDING_PROGRAM, VK_FORMAT_R32G32B32_SINT, 0},
                             {SM_RENDER_LOCATION_PROGRAM + 1, SM_RENDER_BINDING_PROGRAM, VK_FORMAT_R32G32B32_SINT, sum}};
    }
    accumulator_ = batch_->accumulatorBuffer();
    accumulatorOffset_ = batch_->accumulatorOffset(member_);
  }

  // Vulkan requires vertex-buffer support of the 96-bit formats; checked all the same (through
  // the profile seam: a profile with the mandatory formats only says what the spec requires).
  void requireVertexFormat(VkFormat format) const {
    if (!(formatProperties(device_, format).bufferFeatures & VK_FORMAT_FEATURE_VERTEX_BUFFER_BIT)) {
      throw Error("sparse: the fused vertex stage reads the accumulator as R32G32B32_SINT attributes, which the "
                  "device does not offer for vertex buffers; use sparse:path=finalized");
    }
  }

  std::vector<MorphVertex> readBack() override {
    if (finalize_) {
      vk::submitOneShot(device_, [&](VkCommandBuffer cmd) { batch_->record(cmd, {.finalize = true, .skin = false}); });
      return batch_->readOutput(member_);
    }
    // A batch drawn only fused has no finalized output: this member alone, with its weights as
    // they are (mapped ones too), in a batch that has one (the same sums, bit for bit).
    const MorphEvaluator* e = evaluator_.get();
    MorphBatch once(device_, std::span(&e, 1));
    const std::span<const float> w = batch_->weights(member_);
    std::copy(w.begin(), w.end(), once.mappedWeights(0).begin());
    vk::submitOneShot(device_, [&](VkCommandBuffer cmd) { once.record(cmd, {.finalize = true, .skin = false}); });
    return once.readOutput(0);
  }

  MethodReport report() const override {
    const EvaluatorMemory m = evaluator_->memory();
    MethodReport r;
    // The mesh's deltas and table, plus this member's share of the batch's buffers.
    r.deviceBytes = m.deltaBytes + m.targetTableBytes + batch_->deviceBytes() / batch_->memberCount();
    // Records and their two atomics per active delta; the accumulator's clear and its fetch per vertex.
    r.traffic = {.fixedBytes = std::uint64_t(geometry().vertexCount) * 16 * 2, .perActiveDelta = 48};
    r.encodings = {.denseTargets = m.denseTargets,
                   .sparseTargets = m.sparseTargets,
                   .denseBytes = m.denseBytes,
                   .sparseBytes = m.sparseBytes};
    return r;
  }

 private:
  GpuDevice device_;
  std::shared_ptr<const MorphEvaluator> evaluator_;
  std::shared_ptr<SparseGroup> group_;
  MorphBatch* batch_;  // group_'s
  std::uint32_t member_;
  bool fused_;
  bool finalize_;
  VertexProgram program_;  // fused
  vk::SingleDescriptorSet set_;
  VkBuffer accumulator_ = VK_NULL_HANDLE;
  VkDeviceSize accumulatorOffset_ = 0;
};

// `finalize`: some member draws finalized vertices; a batch drawn only fused has no output buffer
// (24 bytes a vertex a member).
std::shared_ptr<SparseGroup> makeGroup(const GpuDevice& device, std::span<const MorphEvaluator* const> members,
                                       bool finalize) {
  auto group = std::make_shared<SparseGroup>();
  group->batch = std::make_shared<MorphBatch>(device, members, BatchOptions{.finalizedOutput = finalize});
  group->fusedLayout = fusedSetLayout(device.device);
  return group;
}

std::unique_ptr<MeshMorph> createSparse(const MethodSetup& s) {
  std::shared_ptr<const MorphEvaluator> evaluator = sharedEvaluator(s);
  const MorphEvaluator* e = evaluator.get();
  return std::make_unique<SparseMorph>(s, std::move(evaluator), makeGroup(s.gpu.device(), std::span(&e, 1), !fusedOf(s)),
                                       0, !fusedOf(s));
}

// Consecutive setups fill a batch until one more would pass its limits (MorphBatch::fittingMembers,
// the rule its constructor enforces).
std::vector<std::unique_ptr<MeshMorph>> createSparseGroup(std::span<const MethodSetup> setups) {
  std::vector<std::shared_ptr<const MorphEvaluator>> evaluators;
  std::vector<const MorphEvaluator*> all;
  for (const MethodSetup& s : setups) {
    evaluators.push_back(sharedEvaluator(s));
    all.push_back(evaluators.back().get());
  }
  std::vector<std::unique_ptr<MeshMorph>> morphs;
  std::size_t begin = 0;
  while (begin < setups.size()) {
    const std::size_t end = begin + MorphBatch::fittingMembers(std::span(all).subspan(begin));
    const std::span<const MorphEvaluator* const> members = std::span(all).subspan(begin, end - begin);
    const bool finalize = std::any_of(setups.begin() + begin, setups.begin() + end,
                                      [](const MethodSetup& s) { return !fusedOf(s); });
    const std::shared_ptr<SparseGroup> group = makeGroup(setups[begin].gpu.device(), members, finalize);
    for (std::size_t i = begin; i < end; ++i) {
      morphs.push_back(std::make_unique<SparseMorph>(setups[i], evaluators[i], group, static_cast<std::uint32_t>(i - begin),
                                                     finalize));
    }
    begin = end;
  }
  return morphs;
}

}  // namespace

MethodInfo sparseMethod() {
  return {.name = "sparse",
          .summary = "the GPU-driven sparse evaluator: active targets' deltas only",
          .create = createSparse,
          .createGroup = createSparseGroup,
          .needs = evaluatorFeatures(),
          // The least a mesh needs (pass_layouts.h); one whose records pass a texel view, or with
          // tangents or a skin, needs more, refused by name when it is made.
          .storageBuffersPerStage = fewestSparseStorageBuffers(),
          .cost = {.role = AutoRole::Candidate, .terms = {true, true, true, false}, .idleIsFree = true},
          .settings = kSettings};
}

}  // namespace sparsemorph
