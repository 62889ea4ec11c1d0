// Packed records on the device (shaders/methods/sparse/packed_records.glsl): the accumulate pass
// decodes them into the very sums the 16-byte records give, bit for bit, on the bundled head, on
// sparse records beside dense rows (the dense pass and the sparse workgroups), over several
// storage segments, with the dispatch spilling into y, and in a batch beside plain and tangent
// members; in less memory; by default where plain records would not fit the bindings. The
// setting is checked.
#include <cstring>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/assets/load_asset.h>

#include "gpu_test_support.h"
#include "sparse_inspection.h"

namespace sparsemorph::test {
namespace {

MorphMesh headMesh() {
  const auto path = std::filesystem::path(SPARSEMORPH_SOURCE_DIR) / "assets" / "head" / "head.glb";
  return loadGltf(path).meshes.at(0).primitives.at(0).geometry;
}

MorphMesh mixedMesh(std::uint64_t seed, bool tangents = false) {
  return makeProceduralMesh(
      {.vertices = 4000, .targets = 24, .density = 0.02, .densityMax = 0.6, .seed = seed, .tangents = tangents});
}

// Poses from one active target to all of them, weights beyond [0, 1].
std::vector<std::vector<float>> posesOf(const MorphMesh& mesh) {
  std::vector<std::vector<float>> poses;
  for (const std::uint32_t active : {1u, 5u, mesh.targetCount()}) {
    poses.push_back(makeRandomWeights(mesh.targetCount(), std::min(active, mesh.targetCount()), 70 + active, -1.5f, 2.0f));
  }
  return poses;
}

void expectPackedEqualsPlain(const MorphMesh& mesh, EvaluatorOptions options) {
  options.records = RecordEncoding::Packed;
  const MorphEvaluator packed(gpuContext().device(), mesh, options);
  options.records = RecordEncoding::Plain;
  const MorphEvaluator plain(gpuContext().device(), mesh, options);
  ASSERT_TRUE(packed.memory().packed);
  EXPECT_EQ(packed.memory().segments > 1, options.maxSegmentBytes > 0) << "several segments where they are limited";
  EXPECT_FALSE(plain.memory().packed);
  EXPECT_GE(packed.memory().storedDeltas, plain.memory().storedDeltas) << "a packed row may start up to 63 vertices lower";
  EXPECT_LE(packed.memory().storedDeltas, plain.memory().storedDeltas + 63 * plain.memory().denseTargets);
  EXPECT_LT(packed.memory().deltaBytes * 10, plain.memory().deltaBytes * 7) << "under 70% of the memory";
  MorphInstance a = packed.createInstance(), b = plain.createInstance();
  for (const std::vector<float>& w : posesOf(mesh)) expectSameSums(mesh, a, b, w);
}

TEST_F(GpuTest, PackedRecordsGiveThePlainRecordsSumsBitForBit) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  {
    SCOPED_TRACE("the bundled head");
    expectPackedEqualsPlain(headMesh(), {});
  }
  const MorphMesh mesh = mixedMesh(31);
  {
    SCOPED_TRACE("sparse records only");
    expectPackedEqualsPlain(mesh, {.denseAbove = 1.0});
  }
  {
    SCOPED_TRACE("dense rows beside sparse records");
    expectPackedEqualsPlain(mesh, {.denseAbove = 0.0});
  }
  {
    SCOPED_TRACE("several storage segments, the dispatch spilling into y");
    expectPackedEqualsPlain(mesh, {.maxSegmentBytes = 96 * 1024, .maxWorkgroupsX = 2, .denseAbove = 0.0});
  }
}

TEST_F(GpuTest, PackedMembersBatchBesidePlainAndTangentMembers) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const MorphMesh mesh = mixedMesh(37), tangents = mixedMesh(41, true);
  const MorphEvaluator packed(context().device(), mesh, {.denseAbove = 0.0, .records = RecordEncoding::Packed});
  const MorphEvaluator plain(context().device(), mesh, {.denseAbove = 0.0, .records = RecordEncoding::Plain});
  const MorphEvaluator withTangents(context().device(), tangents, {.denseAbove = 0.0, .records = RecordEncoding::Packed});
  EXPECT_FALSE(withTangents.memory().packed) << "a mesh with tangents keeps its 32-byte records";
  const std::vector<const MorphEvaluator*> members = {&packed, &plain, &withTangents, &packed};
  const std::vector<const MorphMesh*> meshes = {&mesh, &mesh, &tangents, &mesh};
  MorphBatch batch(context().device(), members);
  std::vector<std::vector<float>> weights;
  for (std::uint32_t i = 0; i < members.size(); ++i) {
    weights.push_back(makeRandomWeights(meshes[i]->targetCount(), 3 + 6 * i, 50 + i, -1.0f, 2.0f));
    batch.setWeights(i, weights.back());
  }
  context().submitAndWait([&](VkCommandBuffer cmd) { batch.record(cmd, {.finalize = true}); });
  for (std::uint32_t i = 0; i < members.size(); ++i) {
    SCOPED_TRACE("member " + std::to_string(i));
    MorphInstance alone = (i == 0 || i == 3 ? plain : *members[i]).createInstance();
    alone.setWeights(weights[i]);
    evaluate(alone);
    expectMatchesReference(*meshes[i], alone, weights[i]);
    EXPECT_EQ(SparseInspection::readAccumulator(batch, i), SparseInspection::readAccumulator(alone));
  }
}

// Where plain records would not fit the bindings, the default packs them rather than refuse.
TEST_F(GpuTest, RecordsThatPlainWouldNotFitArePackedByDefault) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  // 30 targets of 200 deltas: 3,200 bytes each as plain records, two to an 8 KiB binding (15
  // bindings, more than 8); packed, several to one.
  const MorphMesh mesh = makeProceduralMesh({.vertices = 20000, .targets = 30, .density = 0.01, .seed = 6});
  EXPECT_THAT([&] { MorphEvaluator(context().device(), mesh, {.maxSegmentBytes = 8192, .records = RecordEncoding::Plain}); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("need more than 8 storage-buffer bindings")));
  const MorphEvaluator evaluator(context().device(), mesh, {.maxSegmentBytes = 8192});
  EXPECT_TRUE(evaluator.memory().packed);
  EXPECT_LE(evaluator.memory().segments, 8u);
  MorphInstance instance = evaluator.createInstance();
  const auto w = makeRandomWeights(30, 30, 3);
  instance.setWeights(w);
  evaluate(instance);
  expectMatchesReference(mesh, instance, w);
}

TEST_F(GpuTest, TheRecordsEncodingIsAMethodSettingAndChecked) {
  const MorphMesh mesh = mixedMesh(43);
  const GpuMesh gpu(context().device(), mesh);
  const auto storedBytes = [&](const char* spec) {
    const MethodReport r = createMorph(spec, {mesh, gpu})->report();
    return r.encodings.denseBytes + r.encodings.sparseBytes;
  };
  const std::uint64_t plain = storedBytes("sparse:records=plain"), packed = storedBytes("sparse:records=packed");
  EXPECT_EQ(plain % 16, 0u) << "16-byte records";
  EXPECT_LT(packed * 10, plain * 7);
  const bool cpuDevice = context().properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
  EXPECT_EQ(storedBytes("sparse"), cpuDevice ? plain : packed) << "plain on CPU devices, packed on GPUs";
  EXPECT_EQ(storedBytes("sparse:records=default"), storedBytes("sparse"));
  EXPECT_THAT([&] { createMorph("sparse:records=zip", {mesh, gpu}); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("records")));
}

}  // namespace
}  // namespace sparsemorph::test
