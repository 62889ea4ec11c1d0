// Each target in its cheapest encoding (white box: engine/src/morph/target_encoding.h and the
// sparse-vertex method's layout, engine/src/methods/sparse_vertex/sparse_vertex_encoding.h): which
// targets go dense, their ranges, and that every delta lands where the shader reads it.
#include <bit>

#include <gtest/gtest.h>
#include <sparsemorph/morph/procedural_mesh.h>

#include "methods/sparse_vertex/sparse_vertex_encoding.h"
#include "morph/target_encoding.h"

namespace sparsemorph {
namespace {

// Target t moves vertices [first, first + count) by t + 1 along x; `zeros` more past them whose
// deltas quantize to zero (below half a step of the target's largest component).
MorphMesh rangesMesh(std::uint32_t vertices, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& ranges,
                     std::uint32_t zeros = 0) {
  MorphMesh mesh;
  mesh.name = "ranges";
  mesh.positions.assign(vertices, glm::vec3(0.0f));
  mesh.normals.assign(vertices, glm::vec3(0.0f, 0.0f, 1.0f));
  for (std::size_t t = 0; t < ranges.size(); ++t) {
    MorphTarget target;
    target.name = "t" + std::to_string(t);
    const auto [first, count] = ranges[t];
    for (std::uint32_t v = first; v < first + count + zeros && v < vertices; ++v) {
      const float x = v < first + count ? float(t + 1) : 1e-9f;
      target.deltas.push_back({v, glm::vec3(x, 0.0f, 0.0f), glm::vec3(0.0f)});
    }
    mesh.targets.push_back(std::move(target));
  }
  return mesh;
}

std::vector<detail::TargetQuantizers> quantizersOf(const MorphMesh& mesh) {
  std::vector<detail::TargetQuantizers> q;
  for (const MorphTarget& t : mesh.targets) q.emplace_back(t, false);
  return q;
}

TEST(TargetEncoding, TargetsAboveTheShareGoDenseOverTheRangeTheyMove) {
  // 1,000 vertices: 5%, 30% (with 20 zero-quantized deltas after it), 80%, none.
  const MorphMesh mesh = rangesMesh(1000, {{10, 50}, {100, 300}, {150, 800}, {0, 0}}, 0);
  const auto q = quantizersOf(mesh);
  const detail::EncodingPlan plan = detail::planEncodings(mesh, q, 0.25, 256);
  ASSERT_EQ(plan.targets.size(), 4u);
  EXPECT_FALSE(plan.targets[0].dense);
  EXPECT_TRUE(plan.targets[1].dense);
  EXPECT_TRUE(plan.targets[2].dense);
  EXPECT_FALSE(plan.targets[3].dense) << "moves nothing";
  EXPECT_EQ(plan.targets[1].firstVertex, 100u);
  EXPECT_EQ(plan.targets[1].vertices, 300u);
  EXPECT_EQ(plan.targets[2].vertices, 800u);
  EXPECT_EQ(plan.denseTargets, 2u);
  EXPECT_EQ(plan.sparseTargets, 1u) << "a target that moves nothing is neither";
  EXPECT_EQ(plan.denseEntries, 1100u);
  EXPECT_EQ(plan.sparseEntries, 50u);
  EXPECT_EQ(detail::planEncodings(mesh, q, 1.0, 256).denseTargets, 0u) << "1: none";
  EXPECT_EQ(detail::planEncodings(mesh, q, 0.0, 256).denseTargets, 3u) << "0: every target that moves a vertex";
  const detail::EncodingPlan one = detail::planEncodings(mesh, q, 0.0, 1);
  EXPECT_EQ(one.denseTargets, 1u);
  EXPECT_TRUE(one.targets[2].dense) << "the densest first";
}

TEST(TargetEncoding, DeltasThatQuantizeToZeroNeitherCountNorWidenTheRange) {
  const MorphMesh mesh = rangesMesh(1000, {{100, 200}}, 300);
  const detail::EncodingPlan plan = detail::planEncodings(mesh, quantizersOf(mesh), 0.25, 256);
  EXPECT_EQ(plan.targets[0].stored, 200u);
  EXPECT_FALSE(plan.targets[0].dense) << "200 of 1,000 stored: 20%";
  EXPECT_EQ(plan.targets[0].vertices, 200u);
}

// Every stored delta is where the gather reads it: a sparse target's at the vertex's offset plus
// its mask bits below, a dense target's at its row's first record plus (vertex - first vertex);
// a dense target has no bit in the table but one in `moves`.
TEST(TargetEncoding, SparseVertexRecordsAndRowsHoldEveryDelta) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 4000, .targets = 40, .density = 0.02, .densityMax = 0.5, .seed = 9});
  for (const double above : {0.0, 0.1, 1.0}) {
    SCOPED_TRACE(above);
    const detail::SparseVertexData e = detail::encodeSparseVertex(mesh, above, 256);
    const std::uint32_t stride = detail::rowWords(e.maskWords);
    const auto q = quantizersOf(mesh);
    std::uint64_t dense = 0;
    for (std::uint32_t t = 0; t < mesh.targetCount(); ++t) {
      const std::uint32_t d = e.denseOf[t];
      dense += d != UINT32_MAX;
      for (const SparseDelta& delta : mesh.targets[t].deltas) {
        if (q[t].isZero(delta)) continue;
        const std::uint32_t* row = &e.table[std::size_t(delta.vertex) * stride];
        const std::uint32_t bit = 1u << (t % 32);
        EXPECT_NE(e.moves[std::size_t(delta.vertex) * e.maskWords + t / 32] & bit, 0u);
        std::uint64_t record = 0;
        if (d != UINT32_MAX) {
          EXPECT_EQ(row[1 + t / 32] & bit, 0u) << "no mask bit for a dense target";
          const detail::DenseRow& r = e.dense[d];
          ASSERT_GE(delta.vertex, r.firstVertex);
          ASSERT_LT(delta.vertex - r.firstVertex, r.vertices);
          record = r.firstRecord + (delta.vertex - r.firstVertex);
          EXPECT_GE(record, e.sparseRecords) << "rows after the records";
        } else {
          ASSERT_NE(row[1 + t / 32] & bit, 0u);
          std::uint32_t below = 0;
          for (std::uint32_t w = 0; w < t / 32; ++w) below += std::popcount(row[1 + w]);
          below += std::popcount(row[1 + t / 32] & (bit - 1));
          record = row[0] + below;
          EXPECT_LT(record, e.sparseRecords);
        }
        const std::uint32_t* r = &e.records[record * 4];
        EXPECT_EQ(r[0], (q[t].position.quantize(delta.position.x) & 0xFFFFu) | (q[t].position.quantize(delta.position.y) << 16));
        EXPECT_EQ(r[2], (q[t].normal.quantize(delta.normal.y) & 0xFFFFu) | (q[t].normal.quantize(delta.normal.z) << 16));
      }
    }
    EXPECT_EQ(dense, e.dense.size());
    if (above == 1.0) EXPECT_EQ(dense, 0u);
    if (above == 0.0) EXPECT_EQ(dense, 40u);
    if (above == 0.1) {
      EXPECT_GT(dense, 0u);
      EXPECT_LT(dense, 40u);
    }
    EXPECT_EQ(e.records.size(), std::max<std::uint64_t>(e.sparseRecords + e.denseEntries, 1) * 4);
  }
}

}  // namespace
}  // namespace sparsemorph
