// Each target in its cheapest encoding, on the device: sparse-vertex with dense rows (targets
// that move much of the mesh) beside its sparse records, against the CPU reference and against
// the compute path's image, at every dense-loop length (sparse_vertex_interface.h: fixed lengths
// padded with empty entries, and the loop to denseCount past the longest), with host and mapped
// weights, with and without tangents; what it reports of the split.
#include <algorithm>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "gpu_test_support.h"

namespace sparsemorph::test {
namespace {

Image draw(OffscreenRenderer& renderer, const MeshMorph& morph, const Bounds& framing) {
  const DrawItem item{&morph};
  return renderer.render(std::span<const DrawItem>(&item, 1), framing);
}

std::uint32_t targetsWithDeltas(const MorphMesh& mesh) {
  return static_cast<std::uint32_t>(
      std::count_if(mesh.targets.begin(), mesh.targets.end(), [](const MorphTarget& t) { return !t.deltas.empty(); }));
}

// Targets from 2% to 60% of the vertices, as in scanned faces (the scan preset: 20-60%).
MorphMesh mixedMesh(bool tangents) {
  return makeProceduralMesh(
      {.vertices = 5000, .targets = 48, .density = 0.02, .densityMax = 0.6, .seed = 41, .tangents = tangents});
}

TEST_F(GpuTest, DenseRowsBesideSparseRecordsMatchTheReferenceAtEveryLoopLength) {
  RenderSettings settings;
  settings.width = settings.height = 128;
  OffscreenRenderer renderer(context().device(), settings);
  // A pixel or two at a silhouette may differ: the compute path sums in fixed point, the vertex
  // stage in floats, and 12 overlapping targets at weights up to 2 move an edge across a pixel
  // centre (sparse-vertex without dense rows, the encoding before them, differs there alike).
  const CompareSettings close{.threshold = 1.0f / 255.0f, .failFraction = 0.0005};
  for (const bool tangents : {false, true}) {
    const MorphMesh mesh = mixedMesh(tangents);
    SCOPED_TRACE(tangents ? "tangents" : "no tangents");
    const GpuMesh gpu(context().device(), mesh);
    const auto sparse = createMorph("sparse", {mesh, gpu});
    const auto chosen = createMorph("sparse-vertex", {mesh, gpu});
    const auto allDense = createMorph("sparse-vertex:dense-above=0", {mesh, gpu});
    const auto noDense = createMorph("sparse-vertex:dense-above=1", {mesh, gpu});
    const auto posed = createMorph("sparse-vertex:dense-above=0,path=finalized", {mesh, gpu});
    const std::uint32_t moving = targetsWithDeltas(mesh);
    const TargetEncodings mixed = chosen->report().encodings;
    EXPECT_GT(mixed.denseTargets, 0u);
    EXPECT_GT(mixed.sparseTargets, 0u);
    EXPECT_EQ(mixed.denseTargets + mixed.sparseTargets, moving);
    EXPECT_EQ(allDense->report().encodings.denseTargets, moving);
    EXPECT_EQ(allDense->report().encodings.sparseBytes, 0u);
    EXPECT_EQ(noDense->report().encodings.denseTargets, 0u);
    EXPECT_EQ(noDense->report().encodings.denseBytes, 0u);
    EXPECT_GT(noDense->report().encodings.sparseBytes, 0u);
    // 1, 5 (padded to 6), 12 and 40 (past the longest fixed length) active targets.
    for (const std::uint32_t active : {1u, 5u, 12u, 40u}) {
      SCOPED_TRACE(std::to_string(active) + " active");
      const std::vector<float> weights = makeRandomWeights(mesh.targetCount(), active, 60 + active, -1.2f, 2.0f);
      const Bounds framing = conservativeBounds(mesh, weights);
      for (MeshMorph* m : {sparse.get(), chosen.get(), allDense.get(), noDense.get(), posed.get()}) m->setWeights(weights);
      const Image reference = draw(renderer, *sparse, framing);
      for (MeshMorph* m : {chosen.get(), allDense.get(), noDense.get(), posed.get()}) {
        expectWithinBound(mesh, weights, m->readBack(), "sparse-vertex");
        const CompareResult c = compareImages(draw(renderer, *m, framing), reference, close);
        EXPECT_TRUE(c.pass) << "the vertex stage's sums: " << c.summary;
      }
    }
  }
}

// Mapped weights list every dense row (the weights read in the shader, NaN and Inf as zero):
// the same sums as host weights, which list the active ones; 20 dense rows take a fixed loop
// length, 48 the loop to denseCount.
TEST_F(GpuTest, MappedWeightsReadEveryDenseRowAndSumWhatHostWeightsSum) {
  RenderSettings settings;
  settings.width = settings.height = 96;
  OffscreenRenderer renderer(context().device(), settings);
  for (const std::uint32_t targets : {20u, 48u}) {
    SCOPED_TRACE(std::to_string(targets) + " targets");
    const MorphMesh mesh =
        makeProceduralMesh({.vertices = 3000, .targets = targets, .density = 0.05, .densityMax = 0.5, .seed = 7});
    const GpuMesh gpu(context().device(), mesh);
    const auto hosted = createMorph("sparse-vertex:dense-above=0", {mesh, gpu});
    const auto mapped = createMorph("sparse-vertex:dense-above=0", {mesh, gpu});
    const std::vector<float> weights = makeRandomWeights(targets, targets / 3, 5, -1.0f, 2.0f);
    hosted->setWeights(weights);
    const std::span<float> w = mapped->mappedWeights();
    ASSERT_EQ(w.size(), weights.size());
    for (std::size_t t = 0; t < weights.size(); ++t) {
      w[t] = weights[t] != 0.0f ? weights[t] : t % 2 ? std::numeric_limits<float>::quiet_NaN() : std::numeric_limits<float>::infinity();
    }
    const std::vector<MorphVertex> a = hosted->readBack(), b = mapped->readBack();
    expectWithinBound(mesh, weights, b, "mapped");
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(MorphVertex)), 0) << "the same sums";
    const Bounds framing = conservativeBounds(mesh, weights);
    EXPECT_EQ(draw(renderer, *mapped, framing).rgba, draw(renderer, *hosted, framing).rgba) << "the same pixels";
  }
}

TEST_F(GpuTest, TheDenseShareIsAMethodSettingAndChecked) {
  const MorphMesh mesh = mixedMesh(false);
  const GpuMesh gpu(context().device(), mesh);
  for (const char* bad : {"sparse-vertex:dense-above=1.5", "sparse-vertex:dense-above=-0.1", "sparse-vertex:dense-above=x"}) {
    SCOPED_TRACE(bad);
    try {
      createMorph(bad, {mesh, gpu});
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("dense-above takes a number from 0 to 1"), std::string::npos) << e.what();
    }
  }
  // More dense targets, more device memory: a row per vertex of each one's range.
  EXPECT_GT(createMorph("sparse-vertex:dense-above=0", {mesh, gpu})->report().deviceBytes,
            createMorph("sparse-vertex:dense-above=1", {mesh, gpu})->report().deviceBytes);
}

}  // namespace
}  // namespace sparsemorph::test
