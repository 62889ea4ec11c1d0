// The `none` method: the base drawn as it is, the floor every morph cost is measured from.
#include <cstring>

#include "morph/weights_check.h"
#include "sparsemorph/methods/morph_method.h"

namespace sparsemorph {
namespace {

class NoneMorph final : public MeshMorph {
 public:
  explicit NoneMorph(const MethodSetup& s)
      : MeshMorph(s.gpu.geometry()), gpu_(s.gpu), targets_(s.mesh.targetCount()) {
    name_ = s.mesh.name.empty() ? std::string("mesh") : s.mesh.name;
    vertices_.resize(s.mesh.vertexCount());
    for (std::uint32_t v = 0; v < s.mesh.vertexCount(); ++v) {
      std::memcpy(vertices_[v].position, &s.mesh.positions[v], sizeof vertices_[v].position);
      std::memcpy(vertices_[v].normal, &s.mesh.normals[v], sizeof vertices_[v].normal);
    }
  }

  std::string_view name() const override { return "none"; }
  MorphStage stage() const override { return MorphStage::Nothing; }
  void setWeights(std::span<const float> weights) override {
    detail::checkWeights(name_ + ": setWeights", targets_, weights, [](std::size_t i) { return std::to_string(i); });
  }
  void record(VkCommandBuffer) const override {}
  VertexInputs vertexInputs() const override { return {VertexInputs::Kind::Vertices, gpu_.baseVertexBuffer()}; }
  std::vector<MorphVertex> readBack() override { return vertices_; }
  MethodReport report() const override { return {}; }

 private:
  GpuMesh gpu_;
  std::size_t targets_;
  std::string name_;
  std::vector<MorphVertex> vertices_;
};

}  // namespace

MethodInfo noneMethod() {
  return {.name = "none",
          .summary = "the base mesh drawn unmorphed (the benchmark's floor)",
          .create = [](const MethodSetup& s) -> std::unique_ptr<MeshMorph> { return std::make_unique<NoneMorph>(s); },
          .cost = {.role = AutoRole::Floor}};
}

}  // namespace sparsemorph
