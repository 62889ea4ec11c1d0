// The `cpu` method: the sparse deltas accumulated on the host, written into a host-visible
// vertex buffer (cpu_morph.h).
#include "sparsemorph/methods/cpu/cpu_morph.h"
#include "sparsemorph/methods/morph_method.h"

namespace sparsemorph {
namespace {

constexpr MethodSetting kSettings[] = {{"threads", "an integer >= 0", "the worker threads; 0: one per core"}};

class CpuMorph final : public MeshMorph {
 public:
  explicit CpuMorph(const MethodSetup& s)
      : MeshMorph(s.gpu.geometry()), gpu_(s.gpu), cpu_(s.gpu.device(), s.mesh, unsigned(settingNumber(s.settings("cpu"), "cpu", "threads", 0.0, 0.0, 1024.0))) {}

  std::string_view name() const override { return "cpu"; }
  MorphStage stage() const override { return MorphStage::Host; }
  void setWeights(std::span<const float> weights) override { cpu_.setWeights(weights); }
  void record(VkCommandBuffer) const override {}  // the host wrote the vertices in setWeights()
  VertexInputs vertexInputs() const override { return {VertexInputs::Kind::Vertices, cpu_.outputVertexBuffer()}; }
  std::vector<MorphVertex> readBack() override { return cpu_.readOutput(); }
  MethodReport report() const override {
    MethodReport r;
    r.deviceBytes = cpu_.deviceBytes();
    r.hostBytes = cpu_.hostBytes();
    // Per active delta its index, deltas and sums; per vertex the base, the sums and the upload.
    r.traffic = {.fixedBytes = std::uint64_t(geometry().vertexCount) * 96, .perActiveDelta = 76};
    return r;
  }

 private:
  GpuMesh gpu_;  // the indices and uvs it draws
  CpuMorphTargets cpu_;
};

}  // namespace

MethodInfo cpuMethod() {
  return {.name = "cpu",
          .summary = "multi-threaded sparse accumulate on the CPU, then the upload",
          .create = [](const MethodSetup& s) -> std::unique_ptr<MeshMorph> { return std::make_unique<CpuMorph>(s); },
          .cost = {.role = AutoRole::Candidate, .terms = {true, true, true, false}},
          .settings = kSettings};
}

}  // namespace sparsemorph
