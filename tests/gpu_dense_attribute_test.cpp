// The dense-attribute baseline in the renderer: every target bound or only the active ones, the
// classic layout (two snorm16 attributes a target) and the packed one (one uvec4), the slot limit
// and what did not fit, and dense storage refused up front where it cannot be bound.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dense_interface.h"
#include "gpu_test_support.h"

namespace sparsemorph::test {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

TEST_F(GpuTest, DenseAttributeBindsEveryTargetOrOnlyTheActiveOnes) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 3000, .targets = 6, .density = 0.1, .seed = 9});
  const std::vector<float> w = {0.0f, 0.5f, 0.0f, -1.0f, 0.0f, 0.0f};
  const GpuMesh gpu(context().device(), mesh);
  DenseMorphTargets all(gpu, mesh);
  all.setWeights(w);
  ASSERT_EQ(all.attributeSlots().size(), 6u);  // the classic renderer: every target, in order
  EXPECT_EQ(all.attributeSlots()[3].target, 3u);
  EXPECT_EQ(all.attributeSlots()[0].positionScale, 0.0f);
  DenseMorphTargets active(gpu, mesh, {.binding = AttributeBinding::ActiveTargets});
  active.setWeights(w);
  ASSERT_EQ(active.attributeSlots().size(), 2u);
  EXPECT_EQ(active.attributeSlots()[0].target, 3u);  // largest |w| first
  EXPECT_EQ(active.activeCount(), 2u);
  // Both bindings draw the same pose.
  RenderSettings settings;
  settings.width = settings.height = 96;
  OffscreenRenderer renderer(context().device(), settings);
  const Bounds framing = conservativeBounds(mesh, w);
  const auto allMorph = createMorph("dense-attribute", {mesh, gpu});
  const auto activeMorph =
      createMorph("dense-attribute:binding=active", {mesh, gpu});
  allMorph->setWeights(w);
  activeMorph->setWeights(w);
  EXPECT_EQ(allMorph->report().detail("bound targets"), 6.0);
  EXPECT_EQ(activeMorph->report().detail("bound targets"), 2.0);
  DrawItem item{allMorph.get(), glm::mat4(1.0f), glm::vec4(0.8f), nullptr};
  const Image a = renderer.render(std::span<const DrawItem>(&item, 1), framing);
  item.morph = activeMorph.get();
  const Image b = renderer.render(std::span<const DrawItem>(&item, 1), framing);
  EXPECT_TRUE(compareImages(a, b, {.threshold = 1.0f / 255.0f, .failFraction = 0.001}).pass);
}

// The packed layout (one uvec4 attribute a target, unpacked in the shader) draws what the classic
// one (two snorm16 attributes) draws, with every slot count it binds, and differs from the base.
TEST_F(GpuTest, DenseAttributePackedLayoutDrawsWhatTheClassicOneDraws) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 4000, .targets = 14, .density = 0.2, .seed = 12});
  const GpuMesh gpu(context().device(), mesh);
  RenderSettings settings;
  settings.width = settings.height = 96;
  OffscreenRenderer renderer(context().device(), settings);
  for (const std::uint32_t active : {1u, 7u, 14u}) {
    SCOPED_TRACE(std::to_string(active) + " bound");
    const std::vector<float> w = makeRandomWeights(14, active, 60 + active, -1.2f, 1.8f);
    const Bounds framing = conservativeBounds(mesh, w);
    const MethodOptions classicOptions{.settings = {{"dense-attribute", {{"binding", "active"}}}}};
    const MethodOptions packedOptions{.settings = {{"dense-attribute", {{"binding", "active"}, {"layout", "packed"}}}}};
    const auto classic = createMorph("dense-attribute", {mesh, gpu, classicOptions});
    const auto packed = createMorph("dense-attribute", {mesh, gpu, packedOptions});
    const auto none = createMorph("none", {mesh, gpu});
    for (MeshMorph* m : {classic.get(), packed.get(), none.get()}) m->setWeights(w);
    // Packed: one uvec4 attribute a bound slot; classic: two snorm16 attributes.
    // As many as the device's vertex attributes leave slots for (14 on lavapipe, fewer elsewhere).
    const std::uint32_t packedBound = std::min(active, packed->report().slotLimit);
    const std::uint32_t classicBound = std::min(active, classic->report().slotLimit);
    ASSERT_EQ(packed->vertexInputs().kind, VertexInputs::Kind::Program);
    EXPECT_EQ(packed->vertexInputs().program->attributes.size(), packedBound);
    EXPECT_EQ(classic->vertexInputs().program->attributes.size(), 2 * classicBound);
    EXPECT_EQ(packed->report().detail("bound targets"), double(packedBound));
    if (packedBound < active || classicBound < active) continue;  // they drop different targets
    DrawItem item{classic.get(), glm::mat4(1.0f), glm::vec4(0.8f), nullptr};
    const Image a = renderer.render(std::span<const DrawItem>(&item, 1), framing);
    item.morph = packed.get();
    const Image b = renderer.render(std::span<const DrawItem>(&item, 1), framing);
    item.morph = none.get();
    const Image base = renderer.render(std::span<const DrawItem>(&item, 1), framing);
    const CompareSettings close{.threshold = 1.0f / 255.0f, .failFraction = 0.0};
    EXPECT_TRUE(compareImages(b, a, close).pass) << compareImages(b, a, close).summary;
    EXPECT_FALSE(compareImages(base, a, close).pass) << "the pose moves pixels";
  }
}

// A target that moves nothing (a viseme on an eye mesh) is never bound or listed as active: the
// baseline fetches only what moves, and draws the same pose.
TEST_F(GpuTest, DenseBaselinesSkipTargetsThatMoveNothing) {
  MorphMesh mesh = makeProceduralMesh({.vertices = 3000, .targets = 6, .density = 0.1, .seed = 9});
  mesh.targets[2].deltas.clear();
  const std::vector<float> w = {0.0f, 0.5f, 1.0f, -1.0f, 0.0f, 0.0f};
  const GpuMesh gpu(context().device(), mesh);
  DenseMorphTargets active(gpu, mesh, {.binding = AttributeBinding::ActiveTargets});
  active.setWeights(w);
  ASSERT_EQ(active.attributeSlots().size(), 2u);
  EXPECT_EQ(active.activeCount(), 2u);
  for (const AttributeSlot& slot : active.attributeSlots()) EXPECT_NE(slot.target, 2u);
  const auto morph = createMorph("dense-attribute:binding=active", {mesh, gpu});
  morph->setWeights(w);
  expectWithinBound(mesh, w, morph->readBack(), "dense-attribute");
}

TEST_F(GpuTest, DenseAttributeKeepsTheLargestWeightsAndSaysHowManyDidNotFit) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 3000, .targets = 20, .density = 0.1, .seed = 9});
  const GpuMesh gpu(context().device(), mesh);
  DenseMorphTargets dense(gpu, mesh);
  std::vector<float> w(20);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = (i % 2 ? -1.0f : 1.0f) * static_cast<float>(i + 1) / 20.0f;
  dense.setWeights(w);
  // The slots the device's vertex attributes leave (lavapipe's 32: all 14 the shaders have).
  const std::uint32_t limit = dense.attributeSlotLimit();
  ASSERT_GT(limit, 0u);
  EXPECT_LE(limit, static_cast<std::uint32_t>(kDenseAttributeSlots));
  EXPECT_EQ(dense.droppedTargets(), 20u - limit);
  const auto slots = dense.attributeSlots();
  ASSERT_EQ(slots.size(), static_cast<std::size_t>(limit));
  EXPECT_EQ(slots[0].target, 19u);  // |w| = 1 first
  EXPECT_EQ(slots.back().target, 20u - limit);
  ASSERT_NE(findMorphMethod("dense-attribute"), nullptr);
  EXPECT_EQ(findMorphMethod("dense-attribute")->name, "dense-attribute");
  EXPECT_EQ(findMorphMethod("magic"), nullptr);
}

// The packed layout takes one attribute a slot, the classic two: on a device with few vertex
// attributes (16 in the spec's minimum: 6 classic slots, 12 packed) the packed one binds more.
TEST_F(GpuTest, DenseAttributePackedLayoutBindsTheSlotsItsAttributesLeave) {
  const VkPhysicalDeviceLimits& limits = context().info().properties.limits;
  const auto leave = [&](std::uint32_t per) {
    return std::min<std::uint32_t>({kDenseAttributeSlots, (limits.maxVertexInputAttributes - SM_DENSE_ATTRIBUTE_FIRST_LOCATION) / per,
                                    limits.maxVertexInputBindings - SM_DENSE_ATTRIBUTE_FIRST_BINDING});
  };
  EXPECT_EQ(denseAttributeSlots(context().device(), 2), leave(2));
  EXPECT_EQ(denseAttributeSlots(context().device(), 1), leave(1));
  const MorphMesh mesh = makeProceduralMesh({.vertices = 800, .targets = 16, .density = 0.2, .seed = 3});
  const GpuMesh gpu(context().device(), mesh);
  for (const char* layout : {"classic", "packed"}) {
    SCOPED_TRACE(layout);
    const MethodOptions options{.settings = {{"dense-attribute", {{"layout", layout}}}}};
    std::unique_ptr<MeshMorph> morph;
    SKIP_IF_THE_PROFILE_REFUSES(morph = createMorph("dense-attribute", {mesh, gpu, options}));
    morph->setWeights(std::vector<float>(16, 0.5f));
    context().submitAndWait([&](VkCommandBuffer cmd) { morph->record(cmd); });
    EXPECT_EQ(morph->report().slotLimit, leave(std::string(layout) == "packed" ? 1 : 2));
  }
}

TEST_F(GpuTest, DenseStorageBeyondItsBindingsIsRefusedUpFront) {
  // 70 targets x 1M vertices x 16 bytes = 1.12 GB: more than 8 bindings of 128 MiB on lavapipe.
  const VkDeviceSize range = context().properties().limits.maxStorageBufferRange;
  if (range * SM_DENSE_MAX_SEGMENTS >= 70ull * 1000000 * 16) {
    GTEST_SKIP() << "the device's " << SM_DENSE_MAX_SEGMENTS << " bindings of " << range << " bytes hold 1.12 GB";
  }
  const MorphMesh mesh = makeProceduralMesh({.vertices = 1000000, .targets = 70, .density = 0.0001, .seed = 3,
                                             .normalDeltas = false});
  const auto refused = AllOf(HasSubstr("dense storage of 70 targets x 1000000 vertices needs"),
                             HasSubstr("the dense baselines cannot run this workload"));
  EXPECT_THAT(DenseMorphTargets::refusal(context().device(), mesh), refused);
  const GpuMesh gpu(context().device(), mesh);
  EXPECT_THAT([&] { DenseMorphTargets dense(gpu, mesh); }, ::testing::ThrowsMessage<Error>(refused));
  // Six targets fit (in one binding).
  MorphMesh six = mesh;
  six.targets.resize(6);
  EXPECT_EQ(DenseMorphTargets::refusal(context().device(), six), "");
}

}  // namespace
}  // namespace sparsemorph::test
