// The `dense-attribute` method, the classic renderer's: dense deltas bound as vertex attributes
// and summed in the vertex shader, at most kDenseAttributeSlots targets (the largest |w| first).
#include "sparsemorph/methods/dense_morph.h"

#include <algorithm>
#include "vulkan/gpu_buffer.h"

namespace sparsemorph {
namespace {

class DenseAttributeMorph final : public MeshMorph {
 public:
  explicit DenseAttributeMorph(const MethodSetup& s)
      : MeshMorph(s.gpu.geometry()),
        device_(s.gpu.device()),
        gpu_(s.gpu),
        binding_(s.options.binding),
        layout_(s.options.attributeLayout),
        targets_(s.mesh.targetCount()),
        dense_(s.gpu, s.mesh, DenseOptions{s.options.binding}) {}

  std::string_view name() const override { return "dense-attribute"; }
  MorphStage stage() const override { return MorphStage::VertexShader; }
  void setWeights(std::span<const float> weights) override {
    dense_.setWeights(weights);
    weights_.assign(weights.begin(), weights.end());
  }
  void record(VkCommandBuffer) const override {}  // the vertex shader does the work

  VertexInputs vertexInputs() const override {
    VertexInputs in{VertexInputs::Kind::Vertices, gpu_.baseVertexBuffer()};  // no slot bound: the base as it is
    if (dense_.attributeSlots().empty()) return in;
    in.kind = VertexInputs::Kind::AddAttributes;
    in.slots = dense_.attributeSlots();
    in.attributeLayout = layout_;
    return in;
  }

  // One pipeline per bound-slot count: as weights change, 1 to the slot limit may be bound
  // (the slots' contents are the draw's, not the pipeline's).
  std::vector<VertexInputs> vertexInputVariants() const override {
    variantSlots_.assign(dense_.attributeSlotLimit(), AttributeSlot{});
    std::vector<VertexInputs> out;
    for (std::size_t n = 1; n <= variantSlots_.size(); ++n) {
      VertexInputs in{VertexInputs::Kind::AddAttributes, gpu_.baseVertexBuffer()};
      in.slots = std::span<const AttributeSlot>(variantSlots_.data(), n);
      in.attributeLayout = layout_;
      out.push_back(in);
    }
    return out;
  }

  // The vertex shader's sum is stored nowhere. The same records, scales and order run through the
  // dense compute pass with only the bound targets' weights give what it drew.
  std::vector<MorphVertex> readBack() override {
    std::vector<float> bound(weights_.size(), 0.0f);
    for (const AttributeSlot& s : dense_.attributeSlots()) bound[s.target] = s.weight;
    const std::vector<float> set = weights_;
    dense_.setWeights(bound);
    vk::submitOneShot(device_, [&](VkCommandBuffer cmd) { dense_.recordCompute(cmd); });
    std::vector<MorphVertex> out = dense_.readOutput();
    setWeights(set);
    return out;
  }

  MethodReport report() const override {
    MethodReport r;
    r.deviceBytes = dense_.deltaBytes();
    r.boundTargets = static_cast<std::uint32_t>(dense_.attributeSlots().size());
    r.droppedTargets = dense_.droppedTargets();
    r.slotLimit = dense_.attributeSlotLimit();
    r.bindsActiveOnly = binding_ == AttributeBinding::ActiveTargets || targets_ > r.slotLimit;
    return r;
  }
  // One record per vertex and bound slot, fetched by the vertex stage.
  std::uint64_t modelBytesPerFrame(std::uint64_t, std::uint32_t) const override {
    return std::uint64_t(geometry().vertexCount) * dense_.attributeSlots().size() * 16;
  }

 private:
  GpuDevice device_;
  GpuMesh gpu_;
  AttributeBinding binding_;
  AttributeLayout layout_;
  mutable std::vector<AttributeSlot> variantSlots_;  // vertexInputVariants()' slot counts
  std::uint32_t targets_;
  DenseMorphTargets dense_;
  std::vector<float> weights_;
};

// The targets it binds: every target when they fit its slots (AllTargets), else the active ones.
double boundSlots(const MeshLoad& m, std::uint32_t slotLimit, AttributeBinding binding) {
  const bool all = binding == AttributeBinding::AllTargets && m.targets <= slotLimit;
  return all ? m.targets : std::min(m.activeTargets, slotLimit);
}

}  // namespace

MethodInfo denseAttributeMethod() {
  return {.name = "dense-attribute",
          .summary = "dense deltas as vertex attributes, summed in the vertex shader (the classic way)",
          .create = [](const MethodSetup& s) -> std::unique_ptr<MeshMorph> { return std::make_unique<DenseAttributeMorph>(s); },
          .needs = denseFeatures(),  // its read-back runs the dense compute pass
          .cost = {.role = AutoRole::Candidate, .terms = {true, false, true, true}, .slotsPerVertex = boundSlots}};
}

}  // namespace sparsemorph
