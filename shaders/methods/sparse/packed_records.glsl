// The accumulate pass's decoder of packed records (morph_interface.h, "packed records"), with no
// barrier and no shared memory: one subgroup decodes a batch. Each invocation unpacks a run of
// consecutive entries (64 / the subgroup's invocations: 8 on lavapipe, 2 on a 32-wide GPU), one
// subgroup scan of the runs' sums places each run, and the invocation walks its run adding the
// differences. (A workgroup scan, with a barrier a batch, measured 2-9x the pass's time on
// lavapipe, which runs a shader with barriers as coroutines that keep their arrays in memory.)
// The functions with subgroup operations must be called by every invocation of the workgroup
// (workgroup-uniform control flow: what core Vulkan defines them in; morph_accumulate.comp).
// Include after loadRecord().
#ifndef SPARSEMORPH_PACKED_RECORDS_GLSL
#define SPARSEMORPH_PACKED_RECORDS_GLSL

// Entries of a run kept in registers: SM_PACKED_BATCH / the device's subgroup size (a run longer
// than this, in a subgroup with fewer invocations than the device states, decodes the rest twice).
layout(constant_id = SM_SPEC_PACKED_RUN) const uint kRun = 8u;

uint gRunFirst = 0u;  // this invocation's run: [gRunFirst, gRunFirst + gRunLength) of each batch
uint gRunLength = 1u;

// Once, before any decode.
void packedRuns() {
  const uint invocations = subgroupAdd(1u);
  gRunLength = (SM_PACKED_BATCH + invocations - 1u) / invocations;
  gRunFirst = subgroupExclusiveAdd(1u) * gRunLength;
}

struct PackedBatch {
  uvec4 first;   // entry 0, sum form (below)
  uvec4 widths;  // the widths words of groups 0..3
  uvec4 starts;  // the bit of each group's first payload entry
  uvec4 bits;    // each group's bits an entry
  uint payload;  // its first uvec4
  uint count;    // entries in the batch
};

// Two 16-bit values as a + b * 2^16 (mod 2^32): a form in which packed sums of differences are
// exact; and back to the record's bit pattern.
uint packedSumForm(uint w) { return uint(sm_unpack_lo16(w)) + (uint(sm_unpack_hi16(w)) << 16u); }
uint packedRecordForm(uint s) {
  const int lo = int(s << 16u) >> 16;
  const int hi = (int(s) - lo) >> 16;
  return (uint(lo) & 0xFFFFu) | (uint(hi) << 16u);
}
uvec4 packedRecordOf(uvec4 sum) {
  return uvec4(sum.x, packedRecordForm(sum.y), packedRecordForm(sum.z), packedRecordForm(sum.w));
}

// Component i (0..3) by selects: a local array indexed per invocation is memory on lavapipe.
uint packedPick(uvec4 v, uint i) { return i < 2u ? (i == 0u ? v.x : v.y) : (i == 2u ? v.z : v.w); }

// Field c's width in a group's widths word: field 0's code in 5 bits (31: 32 bits), the others'
// in 4 (15: 17 bits). Called with constant c, in unrolled loops.
uint packedWidth(uint word, uint c) {
  const uint top = c == 0u ? 31u : 15u;
  const uint code = (word >> (c == 0u ? 0u : 1u + 4u * c)) & top;
  return code == top ? (c == 0u ? 32u : 17u) : code;
}

uint packedEntryBits(uint word) {
  uint bits = 0u;
  for (uint c = 0u; c < 7u; ++c) bits += packedWidth(word, c);
  return bits;
}

// Batch b (of `count` entries) of the stream starting at uvec4 `stream` of `segment`.
PackedBatch packedBatch(uint segment, uint stream, uint b, uint count) {
  PackedBatch h;
  const uint start = stream + loadRecord(segment, stream + (b >> 2u))[b & 3u];
  const uvec4 h0 = loadRecord(segment, start);
  h.first = uvec4(h0.x, packedSumForm(h0.y), packedSumForm(h0.z), packedSumForm(h0.w));
  h.widths = loadRecord(segment, start + 1u);
  h.bits = uvec4(packedEntryBits(h.widths.x), packedEntryBits(h.widths.y), packedEntryBits(h.widths.z),
                 packedEntryBits(h.widths.w));
  const uint group = SM_PACKED_GROUP;
  h.starts.x = 0u;
  h.starts.y = (group - 1u) * h.bits.x;  // group 0 holds entries 1..15
  h.starts.z = h.starts.y + group * h.bits.y;
  h.starts.w = h.starts.z + group * h.bits.z;
  h.payload = start + SM_PACKED_HEADER_TEXELS;
  h.count = count;
  return h;
}

// Word i (0..11) of three uvec4, by selects: a local array indexed per invocation is memory on
// lavapipe.
uint packedWord(uvec4 t0, uvec4 t1, uvec4 t2, uint i) {
  const uvec4 t = i < 4u ? t0 : (i < 8u ? t1 : t2);
  const uint j = i & 3u;
  return j < 2u ? (j == 0u ? t.x : t.y) : (j == 2u ? t.z : t.w);
}

// `width` (0..32) bits from bit `at` (at + width <= 384).
uint packedField(uvec4 t0, uvec4 t1, uvec4 t2, uint at, uint width) {
  const uint p = at >> 5u;
  const uint r = at & 31u;
  const uint lo = packedWord(t0, t1, t2, p) >> r;
  const uint hi = r != 0u ? packedWord(t0, t1, t2, min(p + 1u, 11u)) << (32u - r) : 0u;
  return width >= 32u ? (lo | hi) : (lo | hi) & ((1u << width) - 1u);
}

// Entry e's differences from entry e - 1 in sum form; zero for entry 0 and past the batch.
uvec4 packedSteps(PackedBatch h, uint segment, uint e) {
  // Entries outside [1, count) read a real entry's bits (in the buffer) and give zero.
  const uint entry = clamp(e, 1u, max(h.count, 2u) - 1u);
  const uint g = entry / SM_PACKED_GROUP;
  const uint word = packedPick(h.widths, g);
  const uint at = packedPick(h.starts, g) + (entry - max(g * SM_PACKED_GROUP, 1u)) * packedPick(h.bits, g);
  const uint q = h.payload + (at >> 7u);
  const uvec4 t0 = loadRecord(segment, q), t1 = loadRecord(segment, q + 1u), t2 = loadRecord(segment, q + 2u);
  uint bit = at & 127u;
  int d[7];
  for (uint c = 0u; c < 7u; ++c) {  // constant bounds: unrolled, the array stays in registers
    const uint width = packedWidth(word, c);
    const uint u = packedField(t0, t1, t2, bit, width);
    d[c] = c == 0u ? int(u) + 1 : int(u >> 1u) ^ -int(u & 1u);  // the index step; a zigzagged difference
    bit += width;
  }
  const uvec4 steps = uvec4(uint(d[0]), uint(d[1]) + (uint(d[2]) << 16u), uint(d[3]) + (uint(d[4]) << 16u),
                            uint(d[5]) + (uint(d[6]) << 16u));
  return e >= 1u && e < h.count ? steps : uvec4(0u);
}

// The first kRun entries' differences of this invocation's run, kept for packedRunStart's caller.
uvec4 gRunSteps[kRun];

// Decodes this invocation's run of batch h: gRunSteps, and the sum form of the entry before the
// run's first (the run's first record is that plus gRunSteps[0]). Subgroup-uniform.
uvec4 packedRunStart(PackedBatch h, uint segment) {
  uvec4 total = uvec4(0u);
  for (uint i = 0u; i < kRun; ++i) {
    gRunSteps[i] = i < gRunLength ? packedSteps(h, segment, gRunFirst + i) : uvec4(0u);
    total += gRunSteps[i];
  }
  for (uint i = kRun; i < gRunLength; ++i) total += packedSteps(h, segment, gRunFirst + i);
  return h.first + subgroupExclusiveAdd(total);
}

#endif
