// The `dense-compute` method: dense per-target records, a compute pass over every vertex.
#include "dense_interface.h"
#include "sparsemorph/methods/dense_compute/dense_morph.h"
#include "vulkan/gpu_buffer.h"

namespace sparsemorph {
namespace {

class DenseComputeMorph final : public MeshMorph {
 public:
  explicit DenseComputeMorph(const MethodSetup& s)
      : MeshMorph(s.gpu.geometry()), device_(s.gpu.device()), gpu_(s.gpu), dense_(s.gpu, s.mesh) {}

  std::string_view name() const override { return "dense-compute"; }
  MorphStage stage() const override { return MorphStage::Compute; }
  void setWeights(std::span<const float> weights) override { dense_.setWeights(weights); }
  void record(VkCommandBuffer cmd) const override { dense_.recordCompute(cmd); }
  VertexInputs vertexInputs() const override { return {VertexInputs::Kind::Vertices, dense_.outputVertexBuffer()}; }
  std::vector<MorphVertex> readBack() override {
    vk::submitOneShot(device_, [&](VkCommandBuffer cmd) { dense_.recordCompute(cmd); });
    return dense_.readOutput();
  }
  MethodReport report() const override {
    MethodReport r;
    r.deviceBytes = dense_.deviceBytes();
    // One record per vertex and active target, the base read and the output written.
    const std::uint64_t vertices = geometry().vertexCount;
    r.traffic = {.fixedBytes = vertices * 48, .perActiveTarget = vertices * 16};
    return r;
  }

 private:
  GpuDevice device_;
  GpuMesh gpu_;  // the base it reads, the indices and uvs it draws
  DenseMorphTargets dense_;
};

}  // namespace

MethodInfo denseComputeMethod() {
  return {.name = "dense-compute",
          .summary = "dense per-target deltas, one compute pass over every vertex",
          .create = [](const MethodSetup& s) -> std::unique_ptr<MeshMorph> { return std::make_unique<DenseComputeMorph>(s); },
          .needs = denseFeatures(),
          .storageBuffersPerStage = 2 + SM_DENSE_FEW_SEGMENTS,  // its compute pass at the least (dense_morph.cpp)
          .cost = {.role = AutoRole::Candidate,
                   .terms = {true, false, true, true},
                   // one record per vertex and active target
                   .slotsPerVertex = [](const MeshLoad& m, std::uint32_t, const MethodSettings&) {
                     return double(m.activeTargets);
                   }}};
}

}  // namespace sparsemorph
