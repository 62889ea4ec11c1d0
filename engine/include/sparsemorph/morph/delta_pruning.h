#pragma once
// Deltas that add nothing, and deltas too small to matter.
//
// Exact: a delta whose position, normal and tangent all quantize to zero in its target's 16-bit
// steps adds nothing to any vertex, so the evaluator never stores or dispatches it (the output
// is bit-identical; storedDeltaCount() says how many remain). Lossy, on request: OBJ exports and
// DCC tools write float noise on vertices that do not move (1e-7 of the model and below), and a
// user-set epsilon drops the deltas smaller than it before upload, with the error it causes.
#include <cstdint>
#include <string>

#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph {

// The deltas of `target` the sparse evaluator stores: those with a nonzero quantized component.
// `tangents`: the mesh has tangents (their deltas count too).
std::uint64_t storedDeltaCount(const MorphTarget& target, bool tangents);

struct DeltaEpsilon {
  double value = 0.0;     // 0: keep every delta
  bool relative = false;  // value is a fraction of the base's bounding-box diagonal
};

// Parses "1e-5" (model units) or "0.01%" (percent of the bounding-box diagonal); throws Error
// naming `option` for a negative, non-finite or malformed value.
DeltaEpsilon parseDeltaEpsilon(const std::string& option, const std::string& text);

struct PruneReport {
  std::uint64_t examined = 0;    // deltas before
  std::uint64_t dropped = 0;
  double positionEpsilon = 0.0;   // model units
  double directionEpsilon = 0.0;  // for unit normals and tangents: positionEpsilon / diagonal
  // The worst change the dropped deltas cause at one vertex with every target at weight 1
  // (the sum of the dropped |delta| there; scale by |w| for other weights).
  double maxPositionError = 0.0;
  double maxNormalError = 0.0;
};

// Drops every delta with |position| < positionEpsilon and |normal|, |tangent| < directionEpsilon
// (the same fraction of a unit vector as the position epsilon is of the bounding-box diagonal).
PruneReport pruneSmallDeltas(MorphMesh& mesh, const DeltaEpsilon& epsilon);

// "epsilon 1e-05 (0.001% of the diagonal): dropped 12 of 340 deltas; worst error at weight 1:
// position 2.1e-05, normal 3e-06".
std::string describePrune(const PruneReport& report);

}  // namespace sparsemorph
