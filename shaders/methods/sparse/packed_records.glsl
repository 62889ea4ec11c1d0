// The accumulate pass's decoder of packed records (morph_interface.h, "packed records"). A
// batch is decoded by the whole workgroup at once: each invocation unpacks one entry's
// differences, a workgroup scan sums them. Every function here must be called by every
// invocation of the workgroup (barriers). Include after loadRecord().
#ifndef SPARSEMORPH_PACKED_RECORDS_GLSL
#define SPARSEMORPH_PACKED_RECORDS_GLSL

// Per subgroup: its count (workgroupLane), then each scan's totals, two scans' worth so that one
// barrier per scan suffices (a scan writes the half the one before did not read).
shared uint smTotals[2][4][SM_ACCUMULATE_WG_SIZE];
uint gScanHalf = 0u;
bool gLastInSubgroup = false;

// This invocation's place in the workgroup's scan order: subgroups by gl_SubgroupID, invocations
// within one by gl_SubgroupInvocationID. Vulkan does not promise gl_LocalInvocationIndex that
// order, so an entry is assigned by this place, not by the local index.
uint workgroupLane() {
  const uint inSubgroup = subgroupExclusiveAdd(1u);
  const uint count = subgroupAdd(1u);
  gLastInSubgroup = inSubgroup + 1u == count;
  if (gLastInSubgroup) smTotals[0][0][gl_SubgroupID] = count;
  barrier();
  uint base = 0u;
  for (uint g = 0u; g < gl_SubgroupID; ++g) base += smTotals[0][0][g];
  gScanHalf = 1u;  // the first scan writes the other half: no barrier needed before it
  return base + inSubgroup;
}

// Inclusive sum of v over the invocations before and at this one, in workgroupLane's order.
uvec4 workgroupInclusiveAdd(uvec4 v) {
  uvec4 s = subgroupInclusiveAdd(v);
  if (gLastInSubgroup) {
    for (uint c = 0u; c < 4u; ++c) smTotals[gScanHalf][c][gl_SubgroupID] = s[c];
  }
  barrier();
  for (uint g = 0u; g < gl_SubgroupID; ++g) {
    s += uvec4(smTotals[gScanHalf][0][g], smTotals[gScanHalf][1][g], smTotals[gScanHalf][2][g], smTotals[gScanHalf][3][g]);
  }
  gScanHalf ^= 1u;
  return s;
}

// `width` (0..32) bits from bit `at` of the twelve words (at + width <= 384).
uint packedBits(uint words[12], uint at, uint width) {
  const uint p = at >> 5u;
  const uint r = at & 31u;
  uint v = words[p] >> r;
  if (r != 0u && p < 11u) v |= words[p + 1u] << (32u - r);
  return width >= 32u ? v : v & ((1u << width) - 1u);
}

// Two 16-bit values as a + b * 2^16 (mod 2^32), a form in which packed sums of differences are
// exact, and back to the record's bit pattern.
uint packedSumForm(uint w) { return uint(sm_unpack_lo16(w)) + (uint(sm_unpack_hi16(w)) << 16u); }
uint packedRecordForm(uint s) {
  const int lo = int(s << 16u) >> 16;
  const int hi = (int(s) - lo) >> 16;
  return (uint(lo) & 0xFFFFu) | (uint(hi) << 16u);
}

// Entry `lane` (< n, the batch's entries) of batch `b` of the stream starting at uvec4 `stream`
// of `segment`, as a record. Lanes at or past n get one of the batch's records; ignore it.
uvec4 packedRecord(uint segment, uint stream, uint b, uint lane, uint n) {
  const uint start = stream + loadRecord(segment, stream + (b >> 2u))[b & 3u];
  const uvec4 h0 = loadRecord(segment, start);
  const uvec4 h1 = loadRecord(segment, start + 1u);
  const uvec4 h2 = loadRecord(segment, start + 2u);
  const uint widths[7] = uint[7](h2.z & 0xFFu, (h2.z >> 8u) & 0xFFu, (h2.z >> 16u) & 0xFFu, h2.z >> 24u, h2.w & 0xFFu,
                                 (h2.w >> 8u) & 0xFFu, (h2.w >> 16u) & 0xFFu);
  const int mins[7] = int[7](1, int(h1.x), int(h1.y), int(h1.z), int(h1.w), int(h2.x), int(h2.y));
  uint entryBits = 0u;
  for (uint c = 0u; c < 7u; ++c) entryBits += widths[c];
  // Payload entry e holds this lane's differences from the one before (entry 0 is the header's).
  const uint e = min(max(lane, 1u), max(n, 2u) - 1u) - 1u;
  const uint at = e * entryBits;
  const uint q = start + SM_PACKED_HEADER_TEXELS + (at >> 7u);
  const uvec4 t0 = loadRecord(segment, q), t1 = loadRecord(segment, q + 1u), t2 = loadRecord(segment, q + 2u);
  const uint words[12] = uint[12](t0.x, t0.y, t0.z, t0.w, t1.x, t1.y, t1.z, t1.w, t2.x, t2.y, t2.z, t2.w);
  int d[7];
  uint bit = at & 127u;
  for (uint c = 0u; c < 7u; ++c) {
    d[c] = int(packedBits(words, bit, widths[c])) + mins[c];
    bit += widths[c];
  }
  uvec4 steps = uvec4(uint(d[0]), uint(d[1]) + (uint(d[2]) << 16u), uint(d[3]) + (uint(d[4]) << 16u),
                      uint(d[5]) + (uint(d[6]) << 16u));
  if (lane == 0u || lane >= n) steps = uvec4(0u);
  const uvec4 sum = uvec4(h0.x, packedSumForm(h0.y), packedSumForm(h0.z), packedSumForm(h0.w)) +
                    workgroupInclusiveAdd(steps);
  return uvec4(sum.x, packedRecordForm(sum.y), packedRecordForm(sum.z), packedRecordForm(sum.w));
}

#endif
