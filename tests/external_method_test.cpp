// Methods written outside the library, against the installed headers only (this executable links
// sparsemorph::sparsemorph and sees no engine/src header, CMakeLists.txt): one that morphs in its
// own vertex stage (VertexInputs::Kind::Program) draws through the renderer what the unmorphed
// draw of the moved mesh draws; one registered by name (registerMorphMethod) is created by name,
// drawn, posed in a scene, measured by the loop morphbench measures with, and picked or left out
// by auto as its cost says.
#include <cstring>
#include <memory>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gpu_test_support.h"
#include "offset_program.vert.spv.h"

namespace sparsemorph::test {
namespace {

// A descriptor set layout, pool and set in plain Vulkan: what an engine's method would make.
struct ProgramSet {
  VkDevice device = VK_NULL_HANDLE;
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
  ProgramSet(VkDevice d, VkBuffer uniform) : device(d) {
    const VkDescriptorSetLayoutBinding binding{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    layoutInfo.bindingCount = 1;
    layoutInfo.pBindings = &binding;
    checkVk(vkCreateDescriptorSetLayout(device, &layoutInfo, nullptr, &layout), "vkCreateDescriptorSetLayout");
    const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1};
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.maxSets = 1;
    poolInfo.poolSizeCount = 1;
    poolInfo.pPoolSizes = &size;
    checkVk(vkCreateDescriptorPool(device, &poolInfo, nullptr, &pool), "vkCreateDescriptorPool");
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = pool;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &layout;
    checkVk(vkAllocateDescriptorSets(device, &alloc, &set), "vkAllocateDescriptorSets");
    const VkDescriptorBufferInfo info{uniform, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet write{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    write.dstSet = set;
    write.descriptorCount = 1;
    write.descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    write.pBufferInfo = &info;
    vkUpdateDescriptorSets(device, 1, &write, 0, nullptr);
  }
  ~ProgramSet() {
    vkDestroyDescriptorPool(device, pool, nullptr);
    vkDestroyDescriptorSetLayout(device, layout, nullptr);
  }
  ProgramSet(const ProgramSet&) = delete;
  ProgramSet& operator=(const ProgramSet&) = delete;
};

// Moves the base by `offset` in its vertex shader (tests/shaders/offset_program.vert).
class OffsetMorph final : public MeshMorph {
 public:
  OffsetMorph(const GpuMesh& gpu, glm::vec3 offset)
      : MeshMorph(gpu.geometry()),
        gpu_(gpu),
        uniform_(gpu.device(), 16, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, "offset"),
        set_(gpu.device().device, uniform_.buffer()) {
    const glm::vec4 value(offset, 0.0f);
    uniform_.write(std::as_bytes(std::span(&value, 1)));
    program_ = {.spirv = k_offset_program_vert_spv, .setLayout = set_.layout, .set = set_.set};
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

 private:
  GpuMesh gpu_;
  HostBuffer uniform_;
  ProgramSet set_;
  VertexProgram program_;
};

// A method registered by name: the CPU reference evaluated in setWeights and written into a
// host-visible vertex buffer, drawn as plain vertices.
class HostReferenceMorph final : public MeshMorph {
 public:
  explicit HostReferenceMorph(const MethodSetup& s)
      : MeshMorph(s.gpu.geometry()),
        mesh_(s.mesh),
        vertices_(s.gpu.device(), std::uint64_t(s.mesh.vertexCount()) * sizeof(MorphVertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                  "host-reference vertices") {
    setWeights(std::vector<float>(mesh_.targetCount(), 0.0f));
  }
  std::string_view name() const override { return "host-reference"; }
  MorphStage stage() const override { return MorphStage::Host; }
  void setWeights(std::span<const float> weights) override {
    const ReferencePose pose = evaluateReference(mesh_, weights);
    pose_.resize(mesh_.vertexCount());
    for (std::size_t v = 0; v < pose_.size(); ++v) {
      for (int c = 0; c < 3; ++c) {
        pose_[v].position[c] = float(pose.positions[v][c]);
        pose_[v].normal[c] = float(pose.normals[v][c]);
      }
    }
    vertices_.write(std::as_bytes(std::span(pose_)));
  }
  void record(VkCommandBuffer) const override {}
  VertexInputs vertexInputs() const override { return {VertexInputs::Kind::Vertices, vertices_.buffer()}; }
  std::vector<MorphVertex> readBack() override { return pose_; }
  MethodReport report() const override {
    return {.deviceBytes = vertices_.size(), .traffic = {.fixedBytes = vertices_.size()}};
  }

 private:
  MorphMesh mesh_;
  HostBuffer vertices_;
  std::vector<MorphVertex> pose_;
};

void registerHostReference() {
  if (findMorphMethod("host-reference")) return;
  registerMorphMethod({.name = "host-reference",
                       .summary = "the CPU reference, uploaded (a test's method)",
                       .create = [](const MethodSetup& s) -> std::unique_ptr<MeshMorph> {
                         return std::make_unique<HostReferenceMorph>(s);
                       },
                       .cost = {.role = AutoRole::Candidate, .terms = {true, false, true, false}}});
}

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
      VkBuffer base;
    VertexProgram program;
  } broken(gpu);
  MeshRenderer renderer(context().device(), {.target = offscreenTargetFormat(context().device(), 1)});
  const DrawItem item{&broken};
  EXPECT_THAT([&] { renderer.prepare({&item, 1}); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("vertex program without a shader")));
}

TEST_F(GpuTest, ARegisteredMethodIsCreatedDrawnMeasuredAndWeighedByName) {
  registerHostReference();
  EXPECT_TRUE(isMorphMethodName("host-reference"));
  EXPECT_THAT(morphMethodNames(), ::testing::HasSubstr("host-reference"));  // every tool's --method list
  const auto again = [] {
    MethodInfo twice = *findMorphMethod("host-reference");
    registerMorphMethod(twice);
  };
  EXPECT_THAT(again, ::testing::ThrowsMessage<Error>(::testing::HasSubstr("exists already")));
  const auto reserved = [] {
    MethodInfo info;
    info.name = "auto";
    registerMorphMethod(info);
  };
  EXPECT_THAT(reserved, ::testing::ThrowsMessage<Error>(::testing::HasSubstr("cannot name")));

  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 6, .density = 0.2, .seed = 21});
  const std::vector<float> weights = makeRandomWeights(6, 3, 22);
  const GpuMesh gpu(context().device(), mesh);
  const auto mine = createMorph("host-reference", {mesh, gpu});
  const auto cpu = createMorph("cpu", {mesh, gpu});
  for (MeshMorph* m : {mine.get(), cpu.get()}) m->setWeights(weights);
  const std::vector<MorphVertex> posed = mine->readBack();
  const ReferencePose reference = evaluateReference(mesh, weights);
  for (std::size_t v = 0; v < posed.size(); v += 97) {
    ASSERT_NEAR(posed[v].position[0], reference.positions[v][0], 1e-5);
  }

  // Drawn by the renderer: what the cpu method draws for the same weights.
  RenderSettings settings;
  settings.width = settings.height = 96;
  OffscreenRenderer renderer(context().device(), settings);
  const Bounds framing = conservativeBounds(mesh, weights);
  const DrawItem a{mine.get()}, b{cpu.get()};
  EXPECT_TRUE(compareImages(renderer.render({&a, 1}, framing), renderer.render({&b, 1}, framing)).pass);

  // Measured by morphbench's loop, interleaved with the floor.
  const auto none = createMorph("none", {mesh, gpu});
  std::vector<RoundCandidate> candidates{{{none.get()}, {DrawItem{none.get()}}}, {{mine.get()}, {DrawItem{mine.get()}}}};
  const auto samples = measureInterleavedRounds(
      renderer, candidates, framing,
      {.warmup = 1, .rounds = 5, .weights = [&](std::uint32_t, std::size_t) { return std::span<const float>(weights); }});
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[1].rounds.size(), 5u);
  EXPECT_TRUE(samples[1].rounds[0].morphOnHost);
  EXPECT_GT(median(std::vector<double>{samples[1].rounds[0].wallMs(), samples[1].rounds[4].wallMs()}), 0.0);

  // Weighed by auto: picked where its cost model says it is the cheapest, left out where not.
  CostModel model;
  model.methods["sparse"] = {.fixedMs = 0.5};
  model.methods["host-reference"] = {.fixedMs = 0.1};
  const MethodSetup setup{mesh, gpu, {.costModel = &model}, weights};
  EXPECT_EQ(resolveMorphMethod("auto", {&setup, 1}), "host-reference");
  EXPECT_EQ(createMorph("auto", setup)->name(), "host-reference");
  model.methods["host-reference"] = {.fixedMs = 5.0};
  EXPECT_EQ(resolveMorphMethod("auto", {&setup, 1}), "sparse");

  // A scene takes it by name.
  MorphAsset asset;
  AssetMesh assetMesh;
  assetMesh.targetNames = {"a", "b", "c", "d", "e", "f"};
  assetMesh.defaultWeights = weights;
  assetMesh.primitives.push_back({.geometry = mesh});
  asset.meshes.push_back(std::move(assetMesh));
  PosedScene scene(context().device(), asset, {.method = "host-reference"});
  EXPECT_EQ(scene.method(), "host-reference");
  EXPECT_EQ(scene.drawItems()[0].morph->name(), "host-reference");
}

}  // namespace
}  // namespace sparsemorph::test
