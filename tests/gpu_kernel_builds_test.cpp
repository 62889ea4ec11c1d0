// The sparse evaluator's three builds (SparseKernels: int64, int32, basic; shaders/methods/sparse/
// sparse_variant.glsl) give the same integer sums and so the same vertices bit for bit: on the
// bundled head (dense rows beside sparse records, plain and packed), on a mesh with tangents, over
// several storage segments with the dispatch spilling into y, in a batch of several meshes, fused
// as drawn. lavapipe runs all three; a device that lacks a build's features skips it.
#include <cstring>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/assets/load_asset.h>

#include "gpu_test_support.h"
#include "sparse_inspection.h"

namespace sparsemorph::test {
namespace {

constexpr SparseKernels kBuilds[] = {SparseKernels::Int64, SparseKernels::Int32, SparseKernels::Basic};

MorphMesh headMesh() {
  const auto path = std::filesystem::path(SPARSEMORPH_SOURCE_DIR) / "assets" / "head" / "head.glb";
  return loadGltf(path).meshes.at(0).primitives.at(0).geometry;
}

// Each build the device runs against the first of them, on poses of 1, 6 and every target.
void expectBuildsAgree(const MorphMesh& mesh, EvaluatorOptions options) {
  std::vector<SparseKernels> builds;
  for (SparseKernels k : kBuilds) {
    if (missingOnThisDevice(evaluatorFeatures(k)).empty()) builds.push_back(k);
  }
  ASSERT_FALSE(builds.empty()) << "the basic build runs on every device the library takes";
  options.kernels = builds[0];
  const MorphEvaluator first(gpuContext().device(), mesh, options);
  EXPECT_EQ(first.memory().kernels, builds[0]);
  MorphInstance a = first.createInstance();
  for (std::size_t i = 1; i < builds.size(); ++i) {
    SCOPED_TRACE(sparseKernelsName(builds[i]));
    options.kernels = builds[i];
    if (builds[i] == SparseKernels::Basic && options.records == RecordEncoding::Packed) {
      options.records = RecordEncoding::Plain;  // the same sums (gpu_packed_records_test.cpp)
    }
    const MorphEvaluator other(gpuContext().device(), mesh, options);
    EXPECT_EQ(other.memory().kernels, builds[i]);
    MorphInstance b = other.createInstance();
    for (const std::uint32_t active : {1u, 6u, mesh.targetCount()}) {
      const auto weights = makeRandomWeights(mesh.targetCount(), std::min(active, mesh.targetCount()), 90 + active, -1.5f, 2.0f);
      expectSameSums(mesh, a, b, weights);
      if (!mesh.tangents.empty()) {
        const std::vector<glm::vec4> ta = a.readOutputTangents(), tb = b.readOutputTangents();
        EXPECT_EQ(std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(glm::vec4)), 0) << "the same tangents";
      }
    }
  }
}

TEST_F(GpuTest, EverySparseBuildGivesTheSameSumsOnTheHead) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const MorphMesh head = headMesh();
  {
    SCOPED_TRACE("plain records");
    expectBuildsAgree(head, {.records = RecordEncoding::Plain});
  }
  {
    SCOPED_TRACE("packed records, dense rows");
    expectBuildsAgree(head, {.denseAbove = 0.05, .records = RecordEncoding::Packed});
  }
}

TEST_F(GpuTest, EverySparseBuildGivesTheSameSumsWithTangentsAndSegments) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const MorphMesh tangents = makeProceduralMesh(
      {.vertices = 4000, .targets = 24, .density = 0.02, .densityMax = 0.6, .seed = 43, .tangents = true});
  {
    SCOPED_TRACE("tangents, dense rows");
    expectBuildsAgree(tangents, {.denseAbove = 0.2});
  }
  const MorphMesh mesh =
      makeProceduralMesh({.vertices = 4000, .targets = 24, .density = 0.02, .densityMax = 0.6, .seed = 47});
  SCOPED_TRACE("several storage segments, the dispatch spilling into y");
  expectBuildsAgree(mesh, {.maxSegmentBytes = 96 * 1024, .maxWorkgroupsX = 2, .denseAbove = 0.0});
}

// A batch of two meshes, four members: the 32-bit builds' range counter shares its word between
// range index and workgroups; every member's sums equal its 64-bit ones.
TEST_F(GpuTest, TheSparseBuildsBatchAlike) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const MorphMesh a = makeProceduralMesh({.vertices = 3000, .targets = 12, .density = 0.05, .seed = 51});
  const MorphMesh b = makeProceduralMesh({.vertices = 900, .targets = 30, .density = 0.3, .seed = 53});
  const std::vector<const MorphMesh*> meshes = {&a, &b, &a, &b};
  std::vector<std::vector<std::uint64_t>> expected;
  for (SparseKernels k : kBuilds) {
    if (!missingOnThisDevice(evaluatorFeatures(k)).empty()) continue;
    SCOPED_TRACE(sparseKernelsName(k));
    const MorphEvaluator ea(context().device(), a, {.kernels = k}), eb(context().device(), b, {.kernels = k});
    const std::vector<const MorphEvaluator*> members = {&ea, &eb, &ea, &eb};
    MorphBatch batch(context().device(), members);
    EXPECT_EQ(batch.kernels(), k);
    EXPECT_EQ(batch.accumulatorSumBytes(), k == SparseKernels::Int64 ? 8u : 12u);
    for (std::uint32_t i = 0; i < members.size(); ++i) {
      batch.setWeights(i, makeRandomWeights(meshes[i]->targetCount(), 2 + 3 * i, 60 + i, -1.0f, 2.0f));
    }
    context().submitAndWait([&](VkCommandBuffer cmd) { batch.record(cmd, {.finalize = true}); });
    for (std::uint32_t i = 0; i < members.size(); ++i) {
      SCOPED_TRACE("member " + std::to_string(i));
      expectWithinBound(*meshes[i], batch.weights(i), batch.readOutput(i), "batch member");
      const std::vector<std::uint64_t> sums = SparseInspection::readAccumulator(batch, i);
      if (expected.size() <= i) {
        expected.push_back(sums);
      } else {
        EXPECT_EQ(sums, expected[i]) << "the first build's sums";
      }
    }
  }
}

// A batch runs one build: members of two builds are refused, naming both.
TEST_F(GpuTest, ABatchOfTwoSparseBuildsIsRefused) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures(SparseKernels::Int32));
  const MorphMesh mesh = makeProceduralMesh({.vertices = 500, .targets = 4, .density = 0.2, .seed = 57});
  const MorphEvaluator basic(context().device(), mesh, {.kernels = SparseKernels::Basic});
  const MorphEvaluator int32(context().device(), mesh, {.kernels = SparseKernels::Int32});
  const std::vector<const MorphEvaluator*> members = {&basic, &int32};
  EXPECT_THAT([&] { MorphBatch(context().device(), members); },
              ::testing::ThrowsMessage<Error>(::testing::AllOf(::testing::HasSubstr("int32 build"),
                                                               ::testing::HasSubstr("basic build"))));
  EXPECT_EQ(MorphBatch::fittingMembers(members), 1u) << "the batch rule cuts there";
  EXPECT_THAT([&] { MorphEvaluator(context().device(), mesh, {.records = RecordEncoding::Packed, .kernels = SparseKernels::Basic}); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("packed records need subgroup arithmetic")));
}

// Drawn fused, the vertex stage decodes either accumulator form into the same image.
TEST_F(GpuTest, TheFusedPathDrawsEveryBuildAlike) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const MorphMesh mesh = makeProceduralMesh({.vertices = 4000, .targets = 10, .density = 0.2, .seed = 59});
  const auto weights = makeRandomWeights(10, 6, 61, -1.0f, 2.0f);
  const GpuMesh gpu(context().device(), mesh);
  RenderSettings settings;
  settings.width = settings.height = 96;
  OffscreenRenderer renderer(context().device(), settings);
  std::vector<std::vector<float>> images;
  for (SparseKernels k : kBuilds) {
    if (!missingOnThisDevice(evaluatorFeatures(k)).empty()) continue;
    const std::string method = std::string("sparse:kernels=") + sparseKernelsName(k);
    SCOPED_TRACE(method);
    std::unique_ptr<MeshMorph> morph;
    SKIP_IF_THE_PROFILE_REFUSES(morph = createMorph(method, {mesh, gpu}));
    morph->setWeights(weights);
    const DrawItem item{morph.get()};
    const Image image = renderer.render(std::span<const DrawItem>(&item, 1), conservativeBounds(mesh, weights));
    images.push_back(image.rgba);
    EXPECT_EQ(images.back(), images.front()) << "the same pixels";
  }
}

}  // namespace
}  // namespace sparsemorph::test

namespace sparsemorph::test {
namespace {

// "default" (what the tools draw with unless told): the first candidate the device takes, and
// why each before it was not; a method the user names stays refused by name.
TEST_F(GpuTest, TheDefaultMethodIsTheFirstTheDeviceTakes) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 6, .density = 0.2, .seed = 63});
  const auto weights = makeRandomWeights(6, 4, 65, -1.0f, 2.0f);
  {
    const GpuMesh gpu(context().device(), mesh);
    std::vector<std::string> refused;
    const MethodSetup setup{mesh, gpu};
    const auto morphs = createDefaultMorphs({&setup, 1}, &refused);
    ASSERT_EQ(morphs.size(), 1u);
    if (missingOnThisDevice(evaluatorFeatures()).empty() && deviceProfile().empty()) {
      EXPECT_EQ(morphs[0]->name(), "sparse");
      EXPECT_TRUE(refused.empty());
    }
  }
  GpuDevice without = context().device();
  without.enabled = DeviceFeatures{.dynamicRendering = true};  // no dynamic indexing of segment arrays
  const GpuMesh gpu(without, mesh);
  const MethodSetup setup{mesh, gpu};
  std::vector<std::string> refused;
  const auto morphs = createDefaultMorphs({&setup, 1}, &refused);
  ASSERT_EQ(morphs.size(), 1u);
  EXPECT_EQ(morphs[0]->name(), "sparse-vertex");
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_THAT(refused[0], ::testing::AllOf(::testing::StartsWith("sparse: "),
                                           ::testing::HasSubstr("StorageBufferArrayDynamicIndexing")));
  morphs[0]->setWeights(weights);
  expectWithinBound(mesh, weights, morphs[0]->readBack(), "default");
  EXPECT_EQ(createMorph("default", setup)->name(), "sparse-vertex");
  EXPECT_THAT([&] { createMorph("sparse", setup); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("StorageBufferArrayDynamicIndexing")));
}

// sparse-vertex past maxTexelBufferElements (SwiftShader's 65,536, the spec's minimum): the
// records and the table are read from storage bindings of the same buffers; the same vertices as
// through the views.
TEST_F(GpuTest, SparseVertexReadsRecordsPastATexelViewFromStorage) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 6000, .targets = 40, .density = 0.05, .densityMax = 0.5, .seed = 67});
  const auto weights = makeRandomWeights(40, 12, 69, -1.0f, 2.0f);
  const GpuMesh plain(context().device(), mesh);
  const auto viewed = createMorph("sparse-vertex", {mesh, plain});
  viewed->setWeights(weights);
  const std::vector<MorphVertex> expected = viewed->readBack();
  // 8,192: the table fits (6,000 texels), the records do not; 4,096: neither.
  for (const std::uint32_t texels : {8192u, 4096u}) {
    SCOPED_TRACE(std::to_string(texels) + " texels a view");
    DeviceInfo small = describeDevice(context().device());
    small.properties.limits.maxTexelBufferElements = texels;
    GpuDevice limited = context().device();
    limited.info = &small;
    const GpuMesh gpu(limited, mesh);
    const auto stored = createMorph("sparse-vertex", {mesh, gpu});
    stored->setWeights(weights);
    const std::vector<MorphVertex> got = stored->readBack();
    expectWithinBound(mesh, weights, got, "storage records");
    ASSERT_EQ(got.size(), expected.size());
    EXPECT_EQ(std::memcmp(got.data(), expected.data(), got.size() * sizeof(MorphVertex)), 0) << "the same vertices";
  }
}

}  // namespace
}  // namespace sparsemorph::test
