// Each target in its cheapest encoding, on the device: sparse-vertex with dense rows (targets
// that move much of the mesh) beside its sparse records, against the CPU reference and against
// the compute path's image, at every dense-loop length (sparse_vertex_interface.h: fixed lengths
// padded with empty entries, and the loop to denseCount past the longest), with host and mapped
// weights, with and without tangents; what it reports of the split. The compute path's dense
// rows (one dense workgroup per 256 vertices of the active rows' span, one atomic per vertex for
// all of them): the same integer sums as sparse records, bit for bit, alone and in a batch.
#include <algorithm>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "gpu_test_support.h"
#include "sparse_inspection.h"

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

// Half-full ranges and more (the compute path's rule): targets of 2-60% in localized bumps.
MorphMesh computeMixedMesh(bool tangents, std::uint64_t seed) {
  return makeProceduralMesh(
      {.vertices = 4000, .targets = 24, .density = 0.02, .densityMax = 0.6, .seed = seed, .tangents = tangents});
}

TEST_F(GpuTest, ComputeDenseRowsGiveTheSparseRecordsSumsBitForBit) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  for (const bool tangents : {false, true}) {
    SCOPED_TRACE(tangents ? "tangents" : "no tangents");
    const MorphMesh mesh = computeMixedMesh(tangents, 17);
    const MorphEvaluator rows(context().device(), mesh, {.denseAbove = 0.0});
    const MorphEvaluator records(context().device(), mesh, {.denseAbove = 1.0});
    ASSERT_GT(rows.memory().denseTargets, 0u);
    ASSERT_GT(rows.memory().sparseTargets, 0u) << "some ranges are less than half full";
    EXPECT_EQ(records.memory().denseTargets, 0u);
    EXPECT_EQ(rows.memory().denseTargets + rows.memory().sparseTargets, targetsWithDeltas(mesh));
    MorphInstance a = rows.createInstance(), b = records.createInstance();
    // Random poses, then only dense rows: one (the dense pass), and every one (rows far apart:
    // the dense pass or, past SM_DENSE_PASS_MAX_READS, the rows as sparse records; the
    // reference check counts the workgroups of whichever compact chose).
    std::vector<std::vector<float>> poses;
    for (const std::uint32_t active : {1u, 3u, 10u, 24u}) {
      poses.push_back(makeRandomWeights(mesh.targetCount(), active, 90 + active, -1.5f, 2.0f));
    }
    a.setWeights(poses[0]);
    evaluate(a);
    const MorphStateInfo info = SparseInspection::readState(a);
    std::vector<float> one(mesh.targetCount(), 0.0f), all = one;
    bool first = true;
    for (std::size_t t = 0; t < info.targets.size(); ++t) {
      if (!info.targets[t].dense) continue;
      all[t] = t % 2 ? -0.7f : 1.3f;
      if (first) {
        one[t] = 1.5f;
        first = false;
      }
    }
    poses.push_back(one);
    poses.push_back(all);
    for (const std::vector<float>& w : poses) {
      SCOPED_TRACE(std::to_string(std::count_if(w.begin(), w.end(), [](float x) { return x != 0.0f; })) + " active");
      expectSameSums(mesh, a, b, w);
    }
  }
}

// A batch of members with dense rows, sparse records and both (dense spans of several members
// in one indirect dispatch, a member's dense workgroups before its sparse ones).
TEST_F(GpuTest, BatchMembersWithDenseRowsEqualTheirInstances) {
  SKIP_UNLESS_DEVICE_HAS(evaluatorFeatures());
  const MorphMesh plain = computeMixedMesh(false, 23), tangents = computeMixedMesh(true, 29);
  const MorphEvaluator rows(context().device(), plain, {.denseAbove = 0.0});
  const MorphEvaluator records(context().device(), plain, {.denseAbove = 1.0});
  const MorphEvaluator tangentRows(context().device(), tangents, {.maxWorkgroupsX = 2, .denseAbove = 0.0});
  const std::vector<const MorphEvaluator*> members = {&rows, &records, &tangentRows, &rows};
  const std::vector<const MorphMesh*> meshes = {&plain, &plain, &tangents, &plain};
  MorphBatch batch(context().device(), members);
  std::vector<std::vector<float>> weights;
  for (std::uint32_t i = 0; i < members.size(); ++i) {
    weights.push_back(makeRandomWeights(meshes[i]->targetCount(), 4 + 5 * i, 40 + i, -1.0f, 2.0f));
    batch.setWeights(i, weights.back());
  }
  context().submitAndWait([&](VkCommandBuffer cmd) { batch.record(cmd, {.finalize = true}); });
  for (std::uint32_t i = 0; i < members.size(); ++i) {
    SCOPED_TRACE("member " + std::to_string(i));
    MorphInstance alone = members[i]->createInstance();
    alone.setWeights(weights[i]);
    evaluate(alone);
    expectMatchesReference(*meshes[i], alone, weights[i]);
    EXPECT_EQ(SparseInspection::readAccumulator(batch, i), SparseInspection::readAccumulator(alone));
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
  try {
    createMorph("sparse:dense-above=2", {mesh, gpu});
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dense-above takes a number from 0 to 1"), std::string::npos) << e.what();
  }
  const TargetEncodings compute = createMorph("sparse", {mesh, gpu})->report().encodings;
  EXPECT_EQ(compute.denseTargets + compute.sparseTargets, targetsWithDeltas(mesh));
  EXPECT_EQ(createMorph("sparse:dense-above=1", {mesh, gpu})->report().encodings.denseTargets, 0u);
  // More dense targets, more device memory: a row per vertex of each one's range.
  EXPECT_GT(createMorph("sparse-vertex:dense-above=0", {mesh, gpu})->report().deviceBytes,
            createMorph("sparse-vertex:dense-above=1", {mesh, gpu})->report().deviceBytes);
}

}  // namespace
}  // namespace sparsemorph::test
