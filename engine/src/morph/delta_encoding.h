#pragma once
// Sparse targets -> the GPU's delta records and target table (layout in shaders/morph_interface.h),
// split into storage-buffer segments. Pure CPU code, tested directly.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "morph_interface.h"
#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph::detail {

// 16-bit quantization of one target's components: value ~= q * step with |q| <= SM_QUANT_MAX.
struct Quantizer {
  float step = 0.0f;
  float bound = 0.0f;  // >= |q| * step for every |q| <= SM_QUANT_MAX

  explicit Quantizer(float maxAbs);
  std::uint32_t quantize(float value) const;  // the 16-bit two's-complement pattern of q
};

// The largest |component| of one member (position, normal, tangent) over a target's deltas.
float maxAbsComponent(const MorphTarget& target, glm::vec3 SparseDelta::*member);

// One target's three quantizers. A delta whose every component quantizes to 0 adds nothing.
struct TargetQuantizers {
  Quantizer position, normal, tangent;
  bool tangents;
  TargetQuantizers(const MorphTarget& target, bool withTangents);
  bool isZero(const SparseDelta& d) const;
  // The delta's quantized values as the records' words (morph_interface.h, and the sparse-vertex
  // records, which lack the index): px | py << 16, pz | nx << 16, ny | nz << 16, tx | ty << 16, tz.
  std::array<std::uint32_t, 5> packed(const SparseDelta& d) const;
};

struct EncodedDeltas {
  std::uint32_t recordWords = SM_RECORD_BYTES / 4;  // uint32 words per delta (SM_TANGENT_RECORD_BYTES / 4 with tangents)
  bool packed = false;                               // the segments hold packed batches (morph/packed_records.h)
  std::vector<gpu::TargetInfo> targets;              // one per mesh target
  std::vector<std::vector<std::uint32_t>> segments;  // each fits one binding
  std::uint64_t storedDeltas = 0;                    // records of all targets (a dense row's every entry)
  std::uint64_t denseBytes = 0;                      // the dense rows' share of the segments
  std::uint64_t sparseBytes = 0;                     // the sparse records'
  std::uint64_t zeroDeltas = 0;                      // deltas left out: every component quantized to 0
  std::uint32_t denseTargets = 0;                    // targets stored as dense rows
  std::uint64_t denseRecords = 0;                    // their records (zeros where a row's vertex does not move)
};

// Quantizes every target to 16-bit multiples of its own steps (largest |component| / 32767) and
// packs targets whole into segments (leaving out deltas that quantize to zero) of at most maxSegmentBytes. Meshes with tangents get 32-byte
// records. Throws Error naming the mesh and the limit when a target exceeds one segment or more
// than maxSegments are needed.
// Targets that move more than `denseAbove` of the vertices (morph/target_encoding.h) are dense
// rows: a record for every vertex of their range (TargetInfo.dense); 1: none.
// `packed`: a mesh without tangents stores packed batches (morph_interface.h), its dense rows
// starting at multiples of SM_PACKED_BATCH; a mesh with tangents keeps its 32-byte records.
EncodedDeltas encodeDeltas(const MorphMesh& mesh, std::uint64_t maxSegmentBytes, std::uint32_t maxSegments,
                           double denseAbove = 1.0, bool packed = false);

// One target's records as 16-byte (32 with tangents) records, unpacked where they are packed.
std::vector<std::uint32_t> plainRecords(const EncodedDeltas& encoded, const gpu::TargetInfo& info);

// The delta record `index` of `segment` stands for (what the GPU adds per unit weight).
SparseDelta decodeRecord(const EncodedDeltas& encoded, std::uint32_t segment, std::uint32_t index,
                         const gpu::TargetInfo& info);

}  // namespace sparsemorph::detail
