// MorphBatch (morph/morph_batch.h): many members, one compaction and one accumulate dispatch,
// each member's results bit-identical to evaluating it alone; and the method layer's groups.
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/methods/sparse/morph_batch.h>
#include <sparsemorph/morph/procedural_mesh.h>

#include "gpu_test_support.h"
#include "sparse_inspection.h"
#include "sparsemorph/error.h"

namespace sparsemorph::test {
namespace {

using ::testing::HasSubstr;

bool sameBits(const std::vector<MorphVertex>& a, const std::vector<MorphVertex>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(MorphVertex)) == 0;
}

bool sameBits(const std::vector<glm::vec4>& a, const std::vector<glm::vec4>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec4)) == 0);
}

struct Meshes {
  MorphMesh plain = makeProceduralMesh({.vertices = 3001, .targets = 12, .density = 0.1, .seed = 3});
  MorphMesh tangents = makeProceduralMesh({.vertices = 1500, .targets = 7, .density = 0.3, .seed = 4, .tangents = true});
  MorphMesh still = makeProceduralMesh({.vertices = 200, .targets = 3, .density = 0.1, .seed = 5, .normalDeltas = false});
  Meshes() {
    for (auto& t : still.targets) {  // targets with no delta at all: never active
      for (auto& d : t.deltas) d.position = d.normal = glm::vec3(0.0f);
    }
  }
};

// A crowd of one mesh mixed with a tangent mesh and a mesh with nothing to move, evaluated twice
// in a row (the range counter starts the second at zero): every member equals its own instance.
TEST_F(GpuTest, EveryBatchMemberEqualsItsInstanceBitForBit) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const Meshes m;
  // Spill: at most 3 workgroups per dispatch row, so the batch's dispatch takes several rows.
  const MorphEvaluator plain(context().device(), m.plain, {.maxWorkgroupsX = 3});
  const MorphEvaluator tangents(context().device(), m.tangents);
  const MorphEvaluator still(context().device(), m.still);
  const std::vector<const MorphEvaluator*> members = {&plain, &tangents, &plain, &still, &plain};
  const std::vector<const MorphMesh*> meshes = {&m.plain, &m.tangents, &m.plain, &m.still, &m.plain};
  MorphBatch batch(context().device(), members);
  ASSERT_EQ(batch.memberCount(), 5u);
  EXPECT_EQ(batch.vertexCount(1), 1500u);
  EXPECT_EQ(batch.accumulatorStride(1), 3u);
  for (std::uint32_t i = 0; i < 5; ++i) {
    EXPECT_EQ(batch.accumulatorOffset(i) % 256, 0u);
    EXPECT_EQ(batch.stateOffset(i) % 256, 0u);
  }

  for (std::uint64_t round = 0; round < 2; ++round) {
    std::vector<std::vector<float>> weights;
    for (std::uint32_t i = 0; i < 5; ++i) {
      const std::uint32_t targets = meshes[i]->targetCount();
      weights.push_back(i == 4 && round == 1 ? std::vector<float>(targets, 0.0f)  // an idle member among busy ones
                                             : makeRandomWeights(targets, std::min(targets, 3u + i), 10 * round + i, -1.5f, 2.0f));
      batch.setWeights(i, weights.back());
    }
    EXPECT_FALSE(batch.idle());
    EXPECT_EQ(batch.idle(4), round == 1);
    EXPECT_TRUE(batch.idle(3)) << "its targets hold no delta";
    context().submitAndWait([&](VkCommandBuffer cmd) { batch.record(cmd, {.finalize = true}); });

    for (std::uint32_t i = 0; i < 5; ++i) {
      SCOPED_TRACE("round " + std::to_string(round) + ", member " + std::to_string(i));
      MorphInstance alone = members[i]->createInstance();
      alone.setWeights(weights[i]);
      evaluate(alone);
      expectMatchesReference(*meshes[i], alone, weights[i]);
      EXPECT_EQ(SparseInspection::readAccumulator(batch, i), SparseInspection::readAccumulator(alone));
      EXPECT_TRUE(sameBits(batch.readOutput(i), alone.readOutput()));
      EXPECT_TRUE(sameBits(batch.readOutputTangents(i), alone.readOutputTangents()));
      const MorphStateInfo a = SparseInspection::readState(batch, i), b = SparseInspection::readState(alone);
      EXPECT_EQ(a.activeCount, b.activeCount);
      EXPECT_EQ(a.activeDeltaCount, b.activeDeltaCount);
      EXPECT_EQ(a.workgroupCount, b.workgroupCount);
      EXPECT_EQ(a.positionUnit, b.positionUnit);
      EXPECT_EQ(a.normalUnit, b.normalUnit);
      EXPECT_EQ(a.tangentUnit, b.tangentUnit);
    }
  }
}

// Several meshes' records are copied into one texel view where they fit one segment, and read
// from their storage-buffer segments where they do not: the same bits either way, and the same as
// each instance alone (which reads its own single segment's texels).
TEST_F(GpuTest, BatchRecordsInOneViewOrInStorageSegmentsGiveTheSameBits) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const Meshes m;
  const MorphEvaluator plain(context().device(), m.plain);
  const VkDeviceSize tight = 128 << 10;  // holds each mesh's records, not both
  const MorphEvaluator tangents(context().device(), m.tangents, {.maxSegmentBytes = tight});
  const MorphEvaluator roomy(context().device(), m.tangents);
  ASSERT_EQ(tangents.memory().segments, 1u);
  const VkDeviceSize both = (plain.memory().deltaBytes + 31) / 32 * 32 + tangents.memory().deltaBytes;
  ASSERT_GT(both, tight);
  const std::vector<const MorphEvaluator*> split = {&plain, &tangents}, merged = {&plain, &roomy};
  std::unique_ptr<MorphBatch> split2;  // two segments: the 8-segment array's 11 storage buffers, refused under 4
  SKIP_IF_THE_PROFILE_REFUSES(split2 = std::make_unique<MorphBatch>(context().device(), split));
  MorphBatch& a = *split2;
  MorphBatch b(context().device(), merged);
  EXPECT_EQ(b.deviceBytes() - a.deviceBytes(), both) << "the merged copy";
  const auto w0 = makeRandomWeights(12, 6, 1, -1.5f, 2.0f), w1 = makeRandomWeights(7, 5, 2, -1.0f, 1.5f);
  for (MorphBatch* batch : {&a, &b}) {
    batch->setWeights(0, w0);
    batch->setWeights(1, w1);
    context().submitAndWait([&](VkCommandBuffer cmd) { batch->record(cmd, {.finalize = true}); });
  }
  MorphInstance alone0 = plain.createInstance(), alone1 = tangents.createInstance();
  alone0.setWeights(w0);
  alone1.setWeights(w1);
  evaluate(alone0);
  evaluate(alone1);
  expectMatchesReference(m.plain, alone0, w0);
  expectMatchesReference(m.tangents, alone1, w1);
  for (MorphBatch* batch : {&a, &b}) {
    EXPECT_EQ(SparseInspection::readAccumulator(*batch, 0), SparseInspection::readAccumulator(alone0));
    EXPECT_EQ(SparseInspection::readAccumulator(*batch, 1), SparseInspection::readAccumulator(alone1));
    EXPECT_TRUE(sameBits(batch->readOutputTangents(1), alone1.readOutputTangents()));
  }
}

// Weights written through the mapping reach the batch; a member left at zero adds nothing.
TEST_F(GpuTest, BatchMembersTakeMappedWeightsAndStayIndependent) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const MorphMesh mesh = makeProceduralMesh({.vertices = 800, .targets = 4, .density = 0.5, .seed = 8});
  const MorphEvaluator evaluator(context().device(), mesh);
  const std::vector<const MorphEvaluator*> members(3, &evaluator);
  MorphBatch batch(context().device(), members);
  EXPECT_TRUE(batch.idle());
  const std::span<float> w = batch.mappedWeights(1);
  ASSERT_EQ(w.size(), 4u);
  w[2] = 0.75f;
  EXPECT_FALSE(batch.idle(1));
  context().submitAndWait([&](VkCommandBuffer cmd) { batch.record(cmd); });
  for (std::uint32_t i : {0u, 2u}) {
    for (std::uint64_t sum : SparseInspection::readAccumulator(batch, i)) ASSERT_EQ(sum, 0u) << "member " << i;
  }
  MorphInstance alone = evaluator.createInstance();
  alone.setWeights(std::vector<float>{0.0f, 0.0f, 0.75f, 0.0f});
  evaluate(alone);
  EXPECT_EQ(SparseInspection::readAccumulator(batch, 1), SparseInspection::readAccumulator(alone));
  EXPECT_EQ(SparseInspection::readState(batch, 1).activeCount, 1u);
  EXPECT_EQ(SparseInspection::readState(batch, 0).activeCount, 0u);
}

TEST_F(GpuTest, BatchRefusesWhatItCannotHoldWithClearErrors) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 600, .targets = 8, .density = 0.5, .seed = 9});
  const MorphEvaluator evaluator(context().device(), mesh);
  const auto refuses = [&](std::span<const MorphEvaluator* const> members, const char* what) {
    EXPECT_THAT([&] { MorphBatch(context().device(), members); }, ::testing::ThrowsMessage<Error>(HasSubstr(what)));
  };
  refuses({}, "no members");
  const MorphEvaluator* none = nullptr;
  refuses({&none, 1}, "null evaluator");
  // Two meshes of 8 segments each (tiny segments): more delta bindings than one batch has.
  const MorphEvaluator split1(context().device(), mesh, {.maxSegmentBytes = 4800});
  const MorphEvaluator split2(context().device(), mesh, {.maxSegmentBytes = 4800});
  ASSERT_GT(split1.memory().segments, 4u);
  const std::vector<const MorphEvaluator*> many = {&split1, &split2};
  refuses(many, "split it into several batches");

  const std::vector<const MorphEvaluator*> two = {&evaluator, &evaluator};
  MorphBatch batch(context().device(), two);
  EXPECT_THAT([&] { batch.setWeights(2, std::vector<float>(8, 0.0f)); },
              ::testing::ThrowsMessage<Error>(HasSubstr("member 2 of 2")));
  EXPECT_THAT([&] { batch.setWeights(1, std::vector<float>(7, 0.0f)); },
              ::testing::ThrowsMessage<Error>(HasSubstr("setWeights")));
  EXPECT_THAT([&] { SparseInspection::readState(batch, 5); }, ::testing::ThrowsMessage<Error>(HasSubstr("member 5 of 2")));

  // createMorphs splits what one batch cannot hold instead of failing.
  const GpuMesh g1(context().device(), mesh), g2(context().device(), mesh);
  const MethodOptions tiny{.settings = {{"sparse", {{"segment-bytes", "4800"}}}}};
  const std::vector<MethodSetup> setups = {{mesh, g1, tiny}, {mesh, g2, tiny}, {mesh, g2, tiny}};
  const auto morphs = createMorphs("sparse", setups);
  ASSERT_EQ(morphs.size(), 3u);
  EXPECT_NE(morphs[0]->passGroup(), morphs[1]->passGroup());
  EXPECT_EQ(morphs[1]->passGroup(), morphs[2]->passGroup()) << "another instance of split2 needs no new binding";
}

// The method layer: morphs made together share one batch and render exactly what morphs made
// one by one render, fused and finalized.
TEST_F(GpuTest, MorphsMadeTogetherRenderWhatMorphsMadeAloneRender) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 6, .density = 0.3, .seed = 12});
  const GpuMesh gpu(context().device(), mesh);
  RenderSettings settings;
  settings.width = settings.height = 96;
  OffscreenRenderer renderer(context().device(), settings);
  for (const bool fused : {true, false}) {
    SCOPED_TRACE(fused ? "fused" : "finalized");
    const MethodSetup setup{mesh, gpu, {.settings = {{"sparse", {{"path", fused ? "fused" : "finalized"}}}}}};
    const std::vector<MethodSetup> setups(3, setup);
    const auto together = createMorphs("sparse", setups);
    std::vector<std::unique_ptr<MeshMorph>> alone;
    for (const MethodSetup& s : setups) alone.push_back(createMorph("sparse", s));
    ASSERT_EQ(together.size(), 3u);
    EXPECT_EQ(together[0]->passGroup(), together[2]->passGroup());
    EXPECT_NE(alone[0]->passGroup(), alone[1]->passGroup());
    Bounds framing;
    std::vector<DrawItem> a, b;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::vector<float> w = i == 1 ? std::vector<float>(6, 0.0f) : makeRandomWeights(6, 2 + i, 30 + i, -1.0f, 1.5f);
      together[i]->setWeights(w);
      alone[i]->setWeights(w);
      const glm::mat4 world = glm::translate(glm::mat4(1.0f), glm::vec3(2.5f * float(i), 0.0f, 0.0f));
      framing.add(conservativeBounds(mesh, w).transformed(world));
      a.push_back({together[i].get(), world});
      b.push_back({alone[i].get(), world});
    }
    const Image batched = renderer.render(a, framing);
    const Image separate = renderer.render(b, framing);
    EXPECT_EQ(batched.rgba, separate.rgba);
    EXPECT_TRUE(sameBits(together[2]->readBack(), alone[2]->readBack()));
  }
}

// A batch drawn only fused needs no finalized vertices: made without them it allocates 24 bytes a
// vertex a member (and 16 for tangents) less, refuses to finalize, and sums what one with them
// sums. The `sparse` method's fused morphs are made so; their read-back finalizes a batch of the
// member alone, and gives what the finalized path gives, mapped weights included.
TEST_F(GpuTest, ABatchDrawnFusedHoldsNoFinalizedVertices) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const MorphMesh mesh = makeProceduralMesh({.vertices = 3000, .targets = 8, .density = 0.2, .seed = 14});
  const MorphMesh tangents = makeProceduralMesh({.vertices = 1000, .targets = 4, .density = 0.3, .seed = 15, .tangents = true});
  const MorphEvaluator a(context().device(), mesh), b(context().device(), tangents);
  const std::vector<const MorphEvaluator*> members = {&a, &b, &a};
  MorphBatch with(context().device(), members);
  MorphBatch without(context().device(), members, {.finalizedOutput = false});
  const auto region = [](VkDeviceSize bytes) { return (bytes + 255) / 256 * 256; };
  EXPECT_EQ(with.deviceBytes() - without.deviceBytes(),
            2 * region(3000 * sizeof(MorphVertex)) + region(1000 * sizeof(MorphVertex)) + region(1000 * 16) - 16 - 16);
  EXPECT_EQ(without.outputVertexBuffer(), VkBuffer(VK_NULL_HANDLE));
  for (std::uint32_t m = 0; m < 3; ++m) {
    const auto w = makeRandomWeights(with.targetCount(m), 3, 60 + m, -1.0f, 2.0f);
    with.setWeights(m, w);
    without.setWeights(m, w);
  }
  context().submitAndWait([&](VkCommandBuffer cmd) {
    with.record(cmd, {.finalize = false});
    without.record(cmd, {.finalize = false});
  });
  for (std::uint32_t m = 0; m < 3; ++m) {
    EXPECT_EQ(SparseInspection::readAccumulator(with, m), SparseInspection::readAccumulator(without, m));
  }
  EXPECT_THAT([&] { context().submitAndWait([&](VkCommandBuffer cmd) { without.record(cmd); }); },
              ::testing::ThrowsMessage<Error>(HasSubstr("without finalized output")));
  EXPECT_THAT([&] { without.readOutput(0); }, ::testing::ThrowsMessage<Error>(HasSubstr("without finalized output")));

  const GpuMesh gpu(context().device(), mesh);
  const auto fused = createMorph("sparse", {mesh, gpu});
  const auto finalized = createMorph("sparse:path=finalized", {mesh, gpu});
  EXPECT_EQ(finalized->report().deviceBytes - fused->report().deviceBytes, region(3000 * sizeof(MorphVertex)) - 16);
  const auto w = makeRandomWeights(8, 4, 70, -1.0f, 2.0f);
  fused->setWeights(w);
  finalized->setWeights(w);
  EXPECT_TRUE(sameBits(fused->readBack(), finalized->readBack()));
  std::span<float> mapped = fused->mappedWeights();
  std::fill(mapped.begin(), mapped.end(), 0.0f);
  mapped[3] = 1.25f;
  std::vector<float> one(8, 0.0f);
  one[3] = 1.25f;
  finalized->setWeights(one);
  EXPECT_TRUE(sameBits(fused->readBack(), finalized->readBack())) << "the mapped weights as they are";
}

}  // namespace
}  // namespace sparsemorph::test
