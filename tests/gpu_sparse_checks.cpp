// The sparse evaluator's white-box check: its output, decoded accumulator and compaction state
// against the CPU reference (apart from gpu_test_support.cpp, which external_method_tests builds
// from the installed headers alone).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "gpu_test_support.h"
#include "morph_interface.h"
#include "sparse_inspection.h"

namespace sparsemorph::test {

namespace {

// The tangent sums and morphed tangents of a mesh with tangents; none for the others.
void expectTangentsMatch(const MorphMesh& mesh, const MorphInstance& instance, const ReferencePose& ref,
                         const PrecisionBound& bound, const MorphStateInfo& state,
                         const std::vector<std::uint64_t>& accum, Comparison& c) {
  if (!mesh.tangents.empty()) {
    EXPECT_EQ(instance.accumulatorStride(), 3u);
    const std::vector<glm::vec4> tangents = instance.readOutputTangents();
    EXPECT_EQ(tangents.size(), mesh.vertexCount());
    std::size_t tangentFailures = 0;
    for (std::uint32_t v = 0; v < mesh.vertexCount() && v < tangents.size() && tangentFailures < 10; ++v) {
      const glm::dvec3 dt = decodeAccumulated(accum[3 * v + 2], state.tangentUnit);
      const glm::dvec3 m = glm::dvec3(glm::vec3(mesh.tangents[v])) + ref.tangentDeltas[v];
      const double len = std::sqrt(m.x * m.x + m.y * m.y + m.z * m.z);
      const double tTol = len > 1e-3 ? 4.0 * bound.tangent / len + 1e-6 : 2.0;
      for (int k = 0; k < 3; ++k) {
        const double eDt = std::fabs(dt[k] - ref.tangentDeltas[v][k]);
        const double eT = std::fabs(tangents[v][k] - ref.tangents[v][k]);
        c.maxTangentError = std::max(c.maxTangentError, eT);
        if (eDt > precisionTolerance(bound.tangent, dt[k], 22) || eT > tTol) {
          ++tangentFailures;
          ADD_FAILURE() << "vertex " << v << " tangent component " << k << ": delta error " << eDt << " (bound "
                        << bound.tangent << "), tangent error " << eT << " (tolerance " << tTol << ")";
        }
      }
      if (tangents[v].w != mesh.tangents[v].w) {
        ++tangentFailures;
        ADD_FAILURE() << "vertex " << v << ": tangent handedness changed";
      }
    }
  } else {
    EXPECT_EQ(instance.accumulatorStride(), 2u);
    EXPECT_TRUE(instance.readOutputTangents().empty());
  }
}

// What compact decided: its active targets, records and workgroups, from the mesh and the
// targets as stored (sparse records, or dense rows through the dense pass or as records).
void expectStateMatches(const MorphMesh& mesh, const MorphStateInfo& state, std::span<const float> weights,
                        float threshold) {
  std::uint32_t active = 0;
  std::uint32_t activeDeltas = 0;
  std::uint32_t groups = 0;
  std::uint32_t denseFirst = UINT32_MAX, denseEnd = 0;  // the span of the active dense rows
  std::uint32_t denseActive = 0, denseRecords = 0, denseAsSparse = 0;
  EXPECT_EQ(state.targets.size(), mesh.targets.size());
  for (std::size_t t = 0; t < mesh.targets.size() && t < state.targets.size(); ++t) {
    // The records the evaluator stores: deltas that quantize to zero are left out (delta_pruning.h);
    // a dense row holds every vertex from the first to the last of those.
    const auto n = static_cast<std::uint32_t>(storedDeltaCount(mesh.targets[t], !mesh.tangents.empty()));
    const MorphStateInfo::TargetRecords& stored = state.targets[t];
    if (stored.dense) {
      EXPECT_GE(stored.records, n) << "target " << t;
      EXPECT_LE(stored.firstVertex + stored.records, mesh.vertexCount()) << "target " << t;
    } else {
      EXPECT_EQ(stored.records, n) << "target " << t;
    }
    if (isActiveWeight(weights[t], threshold) && n > 0) {
      ++active;
      activeDeltas += stored.records;
      if (stored.dense) {
        denseFirst = std::min(denseFirst, stored.firstVertex);
        denseEnd = std::max(denseEnd, stored.firstVertex + stored.records);
        ++denseActive;
        denseRecords += stored.records;
        denseAsSparse += (stored.records + 255) / 256;
      } else {
        groups += (n + 255) / 256;
      }
    }
  }
  // The dense pass (one workgroup per 256 vertices of the span) where it reads at most
  // SM_DENSE_PASS_MAX_READS times the rows' records; otherwise the rows as sparse records.
  if (denseActive > 0) {
    const bool densePass = std::uint64_t(denseEnd - denseFirst) * denseActive <= std::uint64_t(SM_DENSE_PASS_MAX_READS) * denseRecords;
    groups += densePass ? (denseEnd - denseFirst + 255) / 256 : denseAsSparse;
  }
  EXPECT_EQ(state.activeCount, active);
  EXPECT_EQ(state.activeDeltaCount, activeDeltas);
  EXPECT_EQ(state.workgroupCount, groups);
  EXPECT_GE(std::uint64_t(state.dispatch[0]) * state.dispatch[1], groups);
}

}  // namespace

Comparison expectMatchesReference(const MorphMesh& mesh, const MorphInstance& instance, std::span<const float> weights,
                                  float threshold) {
  const ReferencePose ref = evaluateReference(mesh, weights, threshold);
  const PrecisionBound bound = precisionBound(mesh, weights, threshold);
  const MorphStateInfo state = SparseInspection::readState(instance);
  const std::vector<MorphVertex> out = instance.readOutput();
  const std::vector<std::uint64_t> accum = SparseInspection::readAccumulator(instance);

  expectStateMatches(mesh, state, weights, threshold);

  Comparison c;
  std::size_t failures = 0;
  for (std::uint32_t v = 0; v < mesh.vertexCount() && failures < 10; ++v) {
    const std::uint32_t stride = instance.accumulatorStride();
    const glm::dvec3 dp = decodeAccumulated(accum[stride * v], state.positionUnit);
    const glm::dvec3 dn = decodeAccumulated(accum[stride * v + 1], state.normalUnit);
    for (int k = 0; k < 3; ++k) {
      const double ePos = std::fabs(out[v].position[k] - ref.positions[v][k]);
      const double eDp = std::fabs(dp[k] - ref.positionDeltas[v][k]);
      const double eDn = std::fabs(dn[k] - ref.normalDeltas[v][k]);
      c.maxPositionError = std::max(c.maxPositionError, ePos);
      c.maxPositionDeltaError = std::max(c.maxPositionDeltaError, eDp);
      c.maxNormalDeltaError = std::max(c.maxNormalDeltaError, eDn);
      // The bound on the sums, plus fp32 rounding of decode (sum * unit) and of base + delta.
      const double posTol = precisionTolerance(bound.position, ref.positions[v][k]) +
                            std::ldexp(std::fabs(ref.positionDeltas[v][k]), -23);
      const bool ok = ePos <= posTol && eDp <= precisionTolerance(bound.position, dp[k], 22) &&
                      eDn <= precisionTolerance(bound.normal, dn[k], 22);
      if (!ok) {
        ++failures;
        ADD_FAILURE() << "vertex " << v << " component " << k << ": position error " << ePos << " (tolerance " << posTol
                      << "), position-delta error " << eDp << ", normal-delta error " << eDn << " (bounds "
                      << bound.position << ", " << bound.normal << ")";
      }
    }
    // Renormalization divides the unnormalized error by the length of the morphed normal.
    const glm::dvec3 m = glm::dvec3(mesh.normals[v]) + ref.normalDeltas[v];
    const double len = std::sqrt(m.x * m.x + m.y * m.y + m.z * m.z);
    const double nTol = len > 1e-3 ? 4.0 * bound.normal / len + 1e-6 : 2.0;
    for (int k = 0; k < 3; ++k) {
      const double eN = std::fabs(out[v].normal[k] - ref.normals[v][k]);
      c.maxNormalError = std::max(c.maxNormalError, eN);
      if (eN > nTol && failures < 10) {
        ++failures;
        ADD_FAILURE() << "vertex " << v << " normal component " << k << ": error " << eN << " > " << nTol;
      }
    }
  }
  expectTangentsMatch(mesh, instance, ref, bound, state, accum, c);
  return c;
}

void expectSameSums(const MorphMesh& mesh, MorphInstance& a, MorphInstance& b, std::span<const float> weights) {
  a.setWeights(weights);
  b.setWeights(weights);
  gpuContext().submitAndWait([&](VkCommandBuffer cmd) {
    a.record(cmd);
    b.record(cmd);
  });
  expectMatchesReference(mesh, a, weights);
  EXPECT_EQ(SparseInspection::readAccumulator(a), SparseInspection::readAccumulator(b)) << "the same integer sums";
  const std::vector<MorphVertex> va = a.readOutput(), vb = b.readOutput();
  EXPECT_EQ(std::memcmp(va.data(), vb.data(), va.size() * sizeof(MorphVertex)), 0);
}

}  // namespace sparsemorph::test
