// The GPU sparse evaluator against the CPU reference, on lavapipe under validation.
#include <cmath>
#include <cstring>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "vulkan/gpu_buffer.h"
#include "gpu_test_support.h"
#include "sparse_inspection.h"
#include "test_meshes.h"

namespace sparsemorph::test {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

struct Workload {
  std::uint32_t vertices;
  std::uint32_t targets;
  double density;
  std::uint32_t active;
  float minWeight;
  float maxWeight;
};

void PrintTo(const Workload& w, std::ostream* os) {
  *os << w.vertices << "v_" << w.targets << "t_" << w.density << "d_" << w.active << "a";
}

class RandomMeshes : public GpuTest, public ::testing::WithParamInterface<Workload> {};

TEST_P(RandomMeshes, MatchReferenceWithinStatedPrecision) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const Workload w = GetParam();
  const MorphMesh mesh = makeProceduralMesh(
      {.vertices = w.vertices, .targets = w.targets, .density = w.density, .seed = w.vertices + w.targets});
  const auto weights = makeRandomWeights(w.targets, w.active, w.vertices * 31 + w.active, w.minWeight, w.maxWeight);
  std::unique_ptr<MorphEvaluator> made;  // a mesh past the profile's limits is refused by name
  SKIP_IF_THE_PROFILE_REFUSES(made = std::make_unique<MorphEvaluator>(context().device(), mesh));
  MorphEvaluator& evaluator = *made;
  MorphInstance instance = evaluator.createInstance();
  instance.setWeights(weights);
  evaluate(instance);
  const Comparison c = expectMatchesReference(mesh, instance, weights);
  RecordProperty("max_position_error", std::to_string(c.maxPositionError));
  // Every build the device runs gives the same sums and vertices bit for bit (integer sums).
  for (SparseKernels k : {SparseKernels::Int64, SparseKernels::Int32, SparseKernels::Basic}) {
    if (!missingOnThisDevice(evaluatorFeatures(k)).empty() || k == evaluator.memory().kernels) continue;
    SCOPED_TRACE(sparseKernelsName(k));
    std::unique_ptr<MorphEvaluator> other;
    SKIP_IF_THE_PROFILE_REFUSES(other = std::make_unique<MorphEvaluator>(context().device(), mesh, EvaluatorOptions{.kernels = k}));
    MorphInstance b = other->createInstance();
    expectSameSums(mesh, instance, b, weights);
  }
}

// Vertex counts 1 to 200k, target counts 1 to 300, densities 0.1% to 100%, negative weights and
// weights above 1 (the default range is [-0.5, 1.5]).
INSTANTIATE_TEST_SUITE_P(Workloads, RandomMeshes,
                         ::testing::Values(Workload{1, 1, 1.0, 1, -0.5f, 1.5f}, Workload{7, 3, 1.0, 3, -0.5f, 1.5f},
                                           Workload{1000, 300, 0.05, 300, -0.5f, 1.5f},  // every one of 300 active
                                           Workload{1000, 300, 0.001, 40, -0.5f, 1.5f},  // one vertex per target
                                           Workload{5000, 20, 1.0, 20, -0.5f, 1.5f},     // dense targets
                                           Workload{25000, 50, 0.08, 8, -0.5f, 1.5f},    // a face
                                           Workload{30000, 64, 0.1, 64, -3.0f, 5.0f},    // 64 active, large weights
                                           Workload{200000, 8, 0.02, 8, -0.5f, 1.5f},
                                           Workload{200000, 4, 0.001, 2, -2.0f, -1.0f}),  // 0.1%, negative only
                         [](const ::testing::TestParamInfo<Workload>& info) {
                           std::ostringstream s;
                           PrintTo(info.param, &s);
                           std::string name = s.str();
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

TEST_F(GpuTest, AllWeightsZeroGiveTheBaseExactly) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 5000, .targets = 30, .density = 0.2, .seed = 1});
  MorphEvaluator evaluator(context().device(), mesh);
  MorphInstance instance = evaluator.createInstance();
  // First a pose, so the zero pose must undo it.
  instance.setWeights(makeRandomWeights(30, 30, 1));
  evaluate(instance);
  instance.setWeights(std::vector<float>(30, 0.0f));
  evaluate(instance);
  const auto out = instance.readOutput();
  for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
    ASSERT_EQ(std::memcmp(out[v].position, &mesh.positions[v], 12), 0) << "vertex " << v;
    ASSERT_EQ(std::memcmp(out[v].normal, &mesh.normals[v], 12), 0) << "vertex " << v;
  }
  for (std::uint64_t a : SparseInspection::readAccumulator(instance)) ASSERT_EQ(a, 0u);
  const MorphStateInfo state = SparseInspection::readState(instance);
  EXPECT_EQ(state.activeCount, 0u);
  EXPECT_EQ(state.workgroupCount, 0u);
  EXPECT_EQ(state.dispatch[0], 0u);  // the accumulate pass dispatches nothing
}

TEST_F(GpuTest, HandMadeMeshGivesHandComputedPositions) {
  const MorphMesh mesh = makeTriangleMesh();
  MorphEvaluator evaluator(context().device(), mesh);
  MorphInstance instance = evaluator.createInstance();
  const std::vector<float> w = {0.5f, -2.0f};
  instance.setWeights(w);
  evaluate(instance);
  const auto out = instance.readOutput();
  const float tol = 1e-4f;
  EXPECT_NEAR(out[0].position[1], 0.5f, tol);
  EXPECT_NEAR(out[2].position[0], 0.0f, tol);
  EXPECT_NEAR(out[2].position[1], 1.0f, tol);
  EXPECT_EQ(out[1].position[0], 1.0f);  // untouched vertices are exact
  EXPECT_NEAR(out[0].normal[1], std::sqrt(0.5f), tol);
  expectMatchesReference(mesh, instance, w);
}

TEST_F(GpuTest, ThresholdSkipsSmallWeights) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 4000, .targets = 40, .density = 0.05, .seed = 8});
  MorphEvaluator evaluator(context().device(), mesh, {.weightThreshold = 0.25f});
  MorphInstance instance = evaluator.createInstance();
  std::vector<float> w(40, 0.0f);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = (i % 2 ? 0.2f : 0.3f) * (i % 3 ? 1.0f : -1.0f);
  instance.setWeights(w);
  evaluate(instance);
  expectMatchesReference(mesh, instance, w, 0.25f);
  EXPECT_EQ(SparseInspection::readState(instance).activeCount, 20u);
}

// A delta that quantizes to zero in every component adds nothing: not stored, not dispatched,
// and the output is bit-identical to the mesh without it.
TEST_F(GpuTest, DeltasThatQuantizeToZeroAreNotStoredAndChangeNoBit) {
  MorphMesh noisy = makeProceduralMesh({.vertices = 3000, .targets = 6, .density = 0.1, .seed = 4});
  MorphMesh clean = noisy;
  std::uint64_t added = 0;
  for (std::size_t t = 0; t < noisy.targets.size(); ++t) {
    // Float noise on vertices the target does not move: 1e-9 of a unit, far below half a step.
    std::vector<SparseDelta> deltas;
    std::size_t next = 0;
    const auto& moved = clean.targets[t].deltas;
    for (std::uint32_t v = 0; v < noisy.vertexCount(); ++v) {
      if (next < moved.size() && moved[next].vertex == v) {
        deltas.push_back(moved[next++]);
      } else if (v % 3 == t % 3) {
        deltas.push_back({v, glm::vec3(1e-9f, -1e-9f, 0.0f), glm::vec3(0.0f, 1e-10f, 0.0f)});
        ++added;
      }
    }
    noisy.targets[t].deltas = std::move(deltas);
  }
  EXPECT_EQ(storedDeltaCount(noisy.targets[0], false), clean.targets[0].deltas.size());
  MorphEvaluator noisyEvaluator(context().device(), noisy);
  MorphEvaluator cleanEvaluator(context().device(), clean);
  EXPECT_EQ(noisyEvaluator.memory().zeroDeltas, added);
  EXPECT_EQ(noisyEvaluator.memory().storedDeltas, clean.totalDeltaCount());
  EXPECT_EQ(noisyEvaluator.memory().deltaBytes, cleanEvaluator.memory().deltaBytes);
  MorphInstance a = noisyEvaluator.createInstance();
  MorphInstance b = cleanEvaluator.createInstance();
  const std::vector<float> w = {0.7f, -1.3f, 0.0f, 2.0f, 0.25f, 1.0f};
  a.setWeights(w);
  b.setWeights(w);
  evaluate(a);
  evaluate(b);
  EXPECT_EQ(SparseInspection::readState(a).activeDeltaCount, SparseInspection::readState(b).activeDeltaCount);
  const auto outA = a.readOutput();
  const auto outB = b.readOutput();
  ASSERT_EQ(outA.size(), outB.size());
  EXPECT_EQ(std::memcmp(outA.data(), outB.data(), outA.size() * sizeof(MorphVertex)), 0);
}

TEST_F(GpuTest, EmptyTargetsAndNoTargets) {
  MorphMesh mesh = makeTriangleMesh();
  mesh.targets.push_back({"nothing", {}});
  MorphEvaluator evaluator(context().device(), mesh);
  MorphInstance instance = evaluator.createInstance();
  const std::vector<float> w = {0.0f, 1.0f, 1.0f};
  instance.setWeights(w);
  evaluate(instance);
  expectMatchesReference(mesh, instance, w);
  EXPECT_EQ(SparseInspection::readState(instance).activeCount, 1u);  // an empty target is never active

  MorphMesh bare = makeTriangleMesh();
  bare.targets.clear();
  MorphEvaluator bareEvaluator(context().device(), bare);
  MorphInstance bareInstance = bareEvaluator.createInstance();
  bareInstance.setWeights({});
  evaluate(bareInstance);
  EXPECT_EQ(bareInstance.readOutput()[2].position[0], 2.0f);
}

TEST_F(GpuTest, InstancesOfOneEvaluatorAreIndependent) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 8000, .targets = 24, .density = 0.1, .seed = 4});
  MorphEvaluator evaluator(context().device(), mesh);
  MorphInstance a = evaluator.createInstance();
  MorphInstance b = evaluator.createInstance();
  const auto wa = makeRandomWeights(24, 5, 11);
  const auto wb = makeRandomWeights(24, 12, 12);
  a.setWeights(wa);
  b.setWeights(wb);
  // Both in one command buffer, each evaluated twice: the barriers inside record() order them.
  context().submitAndWait([&](VkCommandBuffer cmd) {
    a.record(cmd);
    b.record(cmd);
    a.record(cmd);
    b.record(cmd, {.finalize = false});
  });
  expectMatchesReference(mesh, a, wa);
  expectMatchesReference(mesh, b, wb);  // b's finalized buffer is from its first record()
}

TEST_F(GpuTest, DeltaSetSplitOverSeveralBindingsWithStagingUploads) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 20000, .targets = 30, .density = 0.01, .seed = 6});
  // 200 deltas (3,200 bytes as plain records) per target, at most 4 KiB per binding: 30 segments
  // would be needed...
  EXPECT_THAT([&] { MorphEvaluator(context().device(), mesh, {.maxSegmentBytes = 4096, .records = RecordEncoding::Plain}); },
              ::testing::ThrowsMessage<Error>(
                  AllOf(HasSubstr("need more than 8 storage-buffer bindings"), HasSubstr("the limit is 32.00 KiB"))));
  // ...and 16 KiB bindings hold 5 targets each: 6 segments.
  MorphEvaluator evaluator(context().device(), mesh,
                           {.maxSegmentBytes = 16384, .uploadThroughStaging = true, .records = RecordEncoding::Plain});
  EXPECT_EQ(evaluator.memory().segments, 6u);
  MorphInstance instance = evaluator.createInstance();
  const auto w = makeRandomWeights(30, 30, 3);
  instance.setWeights(w);
  evaluate(instance);
  expectMatchesReference(mesh, instance, w);
}

TEST_F(GpuTest, DeltaSetLargerThanOneStorageBufferBinding) {
  // 9 targets x 1M deltas x 16 bytes = 144 MB as plain records, more than lavapipe's 128 MiB
  // maxStorageBufferRange (packed, these smooth targets take 16 MB).
  const MorphMesh mesh =
      makeProceduralMesh({.vertices = 1000000, .targets = 9, .density = 1.0, .seed = 2, .normalDeltas = false});
  // lavapipe's range, or the device's where it is smaller (SwiftShader's is 1 GiB: held to 128 MiB).
  const VkDeviceSize limit = std::min<VkDeviceSize>(context().properties().limits.maxStorageBufferRange, 128ull << 20);
  MorphEvaluator evaluator(context().device(), mesh, {.maxSegmentBytes = limit, .records = RecordEncoding::Plain});
  EXPECT_GT(evaluator.memory().deltaBytes, limit);
  EXPECT_GE(evaluator.memory().segments, 2u);
  MorphInstance instance = evaluator.createInstance();
  const auto w = makeRandomWeights(9, 9, 5);
  instance.setWeights(w);
  evaluate(instance);
  expectMatchesReference(mesh, instance, w);
}

TEST_F(GpuTest, WorkgroupsBeyondOneDispatchRowSpillIntoY) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 50000, .targets = 10, .density = 0.2, .seed = 12});
  // 10 targets x 10,000 deltas = 400 workgroups; rows of 7 need 58 rows, the last one partial.
  MorphEvaluator evaluator(context().device(), mesh, {.maxWorkgroupsX = 7, .denseAbove = 1.0});  // sparse records only
  MorphInstance instance = evaluator.createInstance();
  const auto w = makeRandomWeights(10, 10, 13);
  instance.setWeights(w);
  evaluate(instance);
  const MorphStateInfo state = SparseInspection::readState(instance);
  EXPECT_EQ(state.dispatch[0], 7u);
  EXPECT_EQ(state.dispatch[1], 58u);
  expectMatchesReference(mesh, instance, w);
}

TEST_F(GpuTest, MappedWeightsSkipTheHostCheckAndTheGpuIgnoresNonFiniteOnes) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 3000, .targets = 6, .density = 0.2, .seed = 14});
  MorphEvaluator evaluator(context().device(), mesh);
  MorphInstance instance = evaluator.createInstance();
  std::span<float> mapped = instance.mappedWeights();
  ASSERT_EQ(mapped.size(), 6u);
  const std::vector<float> w = {0.7f, 0.0f, -1.2f, 0.0f, 0.0f, 2.0f};
  std::copy(w.begin(), w.end(), mapped.begin());
  mapped[1] = std::numeric_limits<float>::quiet_NaN();
  mapped[3] = std::numeric_limits<float>::infinity();
  evaluate(instance);
  expectMatchesReference(mesh, instance, w);  // as if the NaN/Inf weights were zero
  EXPECT_EQ(SparseInspection::readState(instance).activeCount, 3u);
}

TEST_F(GpuTest, TangentsAreMorphedRenormalizedAndKeepTheirHandedness) {
  for (const std::uint32_t vertices : {3000u, 60000u}) {
    SCOPED_TRACE(vertices);
    const MorphMesh mesh = makeProceduralMesh({.vertices = vertices, .targets = 12, .density = 0.15, .seed = vertices,
                                               .tangents = true});
    // Tangent records are 32 bytes: with 1 MiB bindings the larger mesh spreads over 4 segments.
    MorphEvaluator evaluator(context().device(), mesh, {.maxSegmentBytes = vertices > 10000 ? 1u << 20 : 0u});
    MorphInstance instance = evaluator.createInstance();
    const auto w = makeRandomWeights(12, 7, vertices + 1, -1.0f, 2.0f);
    instance.setWeights(w);
    evaluate(instance);
    const Comparison c = expectMatchesReference(mesh, instance, w);
    EXPECT_GT(c.maxTangentError, 0.0);  // tangents did move (and were compared)
    EXPECT_LT(c.maxTangentError, 1e-3);
  }
}

TEST_F(GpuTest, SetWeightsRefusesBadWeights) {
  const MorphMesh mesh = makeTriangleMesh();
  MorphEvaluator evaluator(context().device(), mesh);
  MorphInstance instance = evaluator.createInstance();
  EXPECT_THAT(
      [&] { instance.setWeights(std::vector<float>{1.0f}); },
      ::testing::ThrowsMessage<Error>(AllOf(HasSubstr("triangle.test"), HasSubstr("got 1 weights for 2 targets"))));
  const std::vector<float> inf = {std::numeric_limits<float>::infinity(), 0.0f};
  EXPECT_THAT([&] { instance.setWeights(inf); },
              ::testing::ThrowsMessage<Error>(HasSubstr("weight 0 ('lift') is inf")));
}

TEST_F(GpuTest, InvalidMeshIsRefusedBeforeAnyUpload) {
  MorphMesh mesh = makeTriangleMesh();
  mesh.targets[0].deltas[0].vertex = 99;
  EXPECT_THAT([&] { MorphEvaluator(context().device(), mesh); },
              ::testing::ThrowsMessage<Error>(HasSubstr("vertex index 99")));
}

TEST_F(GpuTest, TooLittleDeviceMemoryIsAClearError) {
  EXPECT_THAT(
      [&] {
        vk::GpuBuffer(context().device(), 1ull << 46, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::DeviceLocal,
                      "huge.glb delta segment 0");
      },
      ::testing::ThrowsMessage<Error>(
          AllOf(HasSubstr("huge.glb delta segment 0"), HasSubstr("64.00 TiB"), HasSubstr("too little device memory"))));
}

}  // namespace
}  // namespace sparsemorph::test
