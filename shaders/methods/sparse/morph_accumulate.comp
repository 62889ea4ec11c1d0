#version 460
// Pass 2, one indirect dispatch for the whole batch with the arguments compact wrote: every
// workgroup takes SM_DELTAS_PER_WORKGROUP consecutive deltas of one active target of one member
// and adds them into that member's packed fixed-point accumulator. Per delta: one 16-byte load
// and at most two 64-bit atomics, the fewest buffer accesses we found for a deterministic scatter.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "morph_interface.h"

layout(local_size_x = SM_ACCUMULATE_WG_SIZE) in;
// Some member of the batch has tangents; false compiles the tangent path out.
layout(constant_id = SM_SPEC_TANGENTS) const bool kTangents = false;

layout(set = 0, binding = SM_BINDING_ACTIVE, std430) readonly buffer Active { ActiveTarget activeTargets[]; };
layout(set = 0, binding = SM_BINDING_STATE, std430) readonly buffer State { MorphState batch; };  // slot 0
layout(set = 0, binding = SM_BINDING_ACCUM, std430) buffer Accum { uint64_t accum[]; };
layout(set = 0, binding = SM_BINDING_RANGES, std430) readonly buffer Ranges {
  uint64_t allocated;
  uint rangesPad[(SM_RANGES_HEADER_BYTES - 8) / 4];
  WorkRange ranges[];
};
layout(constant_id = SM_SPEC_STORAGE_RECORDS) const bool kStorageRecords = false;
layout(set = 0, binding = SM_BINDING_DELTAS, std430) readonly buffer Deltas { uvec4 records[]; } deltas[SM_MAX_SEGMENTS];
// llvmpipe reads a texel buffer with vector loads and a storage buffer lane by lane, a branch per
// lane (Mesa gallivm); the whole pass measured faster with texel records (morphbench, RESULTS.md).
layout(set = 0, binding = SM_BINDING_DELTA_TEXELS) uniform usamplerBuffer deltaTexels;
layout(push_constant) uniform Push { CompactParams params; };

// Rounds to the nearest step; roundEven is exactly defined, so every device rounds alike.
int64_t toSteps(int q, float factor) { return int64_t(roundEven(float(q) * factor)); }

// Record `index` of a segment; the texel view holds the batch's records with no segments
// (its target table's firstDelta counts from the view's start).
uvec4 loadRecord(uint segment, uint index) {
  if (kStorageRecords) return deltas[segment].records[index];
  return texelFetch(deltaTexels, int(index));
}

void main() {
  const uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  if (group >= batch.workgroupCount) return;

  // The member that owns this workgroup: the last range whose firstWorkgroup <= group (a member
  // with no work shares its first with the next range, so the last one found has work).
  uint lo = 0u;
  uint hi = params.memberCount;
  while (hi - lo > 1u) {
    const uint mid = (lo + hi) >> 1;
    if (ranges[mid].firstWorkgroup <= group) lo = mid; else hi = mid;
  }
  const WorkRange range = ranges[lo];
  const uint local = group - range.firstWorkgroup;
  // The member's active target that owns it, the same way.
  lo = range.activeBase;
  hi = range.activeBase + range.activeCount;
  while (hi - lo > 1u) {
    const uint mid = (lo + hi) >> 1;
    if (activeTargets[mid].firstWorkgroup <= local) lo = mid; else hi = mid;
  }
  const ActiveTarget entry = activeTargets[lo];
  const uint begin = (local - entry.firstWorkgroup) * SM_DELTAS_PER_WORKGROUP + gl_LocalInvocationID.x;
  const bool tangents = kTangents && range.tangents != 0u;  // uniform over the workgroup

  for (uint k = 0u; k < SM_DELTAS_PER_THREAD; ++k) {
    const uint j = begin + k * SM_ACCUMULATE_WG_SIZE;
    if (j >= entry.deltaCount) break;
    // entry.segment is the same for the whole workgroup: a dynamically uniform index.
    const uint record = tangents ? 2u * (entry.firstDelta + j) : entry.firstDelta + j;
    const uvec4 r = loadRecord(entry.segment, record);
    const uint slot = range.accumBase + (tangents ? 3u : 2u) * r.x;
    const uint64_t p = sm_pack_accum(toSteps(sm_unpack_lo16(r.y), entry.positionFactor),
                                     toSteps(sm_unpack_hi16(r.y), entry.positionFactor),
                                     toSteps(sm_unpack_lo16(r.z), entry.positionFactor));
    const uint64_t nrm = sm_pack_accum(toSteps(sm_unpack_hi16(r.z), entry.normalFactor),
                                       toSteps(sm_unpack_lo16(r.w), entry.normalFactor),
                                       toSteps(sm_unpack_hi16(r.w), entry.normalFactor));
    if (p != 0ul) atomicAdd(accum[slot], p);
    if (nrm != 0ul) atomicAdd(accum[slot + 1u], nrm);
    if (tangents) {
      const uvec4 t = loadRecord(entry.segment, record + 1u);
      const uint64_t tan = sm_pack_accum(toSteps(sm_unpack_lo16(t.x), entry.tangentFactor),
                                         toSteps(sm_unpack_hi16(t.x), entry.tangentFactor),
                                         toSteps(sm_unpack_lo16(t.y), entry.tangentFactor));
      if (tan != 0ul) atomicAdd(accum[slot + 2u], tan);
    }
  }
}
