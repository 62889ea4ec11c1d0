#include "util/text_format.h"
#include "morph/delta_encoding.h"

#include <algorithm>
#include <cmath>

#include "morph/packed_records.h"
#include "morph/target_encoding.h"
#include "vulkan/gpu_buffer.h"
#include "sparsemorph/error.h"

namespace sparsemorph::detail {
namespace {

std::uint32_t pack16(std::uint32_t lo, std::uint32_t hi) { return (lo & 0xFFFFu) | (hi << 16); }

// One target's records at the end of `segment`: a record per stored delta, or a dense row's
// record for every vertex of its range, in order (its index kept in x). Returns how many.
std::uint32_t appendRecords(const MorphTarget& target, const TargetQuantizers& quantizers, const TargetPlan& tp,
                            bool tangents, std::vector<std::uint32_t>& segment, std::uint64_t& zeroDeltas) {
  std::uint32_t stored = 0;
  std::uint32_t nextVertex = tp.firstVertex;
  const auto fillTo = [&](std::uint32_t vertex) {
    for (; nextVertex < vertex; ++nextVertex, ++stored) {
      segment.insert(segment.end(), {nextVertex, 0u, 0u, 0u});
      if (tangents) segment.insert(segment.end(), {0u, 0u, 0u, 0u});
    }
  };
  for (const SparseDelta& d : target.deltas) {
    // Exact: it would add 0 to every field of its vertex's sums.
    if (quantizers.isZero(d)) {
      ++zeroDeltas;
      continue;
    }
    if (tp.dense) {
      fillTo(d.vertex);
      ++nextVertex;
    }
    ++stored;
    const std::array<std::uint32_t, 5> w = quantizers.packed(d);
    segment.insert(segment.end(), {d.vertex, w[0], w[1], w[2]});
    if (tangents) segment.insert(segment.end(), {w[3], w[4], 0u, 0u});
  }
  return stored;
}

}  // namespace

Quantizer::Quantizer(float maxAbs) {
  if (maxAbs > 0.0f) {
    step = maxAbs / SM_QUANT_MAX;
    bound = std::nextafter(static_cast<float>(static_cast<double>(step) * SM_QUANT_MAX), INFINITY);
  }
}

std::uint32_t Quantizer::quantize(float value) const {
  if (step == 0.0f) return 0;
  // nearbyint rounds to nearest, ties to even (the default floating-point environment).
  const float q = std::clamp(std::nearbyint(value / step), float(-SM_QUANT_MAX), float(SM_QUANT_MAX));
  return static_cast<std::uint16_t>(static_cast<std::int16_t>(q));
}

TargetQuantizers::TargetQuantizers(const MorphTarget& target, bool withTangents)
    : position(maxAbsComponent(target, &SparseDelta::position)),
      normal(maxAbsComponent(target, &SparseDelta::normal)),
      tangent(withTangents ? maxAbsComponent(target, &SparseDelta::tangent) : 0.0f),
      tangents(withTangents) {}

bool TargetQuantizers::isZero(const SparseDelta& d) const {
  for (int c = 0; c < 3; ++c) {
    if (position.quantize(d.position[c]) != 0 || normal.quantize(d.normal[c]) != 0) return false;
    if (tangents && tangent.quantize(d.tangent[c]) != 0) return false;
  }
  return true;
}

std::array<std::uint32_t, 5> TargetQuantizers::packed(const SparseDelta& d) const {
  return {pack16(position.quantize(d.position.x), position.quantize(d.position.y)),
          pack16(position.quantize(d.position.z), normal.quantize(d.normal.x)),
          pack16(normal.quantize(d.normal.y), normal.quantize(d.normal.z)),
          pack16(tangent.quantize(d.tangent.x), tangent.quantize(d.tangent.y)), tangent.quantize(d.tangent.z) & 0xFFFFu};
}

float maxAbsComponent(const MorphTarget& target, glm::vec3 SparseDelta::*member) {
  float m = 0.0f;
  for (const SparseDelta& d : target.deltas) {
    for (int c = 0; c < 3; ++c) m = std::max(m, std::fabs((d.*member)[c]));
  }
  return m;
}

EncodedDeltas encodeDeltas(const MorphMesh& mesh, std::uint64_t maxSegmentBytes, std::uint32_t maxSegments,
                           double denseAbove, bool packed) {
  const std::string where = mesh.name.empty() ? std::string("mesh") : mesh.name;
  EncodedDeltas out;
  const bool tangents = !mesh.tangents.empty();
  out.packed = packed && !tangents;
  out.recordWords = (tangents ? SM_TANGENT_RECORD_BYTES : SM_RECORD_BYTES) / 4;
  // Packed segments end with SM_PACKED_TAIL_TEXELS zero uvec4 (morph_interface.h).
  const std::uint64_t tailWords = out.packed ? SM_PACKED_TAIL_TEXELS * 4 : 0;
  const std::uint64_t segmentWords = maxSegmentBytes / 4 > tailWords ? maxSegmentBytes / 4 - tailWords : 0;
  out.targets.resize(mesh.targets.size());
  std::vector<TargetQuantizers> allQuantizers;
  for (const MorphTarget& target : mesh.targets) allQuantizers.emplace_back(target, tangents);
  EncodingPlan plan = planEncodings(mesh, allQuantizers, denseAbove, UINT32_MAX, kComputeMinFill);
  std::vector<std::uint32_t> records;
  for (std::size_t t = 0; t < mesh.targets.size(); ++t) {
    const MorphTarget& target = mesh.targets[t];
    TargetPlan& tp = plan.targets[t];
    if (tp.dense && out.packed) {
      // A packed row starts at a batch boundary: the dense pass's lanes then meet its batches whole.
      tp.vertices += tp.firstVertex % SM_PACKED_BATCH;
      tp.firstVertex -= tp.firstVertex % SM_PACKED_BATCH;
    }
    if (tp.dense && std::uint64_t(tp.vertices) * out.recordWords > segmentWords) tp.dense = false;  // its records may still fit one binding
    records.clear();
    const std::uint32_t stored = appendRecords(target, allQuantizers[t], tp, tangents, records, out.zeroDeltas);
    const std::vector<std::uint32_t> stream = out.packed ? packRecords(records) : std::vector<std::uint32_t>{};
    const std::vector<std::uint32_t>& words = out.packed ? stream : records;
    if (words.size() > segmentWords) {
      throw Error(where + ": target " + std::to_string(t) + " '" + target.name + "' has " + std::to_string(stored) +
                  " deltas (" + util::formatBytes(words.size() * 4) +
                  "), more than one storage-buffer binding holds (" + util::formatBytes(maxSegmentBytes) +
                  ", maxStorageBufferRange)");
    }
    if (out.segments.empty() || out.segments.back().size() + words.size() > segmentWords) {
      if (out.segments.size() == maxSegments) {
        throw Error(where + ": the sparse deltas (" +
                    util::formatBytes(mesh.totalDeltaCount() * out.recordWords * 4) + ") need more than " +
                    std::to_string(maxSegments) + " storage-buffer bindings of " +
                    util::formatBytes(segmentWords * 4) + " each; the limit is " +
                    util::formatBytes(segmentWords * 4 * maxSegments));
      }
      out.segments.emplace_back();
    }
    gpu::TargetInfo& info = out.targets[t];
    info.segment = static_cast<std::uint32_t>(out.segments.size() - 1);
    info.firstDelta = static_cast<std::uint32_t>(out.segments.back().size() / (out.packed ? 4 : out.recordWords));
    out.segments.back().insert(out.segments.back().end(), words.begin(), words.end());
    const TargetQuantizers& q = allQuantizers[t];
    info.positionStep = q.position.step;
    info.normalStep = q.normal.step;
    info.positionBound = q.position.bound;
    info.normalBound = q.normal.bound;
    info.tangentStep = q.tangent.step;
    info.tangentBound = q.tangent.bound;
    info.deltaCount = stored;
    out.storedDeltas += stored;
    if (tp.dense) {
      info.dense = 1;
      info.firstVertex = tp.firstVertex;
      ++out.denseTargets;
      out.denseRecords += stored;
      out.denseBytes += words.size() * 4;
    } else {
      out.sparseBytes += words.size() * 4;
    }
  }
  for (auto& segment : out.segments) segment.resize(segment.size() + tailWords, 0u);
  return out;
}

std::vector<std::uint32_t> plainRecords(const EncodedDeltas& encoded, const gpu::TargetInfo& info) {
  const std::vector<std::uint32_t>& segment = encoded.segments.at(info.segment);
  if (encoded.packed) {
    return unpackRecords(std::span(segment).subspan(std::size_t(info.firstDelta) * 4), info.deltaCount);
  }
  const auto first = segment.begin() + std::ptrdiff_t(info.firstDelta) * encoded.recordWords;
  return {first, first + std::ptrdiff_t(info.deltaCount) * encoded.recordWords};
}

SparseDelta decodeRecord(const EncodedDeltas& encoded, std::uint32_t segment, std::uint32_t index,
                         const gpu::TargetInfo& info) {
  const std::uint32_t* r = encoded.segments.at(segment).data() + std::size_t(index) * encoded.recordWords;
  SparseDelta d;
  d.vertex = r[0];
  d.position =
      glm::vec3(gpu::sm_unpack_lo16(r[1]), gpu::sm_unpack_hi16(r[1]), gpu::sm_unpack_lo16(r[2])) * info.positionStep;
  d.normal =
      glm::vec3(gpu::sm_unpack_hi16(r[2]), gpu::sm_unpack_lo16(r[3]), gpu::sm_unpack_hi16(r[3])) * info.normalStep;
  if (encoded.recordWords * 4 == SM_TANGENT_RECORD_BYTES) {
    d.tangent =
        glm::vec3(gpu::sm_unpack_lo16(r[4]), gpu::sm_unpack_hi16(r[4]), gpu::sm_unpack_lo16(r[5])) * info.tangentStep;
  }
  return d;
}

}  // namespace sparsemorph::detail
