#include "methods/sparse_vertex/sparse_vertex_encoding.h"

#include <algorithm>

namespace sparsemorph::detail {
namespace {

// One delta's texel(s) at `r`: x = px | py << 16, y = pz | nx << 16, z = ny | nz << 16; with
// tangents a second texel x = tx | ty << 16, y = tz.
void writeRecord(std::uint32_t* r, const TargetQuantizers& tq, const SparseDelta& d, bool tangents) {
  const std::array<std::uint32_t, 5> w = tq.packed(d);
  r[0] = w[0];
  r[1] = w[1];
  r[2] = w[2];
  if (tangents) {
    r[4] = w[3];
    r[5] = w[4];
  }
}

}  // namespace

SparseVertexData encodeSparseVertex(const MorphMesh& mesh, double denseAbove, std::uint32_t maxDense) {
  SparseVertexData e;
  const std::uint32_t vertexCount = mesh.vertexCount();
  const std::uint32_t targetCount = mesh.targetCount();
  e.maskWords = std::max<std::uint32_t>((targetCount + 31) / 32, 1);
  const bool tangents = !mesh.tangents.empty();
  e.recordTexels = tangents ? 2 : 1;
  std::vector<TargetQuantizers> q;
  q.reserve(targetCount);
  for (const MorphTarget& t : mesh.targets) q.emplace_back(t, tangents);
  const EncodingPlan plan = planEncodings(mesh, q, denseAbove, maxDense);
  const std::uint32_t stride = rowWords(e.maskWords);
  std::vector<std::uint32_t> count(vertexCount, 0);
  for (std::uint32_t t = 0; t < targetCount; ++t) {
    if (plan.targets[t].dense) continue;
    for (const SparseDelta& d : mesh.targets[t].deltas) count[d.vertex] += q[t].isZero(d) ? 0 : 1;
  }
  e.table.assign(std::size_t(vertexCount) * stride, 0u);
  e.moves.assign(std::size_t(vertexCount) * e.maskWords, 0u);
  std::vector<std::uint32_t> cursor(vertexCount);
  std::uint64_t offset = 0;
  for (std::uint32_t v = 0; v < vertexCount; ++v) {
    e.table[std::size_t(v) * stride] = cursor[v] = static_cast<std::uint32_t>(offset);
    offset += count[v];
  }
  e.sparseRecords = offset;
  e.denseEntries = plan.denseEntries;
  // A record's six 16-bit values would fit three words, but three-word texels (R32G32B32_UINT)
  // measured no faster on lavapipe than four (the scan preset, AMD EPYC): 16-byte records.
  constexpr std::uint32_t w = 4;
  const std::size_t recordWords = std::size_t(w) * e.recordTexels;
  e.records.assign(std::max<std::uint64_t>(offset + plan.denseEntries, 1) * recordWords, 0u);
  e.denseOf.assign(targetCount, UINT32_MAX);
  std::uint64_t denseCursor = offset;
  for (std::uint32_t t = 0; t < targetCount; ++t) {
    const TargetQuantizers& tq = q[t];
    const TargetPlan& p = plan.targets[t];
    e.steps.emplace_back(tq.position.step, tq.normal.step, tq.tangent.step, 0.0f);
    e.stored.push_back(p.stored);
    if (p.dense) {
      e.denseOf[t] = static_cast<std::uint32_t>(e.dense.size());
      e.dense.push_back({t, static_cast<std::uint32_t>(denseCursor), p.firstVertex, p.vertices});
    }
    for (const SparseDelta& d : mesh.targets[t].deltas) {
      if (tq.isZero(d)) continue;
      e.moves[std::size_t(d.vertex) * e.maskWords + t / 32] |= 1u << (t % 32);
      std::uint64_t record = 0;
      if (p.dense) {
        record = denseCursor + (d.vertex - p.firstVertex);
      } else {
        e.table[std::size_t(d.vertex) * stride + 1 + t / 32] |= 1u << (t % 32);
        record = cursor[d.vertex]++;
      }
      writeRecord(&e.records[std::size_t(record) * recordWords], tq, d, tangents);
    }
    if (p.dense) denseCursor += p.vertices;
  }
  return e;
}

}  // namespace sparsemorph::detail
