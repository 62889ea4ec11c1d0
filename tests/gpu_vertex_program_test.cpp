// A method that morphs in its own vertex stage (VertexInputs::Kind::Program) needs nothing from
// the renderer but its shader and descriptor set: a test method written here, outside the
// library, draws through MeshRenderer what the unmorphed draw of the moved mesh draws.
#include <cstring>
#include <memory>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gpu_test_support.h"
#include "offset_program.vert.spv.h"
#include "vulkan/gpu_buffer.h"
#include "vulkan/vk_objects.h"

namespace sparsemorph::test {
namespace {

// Moves the base by `offset` in its vertex shader (tests/shaders/offset_program.vert).
class OffsetMorph final : public MeshMorph {
 public:
  OffsetMorph(const GpuMesh& gpu, glm::vec3 offset)
      : MeshMorph(gpu.geometry()),
        gpu_(gpu),
        uniform_(gpu.device(), 16, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, vk::MemoryUse::PerFrame, "offset") {
    const glm::vec4 value(offset, 0.0f);
    std::memcpy(uniform_.mapped(), &value, sizeof value);
    const VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT,
                                               nullptr};
    layout_ = vk::createDescriptorSetLayout(gpu.device().device, {&binding, 1});
    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1};
    set_ = vk::allocateSingleSet(gpu.device().device, layout_.get(), {&size, 1});
    const VkDescriptorBufferInfo info{uniform_.get(), 0, VK_WHOLE_SIZE};
    const vk::DescriptorWrite write{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, {&info, 1}};
    vk::writeDescriptors(gpu.device(), set_.set, {&write, 1});
    program_ = {k_offset_program_vert_spv, layout_.get(), set_.set};
  }

  std::string_view name() const override { return "offset (test)"; }
  MorphStage stage() const override { return MorphStage::VertexShader; }
  void setWeights(std::span<const float>) override {}
  void record(VkCommandBuffer) const override {}
  VertexInputs vertexInputs() const override {
    VertexInputs in{VertexInputs::Kind::Program, gpu_.baseVertexBuffer()};
    in.program = &program_;
    return in;
  }
  std::vector<MorphVertex> readBack() override { return {}; }
  MethodReport report() const override { return {}; }
  std::uint64_t modelBytesPerFrame(std::uint64_t, std::uint32_t) const override { return 0; }

 private:
  GpuMesh gpu_;
  vk::GpuBuffer uniform_;
  vk::DescriptorSetLayout layout_;
  vk::SingleDescriptorSet set_;
  VertexProgram program_;
};

TEST_F(GpuTest, AMethodsOwnVertexStageDrawsThroughTheRenderer) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 3000, .targets = 2, .density = 0.2, .seed = 14});
  const glm::vec3 offset(0.35f, -0.2f, 0.1f);
  MorphMesh moved = mesh;
  for (glm::vec3& p : moved.positions) p += offset;
  const GpuMesh gpu(context().device(), mesh);
  const GpuMesh movedGpu(context().device(), moved);
  RenderSettings settings;
  settings.width = settings.height = 96;
  OffscreenRenderer renderer(context().device(), settings);
  Bounds framing;
  for (const glm::vec3& p : moved.positions) framing.add(p), framing.add(p - offset);

  OffsetMorph program(gpu, offset);
  const auto reference = createMorph("none", {moved, movedGpu});
  const DrawItem drawn{&program};
  const DrawItem expected{reference.get()};
  const Image a = renderer.render(std::span<const DrawItem>(&drawn, 1), framing);
  const Image b = renderer.render(std::span<const DrawItem>(&expected, 1), framing);
  EXPECT_TRUE(compareImages(a, b, {.threshold = 1.0f / 255.0f, .failFraction = 0.0}).pass);
  const auto rest = createMorph("none", {mesh, gpu});
  const DrawItem unmoved{rest.get()};
  EXPECT_FALSE(compareImages(a, renderer.render(std::span<const DrawItem>(&unmoved, 1), framing),
                             {.threshold = 1.0f / 255.0f, .failFraction = 0.01})
                   .pass)
      << "the offset must show";
}

TEST_F(GpuTest, AVertexProgramWithoutAShaderIsRefused) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 300, .targets = 1, .density = 0.5, .seed = 2});
  const GpuMesh gpu(context().device(), mesh);
  struct Broken final : MeshMorph {
    explicit Broken(const GpuMesh& g) : MeshMorph(g.geometry()), base(g.baseVertexBuffer()) {}
    std::string_view name() const override { return "broken"; }
    MorphStage stage() const override { return MorphStage::VertexShader; }
    void setWeights(std::span<const float>) override {}
    void record(VkCommandBuffer) const override {}
    VertexInputs vertexInputs() const override {
      VertexInputs in{VertexInputs::Kind::Program, base};
      in.program = &program;
      return in;
    }
    std::vector<MorphVertex> readBack() override { return {}; }
    MethodReport report() const override { return {}; }
    std::uint64_t modelBytesPerFrame(std::uint64_t, std::uint32_t) const override { return 0; }
    VkBuffer base;
    VertexProgram program;
  } broken(gpu);
  MeshRenderer renderer(context().device(), {.target = offscreenTargetFormat(context().device(), 1)});
  const DrawItem item{&broken};
  EXPECT_THAT([&] { renderer.prepare({&item, 1}); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("vertex program without a shader")));
}

}  // namespace
}  // namespace sparsemorph::test
