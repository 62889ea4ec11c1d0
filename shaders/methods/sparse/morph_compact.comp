#version 460
// Pass 1 of an evaluation, one workgroup per batch member: reads the member's weights, builds its
// list of active targets (|w| > threshold, at least one delta) and the fixed-point units that keep
// its accumulator in range, then takes its range of accumulate workgroups with one atomic. The
// member that takes the last range writes the indirect-dispatch arguments of the accumulate pass
// for the whole batch. The CPU does no per-target work.
//
// The ranges land in whatever order the workgroups run; the sums do not depend on it (integer
// additions), so the output is bit-identical on every run.
//
// The workgroup is one subgroup wide (SM_SPEC_COMPACT_WG_SIZE = the device's subgroup size, 8 on
// lavapipe): reductions and scans are subgroup operations in registers, with no workgroup
// barrier. lavapipe runs every barrier as a switch between the workgroup's 8-lane slices, and
// the 64-wide shared-memory version spent most of its time there. A device that splits the
// workgroup into several subgroups anyway combines them through shared memory (a uniform branch).
//
// In the 32-bit variants (sparse_variant.glsl) the counter is a uint; without subgroup arithmetic
// (SM_BASIC) the workgroup's sums and scans go through shared memory.
#extension GL_GOOGLE_include_directive : require
#include "sparse_variant.glsl"
#ifndef SM_INT32
#extension GL_EXT_shader_atomic_int64 : require
#endif
#include "morph_interface.h"

layout(local_size_x_id = SM_SPEC_COMPACT_WG_SIZE) in;
// Some member has dense rows: without, every target is listed as sparse records and the dense
// bookkeeping is compiled out.
layout(constant_id = SM_SPEC_DENSE_ROWS) const bool kDenseRows = false;

layout(set = 0, binding = SM_BINDING_WEIGHTS, std430) readonly buffer Weights { float weights[]; };
layout(set = 0, binding = SM_BINDING_ACTIVE, std430) writeonly buffer Active { ActiveTarget activeTargets[]; };
layout(set = 0, binding = SM_BINDING_STATE, std430) writeonly buffer State { MorphStateSlot slots[]; };
// The two tables the host wrote, read as R32G32B32A32_UINT texels (a TargetInfo is 3, a
// BatchMember 2: morph_interface_checks.cpp): with weights, active list, state and ranges the pass
// binds 4 storage buffers, the spec's minimum maxPerStageDescriptorStorageBuffers.
layout(set = 0, binding = SM_BINDING_TARGETS) uniform usamplerBuffer targetTexels;
layout(set = 0, binding = SM_BINDING_MEMBERS) uniform usamplerBuffer memberTexels;
layout(set = 0, binding = SM_BINDING_RANGES, std430) buffer Ranges {
#ifdef SM_INT32
  uint allocated;  // (ranges << params.workgroupBits) | workgroups; zero between evaluations
  uint rangesPad[(SM_RANGES_HEADER_BYTES - 4) / 4];
#else
  uint64_t allocated;  // (ranges << SM_RANGE_WORKGROUP_BITS) | workgroups; zero between evaluations
  uint rangesPad[(SM_RANGES_HEADER_BYTES - 8) / 4];
#endif
  WorkRange ranges[];
};
layout(push_constant) uniform Push { CompactParams params; };

TargetInfo loadTarget(uint i) {
  const uvec4 a = texelFetch(targetTexels, int(3u * i)), b = texelFetch(targetTexels, int(3u * i + 1u));
  const uvec4 c = texelFetch(targetTexels, int(3u * i + 2u));
  return TargetInfo(a.x, a.y, a.z, a.w, uintBitsToFloat(b.x), uintBitsToFloat(b.y), uintBitsToFloat(b.z),
                    uintBitsToFloat(b.w), uintBitsToFloat(c.x), uintBitsToFloat(c.y), c.z, c.w);
}
BatchMember loadMember(uint i) {
  const uvec4 a = texelFetch(memberTexels, int(2u * i)), b = texelFetch(memberTexels, int(2u * i + 1u));
  return BatchMember(a.x, a.y, a.z, a.w, b.x, b.y, uintBitsToFloat(b.z), b.w);
}

// Per-subgroup partial results, used only where the workgroup holds more than one subgroup.
shared vec4 sPartial[SM_COMPACT_MAX_WG_SIZE];
shared uvec4 sCounts[SM_COMPACT_MAX_WG_SIZE];
shared uvec2 sRange[SM_COMPACT_MAX_WG_SIZE];

// Non-finite weights never activate a target (the host API refuses them; this guards raw writes).
bool activeWeight(BatchMember m, uint t, out float w) {
  w = weights[m.weightBase + t];
  return !isnan(w) && !isinf(w) && abs(w) > m.threshold && loadTarget(m.targetBase + t).deltaCount > 0u;
}

// What the accumulate pass dispatches for this many workgroups; beyond maxComputeWorkGroupCount[0]
// they spill into Y and accumulate skips the excess.
void writeDispatch(uint slot, uint workgroups) {
  const uint maxX = max(params.maxGroupsX, 1u);
  slots[slot].state.dispatchX = min(workgroups, maxX);
  slots[slot].state.dispatchY = workgroups == 0u ? 1u : (workgroups + maxX - 1u) / maxX;
  slots[slot].state.dispatchZ = 1u;
  slots[slot].state.workgroupCount = workgroups;
}

// Workgroup maxima of (largest terms xyz, unused), sums of (sparse active, dense active, records, dense records),
// the dense rows' span (lowest first vertex, highest end).
#ifdef SM_BASIC
// Without subgroup arithmetic: a tree over the workgroup (its size a power of two, the host's).
void workgroupSums(inout vec4 largest, inout uvec4 counts, inout uvec2 span) {
  const uint lid = gl_LocalInvocationID.x;
  sPartial[lid] = largest;
  sCounts[lid] = counts;
  sRange[lid] = span;
  barrier();
  for (uint width = gl_WorkGroupSize.x >> 1; width > 0u; width >>= 1) {
    if (lid < width) {
      sPartial[lid] = max(sPartial[lid], sPartial[lid + width]);
      sCounts[lid] += sCounts[lid + width];
      sRange[lid] = uvec2(min(sRange[lid].x, sRange[lid + width].x), max(sRange[lid].y, sRange[lid + width].y));
    }
    barrier();
  }
  largest = sPartial[0];
  counts = sCounts[0];
  span = sRange[0];
  barrier();
}

uvec4 workgroupAdd(uvec4 value) {
  const uint lid = gl_LocalInvocationID.x;
  sCounts[lid] = value;
  barrier();
  for (uint width = gl_WorkGroupSize.x >> 1; width > 0u; width >>= 1) {
    if (lid < width) sCounts[lid] += sCounts[lid + width];
    barrier();
  }
  const uvec4 total = sCounts[0];
  barrier();
  return total;
}

// Inclusive scan (Hillis-Steele, in shared memory) and the workgroup's total.
uvec2 workgroupInclusiveScan(uvec2 value, out uvec2 total) {
  const uint lid = gl_LocalInvocationID.x;
  sRange[lid] = value;
  barrier();
  for (uint d = 1u; d < gl_WorkGroupSize.x; d <<= 1) {
    const uvec2 before = lid >= d ? sRange[lid - d] : uvec2(0u);
    barrier();
    sRange[lid] += before;
    barrier();
  }
  const uvec2 scan = sRange[lid];
  total = sRange[gl_WorkGroupSize.x - 1u];
  barrier();
  return scan;
}
#else
void workgroupSums(inout vec4 largest, inout uvec4 counts, inout uvec2 span) {
  largest = subgroupMax(largest);
  counts = subgroupAdd(counts);
  span = uvec2(subgroupMin(span.x), subgroupMax(span.y));
  if (gl_NumSubgroups == 1u) return;
  if (subgroupElect()) {
    sPartial[gl_SubgroupID] = largest;
    sCounts[gl_SubgroupID] = counts;
    sRange[gl_SubgroupID] = span;
  }
  barrier();
  largest = vec4(0.0);
  counts = uvec4(0u);
  span = uvec2(0xFFFFFFFFu, 0u);
  for (uint s = 0u; s < gl_NumSubgroups; ++s) {
    largest = max(largest, sPartial[s]);
    counts += sCounts[s];
    span = uvec2(min(span.x, sRange[s].x), max(span.y, sRange[s].y));
  }
  barrier();
}

// Inclusive workgroup scan of (active: sparse ones + dense ones << 16, workgroups); `total` gets
// the workgroup's sums. One chunk holds at most SM_COMPACT_MAX_WG_SIZE targets, so neither half
// of the first word carries into the other.
uvec2 workgroupInclusiveScan(uvec2 value, out uvec2 total) {
  uvec2 scan = subgroupInclusiveAdd(value);
  total = subgroupAdd(value);
  if (gl_NumSubgroups == 1u) return scan;
  if (subgroupElect()) sCounts[gl_SubgroupID].xy = total;
  barrier();
  uvec2 before = uvec2(0u);
  total = uvec2(0u);
  for (uint s = 0u; s < gl_NumSubgroups; ++s) {
    if (s < gl_SubgroupID) before += sCounts[s].xy;
    total += sCounts[s].xy;
  }
  barrier();
  return scan + before;
}

uvec4 workgroupAdd(uvec4 value) {
  value = subgroupAdd(value);
  if (gl_NumSubgroups == 1u) return value;
  if (subgroupElect()) sCounts[gl_SubgroupID] = value;
  barrier();
  value = uvec4(0u);
  for (uint s = 0u; s < gl_NumSubgroups; ++s) value += sCounts[s];
  barrier();
  return value;
}
#endif

// |w| * each bound of target t: computed alike in both loops over the targets.
vec3 boundTerms(float w, TargetInfo info) {
  precise vec3 terms = abs(w) * vec3(info.positionBound, info.normalBound, info.tangentBound);
  return terms;
}

// The unit of one accumulator step: the least power of two 2^k with bound <= steps * 2^k, as its
// exponent k. A power of two makes every later step exact on every device (a factor is
// ldexp(w * step, -k), a decode steps * 2^k; a division is only within 2.5 ulp in Vulkan).
int unitExponent(float bound, float steps) {
  if (!(bound > 0.0)) return 0;  // unit 1: nothing to accumulate
  int e;
  const float m = frexp(bound, e);  // bound = m * 2^e, m in [0.5, 1); steps in [2^19, 2^20)
  return max(ldexp(m, 20) <= steps ? e - 20 : e - 19, -126);
}

// a * b <= c * d, exactly, in 32-bit arithmetic.
bool productAtMost(uint a, uint b, uint c, uint d) {
  uint abHi, abLo, cdHi, cdLo;
  umulExtended(a, b, abHi, abLo);
  umulExtended(c, d, cdHi, cdLo);
  return abHi < cdHi || (abHi == cdHi && abLo <= cdLo);
}

void main() {
  const uint lid = gl_LocalInvocationID.x;
  const uint size = gl_WorkGroupSize.x;
  const BatchMember member = loadMember(gl_WorkGroupID.x);
  const uint n = member.targetCount;

  // Phase 1: bounds of the accumulated sums, active counts, active delta count and the span of
  // the active dense rows.
  vec4 largest = vec4(0.0);  // the largest term |w| * bound of positions, normals, tangents
  uvec4 counts = uvec4(0u);  // sparse active, dense active, records read, dense records
  uvec2 span = uvec2(0xFFFFFFFFu, 0u);
  for (uint t = lid; t < n; t += size) {
    float w;
    if (activeWeight(member, t, w)) {
      const TargetInfo info = loadTarget(member.targetBase + t);
      largest.xyz = max(largest.xyz, boundTerms(w, info));
      const bool dense = kDenseRows && info.dense != 0u;
      counts += uvec4(dense ? 0u : 1u, dense ? 1u : 0u, info.deltaCount, dense ? info.deltaCount : 0u);
      if (dense) span = uvec2(min(span.x, info.firstVertex), max(span.y, info.firstVertex + info.deltaCount));
    }
  }
  workgroupSums(largest, counts, span);
  // The bounds of the sums: each term rounded up to a multiple of 2^(e - bits) (e: the largest
  // term's exponent) and added as integers, so that the sum is the same whatever the order and
  // the subgroup size; n * 2^bits stays within 32 bits.
  ivec3 e;
  frexp(largest.xyz, e);
  const int bits = 20 - max(int(findMSB(max(n, 1u))) - 10, 0);
  uvec4 q = uvec4(0u);
  for (uint t = lid; t < n; t += size) {
    float w;
    if (activeWeight(member, t, w)) q.xyz += uvec3(ceil(ldexp(boundTerms(w, loadTarget(member.targetBase + t)), bits - e)));
  }
  q = workgroupAdd(q);
  const vec3 bounds = ldexp(vec3(q.xyz), e - bits);
  const uint activeCount = counts.x + counts.y;
  const uint activeDeltas = counts.z;
  // The dense pass, where it reads few more records than the rows hold (SM_DENSE_PASS_MAX_READS);
  // otherwise the rows' records go through the sparse workgroups.
  const bool densePass = kDenseRows && counts.y > 0u && productAtMost(span.y - span.x, counts.y, SM_DENSE_PASS_MAX_READS, counts.w);
  const uint denseCount = densePass ? counts.y : 0u;
  const uint sparseCount = activeCount - denseCount;
  // The dense rows' workgroups come first in the member's range: each sums every active dense
  // row over SM_DELTAS_PER_WORKGROUP consecutive vertices of the span.
  const uint denseGroups = densePass ? (span.y - span.x + SM_DELTAS_PER_WORKGROUP - 1u) / SM_DELTAS_PER_WORKGROUP : 0u;
  // Each active target adds at most one rounded contribution (error <= 1 step, see the factor
  // computation) per vertex, so leave activeCount + 2 steps of head-room below 2^20.
  const float steps = float(SM_ACCUM_RANGE) - float(activeCount) - 2.0;
  const ivec3 unitExp = ivec3(unitExponent(bounds.x, steps), unitExponent(bounds.y, steps), unitExponent(bounds.z, steps));
  const vec3 units = ldexp(vec3(1.0), unitExp);
  const float positionUnit = units.x, normalUnit = units.y, tangentUnit = units.z;

  // Phase 2: stream compaction in chunks of one workgroup, the sparse entries first and the dense
  // ones after them; workgroups counted from the member's own, after its dense ones.
  uint sparseBase = 0u;
  uint denseBase = 0u;
  uint workBase = denseGroups;
  for (uint chunk = 0u; chunk < n; chunk += size) {
    const uint t = chunk + lid;
    float w = 0.0;
    const bool isActive = t < n && activeWeight(member, t, w);
    const bool isDense = densePass && isActive && loadTarget(member.targetBase + t).dense != 0u;
    const bool isSparse = isActive && !isDense;
    const uint groups = isSparse ? (loadTarget(member.targetBase + t).deltaCount + SM_DELTAS_PER_WORKGROUP - 1u) / SM_DELTAS_PER_WORKGROUP : 0u;
    uvec2 total;
    const uvec2 scan = workgroupInclusiveScan(uvec2((isSparse ? 1u : 0u) | (isDense ? 0x10000u : 0u), groups), total);
    if (isActive) {
      TargetInfo info = loadTarget(member.targetBase + t);
      ActiveTarget entry;
      entry.segment = info.segment;
      entry.firstDelta = info.firstDelta;
      entry.deltaCount = info.deltaCount;
      entry.firstWorkgroup = isDense ? info.firstVertex : workBase + scan.y - groups;
      entry.positionFactor = ldexp(w * info.positionStep, -unitExp.x);
      entry.normalFactor = ldexp(w * info.normalStep, -unitExp.y);
      entry.target = t;
      entry.tangentFactor = ldexp(w * info.tangentStep, -unitExp.z);
      const uint at = isDense ? sparseCount + denseBase + (scan.x >> 16) - 1u : sparseBase + (scan.x & 0xFFFFu) - 1u;
      activeTargets[member.weightBase + at] = entry;
    }
    sparseBase += total.x & 0xFFFFu;
    denseBase += total.x >> 16;
    workBase += total.y;
  }

  if (lid == 0u) {
    const uint slot = member.stateSlot;
    writeDispatch(slot, workBase);  // the member's own, as if it were alone (for tools)
    slots[slot].state.activeCount = activeCount;
    slots[slot].state.positionUnit = positionUnit;
    slots[slot].state.normalUnit = normalUnit;
    slots[slot].state.activeDeltaCount = activeDeltas;
    slots[slot].state.tangentUnit = tangentUnit;
    slots[slot].state.pad0 = 0u;
    slots[slot].state.pad1 = 0u;
    slots[slot].state.pad2 = 0u;

#ifdef SM_INT32
    const uint taken = atomicAdd(allocated, (1u << params.workgroupBits) | workBase);
    const uint range = taken >> params.workgroupBits;
    const uint first = taken & ((1u << params.workgroupBits) - 1u);
#else
    const uint64_t taken = atomicAdd(allocated, (uint64_t(1) << SM_RANGE_WORKGROUP_BITS) | uint64_t(workBase));
    const uint range = uint(taken >> SM_RANGE_WORKGROUP_BITS);
    const uint first = uint(taken & ((uint64_t(1) << SM_RANGE_WORKGROUP_BITS) - 1ul));
#endif
    WorkRange r;
    r.firstWorkgroup = first;
    r.activeBase = member.weightBase;
    r.activeCount = sparseCount;
    r.accumBase = member.accumBase;
    r.records = member.tangents != 0u ? SM_RECORDS_TANGENTS : member.packed != 0u ? SM_RECORDS_PACKED : SM_RECORDS_PLAIN;
    r.denseCount = denseCount;
    r.denseWorkgroups = denseGroups;
    r.denseFirstVertex = denseCount > 0u ? span.x : 0u;
    ranges[range] = r;
    // The last range: every other member has added its workgroups to `taken` (one atomic
    // location, so its order is total). In a batch of one this overwrites the member's dispatch
    // with the same values.
    if (range == params.memberCount - 1u) {
      writeDispatch(0u, first + workBase);
      // Every member has taken its range: the counter starts the next evaluation at zero (a
      // reset here needs no transfer and no extra barrier; the batch creates it zeroed).
#ifdef SM_INT32
      atomicExchange(allocated, 0u);
#else
      atomicExchange(allocated, 0ul);
#endif
    }
  }
}
