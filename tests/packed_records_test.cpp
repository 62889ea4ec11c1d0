// Packed records (engine/src/morph/packed_records.h; layout in shaders/morph_interface.h): the
// stream gives back every record bit for bit (the CPU decoder mirrors the shader's arithmetic),
// at the sizes the layout states, and encodeDeltas' packed segments hold the same records as its
// plain ones, dense rows starting at a batch boundary.
#include <filesystem>
#include <random>

#include <gtest/gtest.h>
#include <sparsemorph/assets/load_asset.h>
#include <sparsemorph/error.h>
#include <sparsemorph/morph/procedural_mesh.h>

#include "morph/delta_encoding.h"
#include "morph/packed_records.h"

namespace sparsemorph {
namespace {

std::uint32_t pack16(int lo, int hi) { return (std::uint32_t(lo) & 0xFFFFu) | (std::uint32_t(hi) << 16); }

// `count` records with strictly increasing indices (steps up to maxStep) and 16-bit values drawn
// from [-range, range].
std::vector<std::uint32_t> randomRecords(std::size_t count, std::uint32_t maxStep, int range, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> step(1, maxStep);
  std::uniform_int_distribution<int> value(-range, range);
  std::vector<std::uint32_t> r;
  std::uint32_t index = step(rng) - 1;
  for (std::size_t i = 0; i < count; ++i) {
    r.insert(r.end(), {index, pack16(value(rng), value(rng)), pack16(value(rng), value(rng)), pack16(value(rng), value(rng))});
    index += step(rng);
  }
  return r;
}

TEST(PackedRecords, EveryRecordComesBackBitForBit) {
  for (const std::size_t count : {0, 1, 2, 63, 64, 65, 129, 1000}) {
    for (const auto& [maxStep, range] : {std::pair{1u, 0}, {1u, 3}, {7u, 300}, {100000u, 32768}, {1u << 21, 32767}}) {
      SCOPED_TRACE(std::to_string(count) + " records, steps to " + std::to_string(maxStep) + ", values to " +
                   std::to_string(range));
      const std::vector<std::uint32_t> records = randomRecords(count, maxStep, range, std::uint32_t(count) + maxStep);
      const std::vector<std::uint32_t> stream = detail::packRecords(records);
      EXPECT_EQ(stream.size() % 4, 0u) << "whole uvec4";
      EXPECT_EQ(detail::unpackRecords(stream, static_cast<std::uint32_t>(count)), records);
    }
  }
}

TEST(PackedRecords, TheExtremesOfEveryFieldSurvive) {
  // Values jumping between -32768 and 32767 (differences of +-65535, 17 bits), index steps of
  // 2^31 and the largest index: every width at its bound.
  std::vector<std::uint32_t> records;
  const std::uint32_t indices[] = {0u, 1u, 0x80000001u, 0xFFFFFFFEu, 0xFFFFFFFFu};
  for (std::uint32_t i = 0; i < 5; ++i) {
    const int v = i % 2 ? 32767 : -32768;
    records.insert(records.end(), {indices[i], pack16(v, -v - 1), pack16(-v - 1, v), pack16(v, v)});
  }
  EXPECT_EQ(detail::unpackRecords(detail::packRecords(records), 5), records);
}

TEST(PackedRecords, ABatchOfEqualStepsIsItsHeaderAlone) {
  // A dense row of 640 vertices whose values repeat: every difference is zero and every index
  // step 1, so each of the 10 batches is its header uvec4 alone, after 3 uvec4 of batch offsets.
  std::vector<std::uint32_t> records;
  for (std::uint32_t v = 0; v < 640; ++v) records.insert(records.end(), {1000 + v, pack16(5, -5), pack16(7, 0), 0u});
  const std::vector<std::uint32_t> stream = detail::packRecords(records);
  EXPECT_EQ(stream.size(), (3 + 10 * SM_PACKED_HEADER_TEXELS) * 4u);
  EXPECT_EQ(detail::unpackRecords(stream, 640), records);
  // Each batch's offset (uvec4 from the stream's start) in the table before them.
  for (std::uint32_t b = 0; b < 10; ++b) EXPECT_EQ(stream[b], 3 + b * SM_PACKED_HEADER_TEXELS);
}

TEST(PackedRecords, AJumpWidensOnlyItsGroup) {
  // 64 entries of index steps 1 and equal values but for entry 50, whose first value is 1000 more
  // (differences +1000 and -1000: zigzagged 2000 and 1999, 11 bits): only group 3 (entries
  // 48..63) pays them, 16 entries of 11 bits in 2 uvec4, where widths per batch would take 6.
  std::vector<std::uint32_t> records;
  for (std::uint32_t v = 0; v < 64; ++v) records.insert(records.end(), {v, pack16(v == 50 ? 1003 : 3, -9), 0u, 0u});
  const std::vector<std::uint32_t> stream = detail::packRecords(records);
  EXPECT_EQ(stream.size(), (1 + SM_PACKED_HEADER_TEXELS + 2) * 4u);
  const std::uint32_t* widths = stream.data() + 4 * (1 + 1);  // after the offsets and H0
  EXPECT_EQ(widths[0], 0u);
  EXPECT_EQ(widths[1], 0u);
  EXPECT_EQ(widths[2], 0u);
  EXPECT_EQ(widths[3], 11u << 5) << "field 1 (the first 16-bit value): 11 bits, the rest none";
  EXPECT_EQ(detail::unpackRecords(stream, 64), records);
}

TEST(PackedRecords, AnIndexThatDoesNotIncreaseIsRefused) {
  std::vector<std::uint32_t> records = randomRecords(10, 3, 100, 7);
  records[5 * 4] = records[4 * 4];
  try {
    detail::packRecords(records);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not increase"), std::string::npos) << e.what();
  }
}

void expectSameRecords(const MorphMesh& mesh, double denseAbove, std::uint64_t segmentBytes) {
  const detail::EncodedDeltas plain = detail::encodeDeltas(mesh, segmentBytes, 8, denseAbove, false);
  const detail::EncodedDeltas packed = detail::encodeDeltas(mesh, segmentBytes, 8, denseAbove, true);
  ASSERT_TRUE(packed.packed);
  ASSERT_EQ(packed.targets.size(), plain.targets.size());
  EXPECT_EQ(packed.denseTargets, plain.denseTargets);
  EXPECT_EQ(packed.zeroDeltas, plain.zeroDeltas);
  std::uint64_t plainBytes = 0, packedBytes = 0;
  for (const auto& s : plain.segments) plainBytes += s.size() * 4;
  for (const auto& s : packed.segments) {
    packedBytes += s.size() * 4;
    EXPECT_LE(s.size() * 4, segmentBytes) << "the tail fits the binding";
    ASSERT_GE(s.size(), SM_PACKED_TAIL_TEXELS * 4u);
    for (std::size_t w = s.size() - SM_PACKED_TAIL_TEXELS * 4; w < s.size(); ++w) EXPECT_EQ(s[w], 0u) << "the tail";
  }
  EXPECT_EQ(packed.denseBytes + packed.sparseBytes + packed.segments.size() * SM_PACKED_TAIL_TEXELS * 16, packedBytes);
  EXPECT_LT(packedBytes, plainBytes);
  for (std::size_t t = 0; t < plain.targets.size(); ++t) {
    SCOPED_TRACE("target " + std::to_string(t));
    const gpu::TargetInfo &a = plain.targets[t], &b = packed.targets[t];
    EXPECT_EQ(a.dense, b.dense);
    std::vector<std::uint32_t> want = detail::plainRecords(plain, a);
    if (a.dense) {
      // The packed row starts at the batch boundary below, with zero records up to the plain row's first.
      EXPECT_EQ(b.firstVertex % SM_PACKED_BATCH, 0u);
      EXPECT_EQ(b.firstVertex, a.firstVertex - a.firstVertex % SM_PACKED_BATCH);
      std::vector<std::uint32_t> lead;
      for (std::uint32_t v = b.firstVertex; v < a.firstVertex; ++v) lead.insert(lead.end(), {v, 0u, 0u, 0u});
      want.insert(want.begin(), lead.begin(), lead.end());
    }
    EXPECT_EQ(b.deltaCount * 4u, want.size());
    EXPECT_EQ(detail::plainRecords(packed, b), want);
  }
}

TEST(PackedRecords, PackedSegmentsHoldThePlainRecords) {
  const MorphMesh scanLike = makeProceduralMesh({.vertices = 6000, .targets = 20, .density = 0.02, .densityMax = 0.6, .seed = 3});
  for (const double denseAbove : {1.0, 0.1}) {
    SCOPED_TRACE("dense above " + std::to_string(denseAbove));
    expectSameRecords(scanLike, denseAbove, 1ull << 30);
    expectSameRecords(scanLike, denseAbove, 256 * 1024);  // several segments
  }
  const std::filesystem::path head = std::filesystem::path(SPARSEMORPH_ASSETS_DIR) / "head" / "head.glb";
  const MorphAsset asset = loadGltf(head);
  expectSameRecords(asset.meshes.at(0).primitives.at(0).geometry, 0.1, 1ull << 30);
}

TEST(PackedRecords, TheHeadsRecordsTakeAtMostEightBytesADelta) {
  // Issue 32's goal for the bundled head (plain records: 16): its packed batches, header and
  // offsets included, over its stored deltas. The first layout (widths per batch) took 8.6.
  const MorphAsset asset = loadGltf(std::filesystem::path(SPARSEMORPH_ASSETS_DIR) / "head" / "head.glb");
  const MorphMesh& head = asset.meshes.at(0).primitives.at(0).geometry;
  const detail::EncodedDeltas packed = detail::encodeDeltas(head, 1ull << 30, 8, 0.25, true);
  std::uint64_t deltas = 0;
  for (const MorphTarget& t : head.targets) deltas += t.deltas.size();
  ASSERT_GT(deltas, 0u);
  EXPECT_LE(double(packed.denseBytes + packed.sparseBytes) / double(deltas), 8.0);
}

TEST(PackedRecords, MeshesWithTangentsKeepTheirRecords) {
  const MorphMesh mesh = makeProceduralMesh({.vertices = 2000, .targets = 4, .density = 0.1, .tangents = true});
  const detail::EncodedDeltas e = detail::encodeDeltas(mesh, 1ull << 30, 8, 1.0, true);
  EXPECT_FALSE(e.packed);
  EXPECT_EQ(e.recordWords * 4u, unsigned(SM_TANGENT_RECORD_BYTES));
  EXPECT_EQ(e.segments.at(0).size() * 4, e.storedDeltas * SM_TANGENT_RECORD_BYTES);
}

}  // namespace
}  // namespace sparsemorph
