// The `sparse` method: the GPU-driven sparse evaluator (morph/morph_evaluator.h). Fused, the
// vertex shader adds the accumulator to the base; finalized, the finalize pass writes the vertices.
#include "sparsemorph/methods/morph_method.h"
#include "vulkan/gpu_buffer.h"

namespace sparsemorph {
namespace {

class SparseMorph final : public MeshMorph {
 public:
  explicit SparseMorph(const MethodSetup& s)
      : MeshMorph(s.evaluator.geometry()),
        device_(s.device),
        evaluator_(s.evaluator),
        instance_(s.evaluator.createInstance()),
        fused_(s.options.fused) {}

  std::string_view name() const override { return "sparse"; }
  MorphStage stage() const override { return MorphStage::Compute; }
  void setWeights(std::span<const float> weights) override { instance_.setWeights(weights); }

  // Weights that activate nothing (the host knows: it set them) draw the base as `none` does,
  // with no pass recorded: an idle face costs nothing.
  void record(VkCommandBuffer cmd) const override {
    if (instance_.idle()) return;
    RecordOptions options;
    options.finalize = !fused_;
    options.dstStageMask = VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT;
    options.dstAccessMask = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT | VK_ACCESS_SHADER_READ_BIT;
    instance_.record(cmd, options);
  }

  VertexInputs vertexInputs() const override {
    if (instance_.idle()) return {VertexInputs::Kind::Vertices, evaluator_.baseVertexBuffer()};
    if (!fused_) return {VertexInputs::Kind::Vertices, instance_.outputVertexBuffer()};
    VertexInputs in{VertexInputs::Kind::AddAccumulator, evaluator_.baseVertexBuffer()};
    in.accumulator = instance_.accumulatorBuffer();
    in.accumulatorStride = instance_.accumulatorStride();
    in.state = instance_.stateBuffer();
    return in;
  }

  std::vector<MorphVertex> readBack() override {
    vk::submitOneShot(device_, [&](VkCommandBuffer cmd) { instance_.record(cmd, {.finalize = true}); });
    return instance_.readOutput();
  }

  MethodReport report() const override {
    const EvaluatorMemory m = evaluator_.memory();
    MethodReport r;
    r.deviceBytes = m.deltaBytes + m.targetTableBytes + m.instanceBytes;
    return r;
  }
  // Records and their two atomics per active delta; the accumulator's clear and its fetch per vertex.
  std::uint64_t modelBytesPerFrame(std::uint64_t activeDeltas, std::uint32_t) const override {
    return activeDeltas * 48 + std::uint64_t(geometry().vertexCount) * 16 * 2;
  }

 private:
  GpuDevice device_;
  const MorphEvaluator& evaluator_;
  MorphInstance instance_;
  bool fused_;
};

}  // namespace

MethodInfo sparseMethod() {
  return {"sparse", "the GPU-driven sparse evaluator: active targets' deltas only",
          [](const MethodSetup& s) -> std::unique_ptr<MeshMorph> { return std::make_unique<SparseMorph>(s); }};
}

}  // namespace sparsemorph
