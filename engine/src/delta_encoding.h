#pragma once
// Sparse targets -> the GPU's 16-byte delta records and target table (layout in
// shaders/morph_interface.h), split into storage-buffer segments. Pure CPU code, tested directly.
#include <array>
#include <cstdint>
#include <vector>

#include "morph_interface.h"
#include "sparsemorph/morph_mesh.h"

namespace sparsemorph::detail {

using DeltaRecord = std::array<std::uint32_t, 4>;

struct EncodedDeltas {
  std::vector<gpu::TargetInfo> targets;            // one per mesh target
  std::vector<std::vector<DeltaRecord>> segments;  // each fits one binding
};

// Quantizes every target to 16-bit multiples of its own step (largest |component| / 32767) and
// packs targets whole into segments of at most maxSegmentRecords records. Throws Error naming the
// mesh and the limit when a target exceeds one segment or more than maxSegments are needed.
EncodedDeltas encodeDeltas(const MorphMesh& mesh, std::uint64_t maxSegmentRecords, std::uint32_t maxSegments);

// The delta a record stands for (what the GPU adds per unit weight).
SparseDelta decodeRecord(const DeltaRecord& record, const gpu::TargetInfo& info);

}  // namespace sparsemorph::detail
