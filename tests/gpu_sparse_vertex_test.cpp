// The sparse-vertex method (engine/src/methods/sparse_vertex_method.cpp) against the CPU
// reference: plain meshes, tangents, more targets than a mask word, negative and >1 weights, a
// crowd of one mesh; its pose pass bit-identical from run to run; its vertex stage drawing what
// the compute path draws, on procedural meshes and on the bundled head.
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <initializer_list>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gpu_test_support.h"

namespace sparsemorph::test {
namespace {

const std::filesystem::path kRoot = SPARSEMORPH_SOURCE_DIR;

Image draw(OffscreenRenderer& renderer, const MeshMorph& morph, const Bounds& framing) {
  const DrawItem item{&morph};
  return renderer.render(std::span<const DrawItem>(&item, 1), framing);
}

void expectMappedWeightsGiveWhatSetWeightsGives(Context& context, const ProceduralParams& params,
                                                std::initializer_list<const char*> methods);

TEST_F(GpuTest, SparseVertexMatchesTheReference) {
  struct Case {
    ProceduralParams mesh;
    std::uint32_t active;
  };
  const Case cases[] = {
      {{.vertices = 3001, .targets = 12, .density = 0.2, .seed = 31}, 5},
      {{.vertices = 2000, .targets = 70, .density = 0.05, .densityMax = 0.3, .seed = 32}, 33},  // three mask words
      {{.vertices = 1500, .targets = 9, .density = 0.3, .seed = 33, .tangents = true}, 9},
      {{.vertices = 800, .targets = 64, .density = 1.0, .seed = 34}, 64},  // every vertex, every target
      {{.vertices = 1200, .targets = 130, .density = 0.1, .seed = 35, .tangents = true}, 40},  // wide rows, tangents
  };
  for (const Case& c : cases) {
    const MorphMesh mesh = makeProceduralMesh(c.mesh);
    SCOPED_TRACE(std::to_string(mesh.targetCount()) + " targets");
    const GpuMesh gpu(context().device(), mesh);
    const auto morph = createMorph("sparse-vertex", {mesh, gpu});  // readBack: the pose pass, the same gather
    const std::vector<float> weights = makeRandomWeights(mesh.targetCount(), c.active, 40 + c.active, -1.5f, 2.5f);
    morph->setWeights(weights);
    EXPECT_EQ(morph->vertexInputs().kind, VertexInputs::Kind::Program);
    const std::vector<MorphVertex> got = morph->readBack();
    expectWithinBound(mesh, weights, got, "sparse-vertex");
    const std::vector<MorphVertex> again = morph->readBack();
    EXPECT_EQ(std::memcmp(got.data(), again.data(), got.size() * sizeof(MorphVertex)), 0) << "bit-identical";
  }
}

TEST_F(GpuTest, SparseVertexIdleWeightsDrawTheBaseAndACrowdSharesItsMesh) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 6, .density = 0.2, .seed = 5});
  const GpuMesh gpu(context().device(), mesh);
  const auto crowd = createMorphs("sparse-vertex", std::vector<MethodSetup>(3, {mesh, gpu}));
  ASSERT_EQ(crowd.size(), 3u);
  crowd[0]->setWeights(std::vector<float>(6, 0.0f));
  EXPECT_EQ(crowd[0]->vertexInputs().kind, VertexInputs::Kind::Vertices);
  EXPECT_EQ(crowd[0]->vertexInputs().vertices, gpu.baseVertexBuffer());
  for (std::size_t i = 1; i < crowd.size(); ++i) {
    const std::vector<float> w = makeRandomWeights(6, std::uint32_t(2 * i), 70 + i, -1.0f, 2.0f);
    crowd[i]->setWeights(w);
    expectWithinBound(mesh, w, crowd[i]->readBack(), "crowd member");
  }
  // Members share the vertex-major records: the second morph adds only its own small buffers.
  EXPECT_LT(crowd[2]->report().deviceBytes - crowd[0]->report().deviceBytes, 1u << 20);
  EXPECT_THAT([&] { crowd[1]->setWeights(std::vector<float>(5, 0.0f)); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("setWeights")));
}

// GPU-driven weights: written straight into the morph's weights (NaN/Inf taken as zero), with no
// host pass over the targets, they give what setWeights gives; the compute path likewise. For
// sparse-vertex each shader variant: a narrow row, and a wide one with tangents; its vertex stage
// draws the same pixels as with host weights.
TEST_F(GpuTest, MappedWeightsGiveWhatSetWeightsGives) {
  expectMappedWeightsGiveWhatSetWeightsGives(context(), {.vertices = 2500, .targets = 40, .density = 0.1, .seed = 19},
                                             {"sparse-vertex", "sparse"});
  expectMappedWeightsGiveWhatSetWeightsGives(
      context(), {.vertices = 1800, .targets = 100, .density = 0.1, .seed = 21, .tangents = true}, {"sparse-vertex"});
}

void expectMappedWeightsGiveWhatSetWeightsGives(Context& context, const ProceduralParams& params,
                                                std::initializer_list<const char*> methods) {
  const MorphMesh mesh = makeProceduralMesh(params);
  const std::uint32_t targets = mesh.targetCount();
  SCOPED_TRACE(std::to_string(targets) + " targets");
  std::vector<float> weights = makeRandomWeights(targets, targets / 4, 20, -1.0f, 2.0f);
  const GpuMesh gpu(context.device(), mesh);
  RenderSettings settings;
  settings.width = settings.height = 96;
  OffscreenRenderer renderer(context.device(), settings);
  const Bounds framing = conservativeBounds(mesh, weights);
  for (const char* method : methods) {
    SCOPED_TRACE(method);
    const auto hosted = createMorph(method, {mesh, gpu});
    const auto mapped = createMorph(method, {mesh, gpu});
    hosted->setWeights(weights);
    const std::span<float> w = mapped->mappedWeights();
    ASSERT_EQ(w.size(), weights.size());
    std::copy(weights.begin(), weights.end(), w.begin());
    for (std::size_t t = 0; t < weights.size(); ++t) {
      if (weights[t] == 0.0f) w[t] = t % 2 ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
    }
    EXPECT_NE(mapped->vertexInputs().vertices, VK_NULL_HANDLE);
    const std::vector<MorphVertex> a = hosted->readBack(), b = mapped->readBack();
    expectWithinBound(mesh, weights, b, "mapped");
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(MorphVertex)), 0) << "the same sums";
    EXPECT_EQ(draw(renderer, *mapped, framing).rgba, draw(renderer, *hosted, framing).rgba) << "the same pixels";
  }
  const GpuMesh other(context.device(), mesh);
  EXPECT_TRUE(createMorph("cpu", {mesh, other})->mappedWeights().empty()) << "the host must see cpu's weights";
}

void expectSparseVertexDrawsAsTheComputePath(Context& context, std::uint32_t targets);

// The vertex stage draws what the compute path draws; finalized, the pose pass draws it too.
TEST_F(GpuTest, SparseVertexDrawsWhatTheComputePathDraws) {
  // 20 targets: a vertex's row is one texel (one mask word); 100: two texels (four words), the
  // generic loop and the separate first-texel vertex buffer.
  for (const std::uint32_t targets : {20u, 100u}) {
    SCOPED_TRACE(std::to_string(targets) + " targets");
    expectSparseVertexDrawsAsTheComputePath(context(), targets);
  }
}

void expectSparseVertexDrawsAsTheComputePath(Context& context, std::uint32_t targets) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 6000, .targets = targets, .density = 0.15, .seed = 8});
  const std::vector<float> weights = makeRandomWeights(targets, targets / 3, 9, -1.0f, 1.8f);
  const GpuMesh gpu(context.device(), mesh);
  RenderSettings settings;
  settings.width = settings.height = 128;
  OffscreenRenderer renderer(context.device(), settings);
  const Bounds framing = conservativeBounds(mesh, weights);
  const auto sparse = createMorph("sparse", {mesh, gpu});
  const auto vertex = createMorph("sparse-vertex", {mesh, gpu});
  const auto posed = createMorph("sparse-vertex:path=finalized", {mesh, gpu});
  for (MeshMorph* m : {sparse.get(), vertex.get(), posed.get()}) m->setWeights(weights);
  EXPECT_EQ(posed->vertexInputs().kind, VertexInputs::Kind::Vertices);
  const Image reference = draw(renderer, *sparse, framing);
  const CompareSettings close{.threshold = 1.0f / 255.0f, .failFraction = 0.0};
  EXPECT_TRUE(compareImages(draw(renderer, *vertex, framing), reference, close).pass);
  EXPECT_TRUE(compareImages(draw(renderer, *posed, framing), reference, close).pass);
}

// Index count of the triangles none of whose vertices a delta of `targets` (a mask) names.
std::size_t stillIndices(const MorphMesh& mesh, const std::vector<bool>& targets) {
  std::vector<bool> moved(mesh.vertexCount(), false);
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    if (!targets[t]) continue;
    for (const SparseDelta& d : mesh.targets[t].deltas) moved[d.vertex] = true;
  }
  std::size_t still = 0;
  for (std::size_t i = 0; i < mesh.indices.size(); i += 3) {
    still += moved[mesh.indices[i]] || moved[mesh.indices[i + 1]] || moved[mesh.indices[i + 2]] ? 0 : 3;
  }
  return still;
}

// The head's triangles that the frame's active targets do not move are drawn apart, without the
// gather: the method's own index buffer holds every triangle once, those first, split again when
// the active targets change; with mapped weights (the host no longer knows which are active) the
// split is by the triangles no target moves. Still counts are at least those from the deltas the
// mesh holds: the method also counts as still the vertices whose deltas all quantize to zero
// (not stored). The head's draws in the test below (equal to the compute path's) cover both
// parts. (The same split of the fused sparse path's draw measured 25% slower on lavapipe: its
// vertex stage costs little per vertex, and a second draw more than it saves.)
TEST_F(GpuTest, SparseVertexDrawsTheTrianglesTheActiveTargetsLeaveStillWithoutTheGather) {
  const MorphAsset asset = loadGltf(kRoot / "assets/head/head.glb");
  const MorphMesh& mesh = asset.meshes.at(0).primitives.at(0).geometry;
  const GpuMesh gpu(context().device(), mesh);
  const auto morph = createMorph("sparse-vertex", {mesh, gpu});
  const std::size_t neverMoved = stillIndices(mesh, std::vector<bool>(mesh.targetCount(), true));
  EXPECT_GT(neverMoved, mesh.indices.size() / 3);
  std::vector<std::uint32_t> plain;
  for (const std::uint32_t seed : {3u, 4u}) {
    const std::vector<float> weights = makeRandomWeights(mesh.targetCount(), 5, seed);
    morph->setWeights(weights);
    const VertexInputs in = morph->vertexInputs();
    ASSERT_EQ(in.kind, VertexInputs::Kind::Program);
    EXPECT_NE(in.splitIndices, VK_NULL_HANDLE);
    std::vector<bool> active(mesh.targetCount());
    for (std::size_t t = 0; t < active.size(); ++t) active[t] = weights[t] != 0.0f;
    EXPECT_GE(in.plainIndexCount, stillIndices(mesh, active)) << "seed " << seed;
    EXPECT_GT(in.plainIndexCount, neverMoved) << "five targets leave more still than all of them";
    EXPECT_LT(in.plainIndexCount, mesh.indices.size());
    EXPECT_EQ(in.plainIndexCount % 3, 0u);
    plain.push_back(in.plainIndexCount);
  }
  EXPECT_NE(plain[0], plain[1]) << "other active targets, another split";
  std::fill_n(morph->mappedWeights().begin(), mesh.targetCount(), 0.5f);
  const VertexInputs in = morph->vertexInputs();
  EXPECT_NE(in.splitIndices, VK_NULL_HANDLE);
  EXPECT_GE(in.plainIndexCount, neverMoved);
  EXPECT_LT(in.plainIndexCount, plain[0]);
}

// One morph drawn in pose after pose whose active targets differ: each draw equals the compute
// path's (the frame's split made again, in place, for each; none where it would leave less than
// half the triangles still).
TEST_F(GpuTest, SparseVertexSplitsAgainWhenTheActiveTargetsChange) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 6000, .targets = 40, .density = 0.06, .seed = 12});
  const GpuMesh gpu(context().device(), mesh);
  RenderSettings settings;
  settings.width = settings.height = 128;
  OffscreenRenderer renderer(context().device(), settings);
  const auto sparse = createMorph("sparse", {mesh, gpu});
  const auto vertex = createMorph("sparse-vertex", {mesh, gpu});
  std::vector<float> all(mesh.targetCount(), 1.0f);
  const Bounds framing = conservativeBounds(mesh, all);
  const CompareSettings close{.threshold = 1.0f / 255.0f, .failFraction = 0.0};
  std::vector<std::uint32_t> plain;
  for (const std::uint32_t seed : {1u, 2u, 3u, 1u}) {
    const std::vector<float> weights = makeRandomWeights(mesh.targetCount(), 3, seed, -1.0f, 2.0f);
    for (MeshMorph* m : {sparse.get(), vertex.get()}) m->setWeights(weights);
    plain.push_back(vertex->vertexInputs().plainIndexCount);
    EXPECT_TRUE(compareImages(draw(renderer, *vertex, framing), draw(renderer, *sparse, framing), close).pass) << "seed " << seed;
  }
  EXPECT_NE(plain[0], plain[1]);
  EXPECT_EQ(plain[0], plain[3]) << "the same active targets, the same split";
  // Most triangles moving: one draw, all through the gather (a second draw would cost more than
  // it saves), and still what the compute path draws.
  const std::vector<float> most = makeRandomWeights(mesh.targetCount(), 36, 5, -1.0f, 2.0f);
  for (MeshMorph* m : {sparse.get(), vertex.get()}) m->setWeights(most);
  EXPECT_EQ(vertex->vertexInputs().splitIndices, VK_NULL_HANDLE);
  EXPECT_TRUE(compareImages(draw(renderer, *vertex, framing), draw(renderer, *sparse, framing), close).pass);
}

TEST_F(GpuTest, SparseVertexDrawsTheBundledHeadAsTheComputePathDoes) {
  const MorphAsset asset = loadGltf(kRoot / "assets/head/head.glb");
  RenderSettings settings;
  settings.width = settings.height = 160;
  for (const float t : {0.5f, 1.5f}) {
    const auto weights = resolveMeshWeights(asset, {.time = t});
    const Image a = renderAssetPose(context().device(), asset, weights, settings, {.method = "sparse"});
    const Image b = renderAssetPose(context().device(), asset, weights, settings, {.method = "sparse-vertex"});
    EXPECT_TRUE(compareImages(b, a, {.threshold = 1.0f / 255.0f, .failFraction = 0.0}).pass) << "t = " << t;
  }
}

}  // namespace
}  // namespace sparsemorph::test
