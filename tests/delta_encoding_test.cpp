// Quantization and segment packing of delta records (white box: engine/src/delta_encoding.h).
#include <array>
#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sparsemorph/error.h>
#include <sparsemorph/morph/delta_pruning.h>
#include <sparsemorph/morph/procedural_mesh.h>

#include "morph/delta_encoding.h"
#include "morph_interface.h"

namespace sparsemorph {
namespace {

using ::testing::HasSubstr;

TEST(DeltaEncoding, RoundTripErrorIsAtMostHalfAStep) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 3000, .targets = 12, .density = 0.3, .seed = 5});
  const detail::EncodedDeltas enc = detail::encodeDeltas(mesh, 1u << 24, SM_MAX_SEGMENTS);
  ASSERT_EQ(enc.segments.size(), 1u);
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    const gpu::TargetInfo& info = enc.targets[t];
    ASSERT_EQ(info.deltaCount, mesh.targets[t].deltas.size());
    float maxAbs = 0.0f;
    for (std::size_t d = 0; d < mesh.targets[t].deltas.size(); ++d) {
      const SparseDelta& want = mesh.targets[t].deltas[d];
      const SparseDelta got = detail::decodeRecord(enc, 0, info.firstDelta + d, info);
      EXPECT_EQ(got.vertex, want.vertex);
      for (int c = 0; c < 3; ++c) {
        // Half a step, plus the fp32 rounding of q * step in decodeRecord.
        EXPECT_LE(std::fabs(got.position[c] - want.position[c]),
                  info.positionStep * 0.5f + std::ldexp(std::fabs(want.position[c]), -23));
        EXPECT_LE(std::fabs(got.normal[c] - want.normal[c]),
                  info.normalStep * 0.5f + std::ldexp(std::fabs(want.normal[c]), -23));
        maxAbs = std::max(maxAbs, std::fabs(want.position[c]));
      }
    }
    EXPECT_GE(info.positionBound, maxAbs);  // the compact pass relies on it
    EXPECT_NEAR(info.positionStep, maxAbs / SM_QUANT_MAX, maxAbs * 1e-7);
  }
}

TEST(DeltaEncoding, PacksWholeTargetsIntoSegments) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 1000, .targets = 10, .density = 0.1, .seed = 2});
  // 100 deltas per target, 250 (of 16 bytes) per segment: two targets a segment, five segments.
  const detail::EncodedDeltas enc = detail::encodeDeltas(mesh, 250 * 16, SM_MAX_SEGMENTS);
  ASSERT_EQ(enc.segments.size(), 5u);
  for (std::size_t t = 0; t < 10; ++t) {
    EXPECT_EQ(enc.targets[t].segment, t / 2);
    EXPECT_EQ(enc.targets[t].firstDelta, (t % 2) * 100);
  }
}

TEST(DeltaEncoding, RefusesATargetLargerThanOneBinding) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 1000, .targets = 2, .density = 0.5, .seed = 2});
  EXPECT_THAT([&] { detail::encodeDeltas(mesh, 100 * 16, SM_MAX_SEGMENTS); },
              ::testing::ThrowsMessage<Error>(HasSubstr("more than one storage-buffer binding holds")));
}

TEST(DeltaEncoding, RefusesMoreSegmentsThanBindings) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 1000, .targets = 9, .density = 0.1, .seed = 2});
  EXPECT_THAT([&] { detail::encodeDeltas(mesh, 100 * 16, 8); },
              ::testing::ThrowsMessage<Error>(HasSubstr("need more than 8 storage-buffer bindings")));
}

TEST(DeltaEncoding, TangentMeshesGet32ByteRecords) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 4, .density = 0.2, .seed = 3, .tangents = true});
  ASSERT_EQ(mesh.tangents.size(), 2000u);
  const detail::EncodedDeltas enc = detail::encodeDeltas(mesh, 1u << 24, SM_MAX_SEGMENTS);
  EXPECT_EQ(enc.recordWords, 8u);
  EXPECT_EQ(enc.segments[0].size(), mesh.totalDeltaCount() * 8);
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    const gpu::TargetInfo& info = enc.targets[t];
    EXPECT_GT(info.tangentStep, 0.0f);
    for (std::size_t d = 0; d < mesh.targets[t].deltas.size(); ++d) {
      const SparseDelta got = detail::decodeRecord(enc, 0, info.firstDelta + static_cast<std::uint32_t>(d), info);
      const SparseDelta& want = mesh.targets[t].deltas[d];
      for (int c = 0; c < 3; ++c) {
        EXPECT_LE(std::fabs(got.tangent[c] - want.tangent[c]),
                  info.tangentStep * 0.5f + std::ldexp(std::fabs(want.tangent[c]), -23));
      }
    }
  }
}

TEST(AccumulatorPacking, PackedSumsDecodeToExactSums) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> value(-40000, 40000);
  for (int trial = 0; trial < 200; ++trial) {
    std::uint64_t sum = 0;
    std::int64_t want[3] = {0, 0, 0};
    for (int k = 0; k < 25; ++k) {  // 25 * 40000 < 2^20: every field stays in range
      const int c[3] = {value(rng), value(rng), value(rng)};
      sum += gpu::sm_pack_accum(c[0], c[1], c[2]);
      for (int i = 0; i < 3; ++i) want[i] += c[i];
    }
    for (unsigned i = 0; i < 3; ++i) ASSERT_EQ(gpu::sm_accum_field(sum, i), want[i]) << "trial " << trial;
  }
}

TEST(AccumulatorPacking, ExtremesOfTheRange) {
  const std::int64_t hi = (1 << 20) - 1;
  EXPECT_EQ(gpu::sm_accum_field(gpu::sm_pack_accum(hi, -hi, hi), 0), hi);
  EXPECT_EQ(gpu::sm_accum_field(gpu::sm_pack_accum(hi, -hi, hi), 1), -hi);
  EXPECT_EQ(gpu::sm_accum_field(gpu::sm_pack_accum(-hi, hi, -(2 * hi)), 2), -(2 * hi));
}

// The 32-bit decode the shaders use must give exactly the 64-bit fields, carries included.
TEST(AccumulatorPacking, ThirtyTwoBitDecodeEqualsTheSixtyFourBitOne) {
  std::mt19937_64 rng(7);
  const std::int64_t r01 = (1 << 20) - 1;
  const std::int64_t r2 = (1 << 21) - 1;
  std::uniform_int_distribution<std::int64_t> small(-r01, r01), large(-r2, r2), tiny(-3, 3);
  std::vector<std::array<std::int64_t, 3>> cases = {{0, 0, 0}, {r01, -r01, r2}, {-r01, r01, -r2}, {-1, -1, -1},
                                                    {1, -1, 1},  {-1, 0, 0},     {0, -1, 0},       {-r01, -r01, -r2}};
  for (int i = 0; i < 20000; ++i) cases.push_back({small(rng), small(rng), large(rng)});
  for (int i = 0; i < 2000; ++i) cases.push_back({tiny(rng), tiny(rng), tiny(rng)});
  for (const auto& c : cases) {
    const std::uint64_t sum = gpu::sm_pack_accum(c[0], c[1], c[2]);
    const auto lo = static_cast<std::uint32_t>(sum);
    const auto hi = static_cast<std::uint32_t>(sum >> 32);
    for (std::uint32_t k = 0; k < 3; ++k) {
      ASSERT_EQ(gpu::sm_accum_field32(lo, hi, k), gpu::sm_accum_field(sum, k)) << c[0] << " " << c[1] << " " << c[2];
      ASSERT_EQ(gpu::sm_accum_field32(lo, hi, k), c[k]);
    }
  }
}

}  // namespace
}  // namespace sparsemorph

namespace sparsemorph {
namespace {

MorphMesh unitBoxWithNoise() {
  MorphMesh m;
  m.name = "box";
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 1}};
  m.normals.assign(4, glm::vec3(0, 0, 1));
  // Diagonal sqrt(3). Target a: one real move, noise on two vertices; target b: noise on vertex 2.
  m.targets.push_back({"a",
                       {{0, {0, 0, 0.5f}, {0, 0.1f, 0}},
                        {1, {2e-6f, 0, 0}, {0, 0, 1e-7f}},
                        {2, {0, -3e-6f, 0}, {0, 0, 0}}}});
  m.targets.push_back({"b", {{2, {0, 4e-6f, 0}, {0, 0, 0}}, {3, {0, 0.2f, 0}, {0, 0, 0}}}});
  return m;
}

TEST(DeltaPruning, DropsDeltasBelowTheEpsilonAndReportsTheWorstError) {
  MorphMesh m = unitBoxWithNoise();
  const PruneReport r = pruneSmallDeltas(m, {1e-5, false});
  EXPECT_EQ(r.examined, 5u);
  EXPECT_EQ(r.dropped, 3u);
  EXPECT_DOUBLE_EQ(r.positionEpsilon, 1e-5);
  EXPECT_NEAR(r.directionEpsilon, 1e-5 / std::sqrt(3.0), 1e-12);
  // Vertex 2 lost 3e-6 from a and 4e-6 from b: 7e-6 with both at weight 1.
  EXPECT_NEAR(r.maxPositionError, 7e-6, 1e-9);
  EXPECT_NEAR(r.maxNormalError, 1e-7, 1e-10);
  ASSERT_EQ(m.targets[0].deltas.size(), 1u);
  EXPECT_EQ(m.targets[0].deltas[0].vertex, 0u);
  ASSERT_EQ(m.targets[1].deltas.size(), 1u);
  EXPECT_EQ(m.targets[1].deltas[0].vertex, 3u);
  validate(m);  // still sorted and in range
}

TEST(DeltaPruning, ARelativeEpsilonIsAFractionOfTheDiagonalAndZeroKeepsAll) {
  MorphMesh m = unitBoxWithNoise();
  const DeltaEpsilon e = parseDeltaEpsilon("--epsilon", "0.0002%");  // 2e-6 of sqrt(3) = 3.46e-6
  EXPECT_TRUE(e.relative);
  const PruneReport r = pruneSmallDeltas(m, e);
  EXPECT_NEAR(r.positionEpsilon, 2e-6 * std::sqrt(3.0), 1e-12);
  EXPECT_EQ(r.dropped, 2u);  // 2e-6 and 3e-6; 4e-6 stays
  MorphMesh all = unitBoxWithNoise();
  EXPECT_EQ(pruneSmallDeltas(all, parseDeltaEpsilon("--epsilon", "0")).dropped, 0u);
  EXPECT_EQ(all.totalDeltaCount(), 5u);
}

TEST(DeltaPruning, BadEpsilonsNameTheOption) {
  for (const char* bad : {"", "-1", "abc", "1e-5x", "nan", "inf", "%"}) {
    EXPECT_THROW(
        {
          try {
            parseDeltaEpsilon("--epsilon", bad);
          } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("--epsilon"), std::string::npos) << e.what();
            throw;
          }
        },
        Error)
        << bad;
  }
}

TEST(DeltaPruning, DeltasThatQuantizeToZeroAreNotEncoded) {
  MorphMesh m = unitBoxWithNoise();
  // In a's steps (0.5 / 32767 = 1.5e-5) the 2e-6 and 3e-6 noise rounds to 0; b's 4e-6 is
  // not zero in b's own steps (0.2 / 32767 = 6.1e-6 -> rounds to 1).
  EXPECT_EQ(storedDeltaCount(m.targets[0], false), 1u);
  EXPECT_EQ(storedDeltaCount(m.targets[1], false), 2u);
  const detail::EncodedDeltas e = detail::encodeDeltas(m, 1 << 20, 1);
  EXPECT_EQ(e.zeroDeltas, 2u);
  EXPECT_EQ(e.targets[0].deltaCount, 1u);
  EXPECT_EQ(e.targets[1].deltaCount, 2u);
  EXPECT_EQ(e.targets[1].firstDelta, 1u);
  EXPECT_EQ(e.segments[0].size(), 3u * e.recordWords);
}

}  // namespace
}  // namespace sparsemorph
