// The accumulate pass (morph_accumulate.comp, morph_accumulate_packed.comp): its one body. The
// packed records' decoder is in the module only where SM_PACKED_DECODER is defined: a module
// that carries it runs slower even where a specialization constant leaves it unused
// (SwiftShader: 1.7x on the scan's plain records, benchmarks/RESULTS.md, "Sparse on every
// conformant device"), so plain batches run a module without it.
#include "sparse_variant.glsl"
#ifndef SM_INT32
#extension GL_EXT_shader_atomic_int64 : require
#endif
#include "morph_interface.h"

layout(local_size_x = SM_ACCUMULATE_WG_SIZE) in;
// Some member of the batch has tangents; false compiles the tangent path out.
layout(constant_id = SM_SPEC_TANGENTS) const bool kTangents = false;

layout(set = 0, binding = SM_BINDING_ACTIVE, std430) readonly buffer Active { ActiveTarget activeTargets[]; };
// Slot 0 as a uniform block (std140 lays MorphState's scalars out as compact's std430 writes):
// one storage buffer fewer, so that the pass fits the spec's minimum of 4 a stage.
layout(set = 0, binding = SM_BINDING_STATE, std140) uniform State { MorphState batch; };
#define SM_ACCUM_QUALIFIER
#include "accumulator_words.glsl"
layout(set = 0, binding = SM_BINDING_RANGES, std430) readonly buffer Ranges {
  uint rangesHeader[SM_RANGES_HEADER_BYTES / 4];  // compact's allocation counter
  WorkRange ranges[];
};
layout(constant_id = SM_SPEC_DENSE_ROWS) const bool kDenseRows = false;
#ifdef SM_PACKED_DECODER
layout(constant_id = SM_SPEC_PACKED_RECORDS) const bool kPacked = false;
#else
const bool kPacked = false;  // no packed member: the decoder is not in this module at all
#endif
// The storage builds (SM_STORAGE_RECORDS) read the records from the storage-buffer segments, the
// others from one texel view: each module declares only the bindings it reads, so that a texel
// build's layout holds 3 storage buffers (the spec's minimum allows 4 a stage) where the
// segments' array alone counts SM_MAX_SEGMENTS. llvmpipe reads a texel buffer with vector loads
// and a storage buffer lane by lane, a branch per lane (Mesa gallivm); the whole pass measured
// faster with texel records (morphbench, RESULTS.md). lavapipe offers no dynamic indexing of
// texel-buffer arrays, so records spread over several segments are read as storage buffers.
// SM_ONE_SEGMENT: the storage build of a batch whose records are one segment (past one texel
// view, within one storage binding): 4 storage buffers, the spec's minimum.
#if defined(SM_STORAGE_RECORDS) && defined(SM_ONE_SEGMENT)
layout(set = 0, binding = SM_BINDING_DELTAS, std430) readonly buffer Deltas { uvec4 records[]; } deltas[1];
#elif defined(SM_STORAGE_RECORDS)
layout(set = 0, binding = SM_BINDING_DELTAS, std430) readonly buffer Deltas { uvec4 records[]; } deltas[SM_MAX_SEGMENTS];
#else
layout(set = 0, binding = SM_BINDING_DELTA_TEXELS) uniform usamplerBuffer deltaTexels;
#endif
layout(push_constant) uniform Push { CompactParams params; };

// Rounds to the nearest step; roundEven is exactly defined, so every device rounds alike. A step
// count fits 32 bits (|value| <= 2^21, compact's units): int, where an int64 conversion is
// emulated on many devices (lavapipe on AVX2 among them).
int toSteps(int q, float factor) { return int(roundEven(float(q) * factor)); }

// Record `index` of a segment; the texel view holds the batch's records with no segments
// (its target table's firstDelta counts from the view's start).
uvec4 loadRecord(uint segment, uint index) {
#if defined(SM_STORAGE_RECORDS) && defined(SM_ONE_SEGMENT)
  return deltas[0].records[index];
#elif defined(SM_STORAGE_RECORDS)
  return deltas[segment].records[index];
#else
  return texelFetch(deltaTexels, int(index));
#endif
}

// The step counts of record r (position, normal; tangent from its second texel t) for a factor.
ivec3 positionSteps(uvec4 r, float f) {
  return ivec3(toSteps(sm_unpack_lo16(r.y), f), toSteps(sm_unpack_hi16(r.y), f), toSteps(sm_unpack_lo16(r.z), f));
}
ivec3 normalSteps(uvec4 r, float f) {
  return ivec3(toSteps(sm_unpack_hi16(r.z), f), toSteps(sm_unpack_lo16(r.w), f), toSteps(sm_unpack_hi16(r.w), f));
}
ivec3 tangentSteps(uvec4 t, float f) {
  return ivec3(toSteps(sm_unpack_lo16(t.x), f), toSteps(sm_unpack_hi16(t.x), f), toSteps(sm_unpack_lo16(t.y), f));
}
// Adds step counts s to sum `word` (accumulator_words.glsl): one 64-bit atomic, or one 32-bit
// atomic per nonzero component.
void accumAdd(uint word, ivec3 s) {
#ifdef SM_INT32
  if (s.x != 0) atomicAdd(accum[3u * word], uint(s.x));
  if (s.y != 0) atomicAdd(accum[3u * word + 1u], uint(s.y));
  if (s.z != 0) atomicAdd(accum[3u * word + 2u], uint(s.z));
#else
  if (s != ivec3(0)) atomicAdd(accum[word], sm_pack_accum(s.x, s.y, s.z));
#endif
}

// Active target `index`, the same in every invocation of the subgroup: one lane loads it
// (lavapipe runs a storage load lane by lane, each lane of the mask), the subgroup shares it by a
// sum with the others' zeros (exact; subgroup arithmetic is what the evaluator requires of a
// device, ballot is not).
ActiveTarget subgroupEntry(uint index) {
#ifdef SM_BASIC
  return activeTargets[index];  // without subgroup arithmetic every invocation loads it
#else
  ActiveTarget e;
  const bool elected = subgroupElect();
  if (elected) e = activeTargets[index];
  e.segment = subgroupAdd(elected ? e.segment : 0u);
  e.firstDelta = subgroupAdd(elected ? e.firstDelta : 0u);
  e.deltaCount = subgroupAdd(elected ? e.deltaCount : 0u);
  e.firstWorkgroup = subgroupAdd(elected ? e.firstWorkgroup : 0u);
  e.positionFactor = subgroupAdd(elected ? e.positionFactor : 0.0);
  e.normalFactor = subgroupAdd(elected ? e.normalFactor : 0.0);
  e.tangentFactor = subgroupAdd(elected ? e.tangentFactor : 0.0);
  return e;
#endif
}

#ifdef SM_PACKED_DECODER
#include "packed_records.glsl"

// One decoded record's two atomics, as the plain records' loop adds them.
void addPackedRecord(WorkRange range, ActiveTarget entry, uvec4 r) {
  const uint slot = range.accumBase + 2u * r.x;
  const ivec3 p = positionSteps(r, entry.positionFactor);
  const ivec3 nrm = normalSteps(r, entry.normalFactor);
  accumAdd(slot, p);
  accumAdd(slot + 1u, nrm);
}

// Packed sparse records (no tangents: a mesh with tangents keeps 32-byte records). The
// workgroup's four batches go to its subgroups in turn, each decoding one batch at a time.
// Every invocation of the workgroup runs every round and reaches each subgroup scan (a loop the
// same for the whole workgroup, no break): core Vulkan defines subgroup operations in
// workgroup-uniform control flow only (without VK_KHR_shader_subgroup_uniform_control_flow). A
// subgroup past the target's batches decodes its first one as zero entries.
void accumulatePackedSparse(WorkRange range, ActiveTarget entry, uint local) {
  const uint firstBatch = (local - entry.firstWorkgroup) * SM_DELTAS_PER_THREAD;
  for (uint round = 0u; round < SM_DELTAS_PER_THREAD; round += gl_NumSubgroups) {
    const uint k = round + gl_SubgroupID;
    const uint jb = (firstBatch + k) * SM_PACKED_BATCH;
    const bool live = k < SM_DELTAS_PER_THREAD && jb < entry.deltaCount;
    const PackedBatch h = packedBatch(entry.segment, entry.firstDelta, live ? firstBatch + k : firstBatch,
                                      live ? min(uint(SM_PACKED_BATCH), entry.deltaCount - jb) : 0u);
    uvec4 sum = packedRunStart(h, entry.segment);
    // The run's kept entries (a loop of constant length, unrolled: gRunSteps stays in registers),
    // then any past kRun.
    for (uint i = 0u; i < kRun; ++i) {
      sum += gRunSteps[i];
      if (i < gRunLength && gRunFirst + i < h.count) addPackedRecord(range, entry, packedRecordOf(sum));
    }
    for (uint i = kRun; i < gRunLength; ++i) {
      sum += packedSteps(h, entry.segment, gRunFirst + i);
      if (gRunFirst + i < h.count) addPackedRecord(range, entry, packedRecordOf(sum));
    }
  }
}

// Packed dense rows: as accumulateDense, a subgroup summing every active row over one batch of
// vertices (rows and the span start at multiples of SM_PACKED_BATCH), each invocation over its
// run, in registers; then one atomic per vertex and word. Workgroup-uniform as above: a row that
// does not hold the subgroup's batch is decoded as zero entries of its first batch.
void accumulatePackedDense(WorkRange range, uint local) {
  const uint base = range.activeBase + range.activeCount;
  for (uint round = 0u; round < SM_DELTAS_PER_THREAD; round += gl_NumSubgroups) {
    const uint k = round + gl_SubgroupID;
    const bool liveBatch = k < SM_DELTAS_PER_THREAD;
    const uint vertex0 = range.denseFirstVertex + local * SM_DELTAS_PER_WORKGROUP + k * SM_PACKED_BATCH;
    // In chunks of kRun entries of the run: one, unless the subgroup runs fewer invocations than
    // the device states.
    for (uint chunk = 0u; chunk < gRunLength; chunk += kRun) {
      ivec3 p[kRun], nrm[kRun];
      for (uint j = 0u; j < kRun; ++j) {
        p[j] = ivec3(0);
        nrm[j] = ivec3(0);
      }
      for (uint i = 0u; i < range.denseCount; ++i) {
        const ActiveTarget e = subgroupEntry(base + i);
        const uint jb = vertex0 - e.firstWorkgroup;  // wraps below the row; a multiple of the batch
        const bool live = liveBatch && jb < e.deltaCount;
        const PackedBatch h = packedBatch(e.segment, e.firstDelta, live ? jb / SM_PACKED_BATCH : 0u,
                                          live ? min(uint(SM_PACKED_BATCH), e.deltaCount - jb) : 0u);
        uvec4 sum = packedRunStart(h, e.segment);
        for (uint c = 0u; c < chunk; ++c) sum += packedSteps(h, e.segment, gRunFirst + c);
        for (uint j = 0u; j < kRun; ++j) {
          const uint at = chunk + j;
          sum += chunk == 0u ? gRunSteps[j] : (at < gRunLength ? packedSteps(h, e.segment, gRunFirst + at) : uvec4(0u));
          if (at >= gRunLength || gRunFirst + at >= h.count) continue;
          const uvec4 r = packedRecordOf(sum);
          p[j] += positionSteps(r, e.positionFactor);
          nrm[j] += normalSteps(r, e.normalFactor);
        }
      }
      for (uint j = 0u; j < kRun; ++j) {
        if (!liveBatch || chunk + j >= gRunLength) continue;
        const uint slot = range.accumBase + 2u * (vertex0 + gRunFirst + chunk + j);
        accumAdd(slot, p[j]);
        accumAdd(slot + 1u, nrm[j]);
      }
    }
  }
}
#endif  // SM_PACKED_DECODER

// A dense workgroup: SM_DELTAS_PER_WORKGROUP consecutive vertices of the member's dense span,
// each summing every active dense row that holds it in registers (the same rounded steps a
// sparse record adds, so the same integer sums), then one atomic per accumulator word and
// vertex for all of them.
void accumulateDense(WorkRange range, uint local, bool tangents) {
  const uint first = range.denseFirstVertex + local * SM_DELTAS_PER_WORKGROUP + gl_LocalInvocationID.x;
  // Per vertex the step counts summed in 32 bits: a subset of the vertex's contributions stays
  // within the bound compact sized the units for (2^20 steps), packed once at the end.
  ivec3 p[SM_DELTAS_PER_THREAD], nrm[SM_DELTAS_PER_THREAD], tan[SM_DELTAS_PER_THREAD];
  for (uint k = 0u; k < SM_DELTAS_PER_THREAD; ++k) {
    p[k] = ivec3(0);
    nrm[k] = ivec3(0);
    tan[k] = ivec3(0);
  }
  const uint base = range.activeBase + range.activeCount;
  for (uint i = 0u; i < range.denseCount; ++i) {
    const ActiveTarget e = subgroupEntry(base + i);
    for (uint k = 0u; k < SM_DELTAS_PER_THREAD; ++k) {
      const uint j = first + k * SM_ACCUMULATE_WG_SIZE - e.firstWorkgroup;  // wraps below the row
      if (j >= e.deltaCount) continue;
      const uint record = tangents ? 2u * (e.firstDelta + j) : e.firstDelta + j;
      const uvec4 r = loadRecord(e.segment, record);
      p[k] += positionSteps(r, e.positionFactor);
      nrm[k] += normalSteps(r, e.normalFactor);
      if (tangents) tan[k] += tangentSteps(loadRecord(e.segment, record + 1u), e.tangentFactor);
    }
  }
  for (uint k = 0u; k < SM_DELTAS_PER_THREAD; ++k) {
    const uint slot = range.accumBase + (tangents ? 3u : 2u) * (first + k * SM_ACCUMULATE_WG_SIZE);
    accumAdd(slot, p[k]);
    accumAdd(slot + 1u, nrm[k]);
    if (tangents) accumAdd(slot + 2u, tan[k]);
  }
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
  // Uniform over the workgroup:
  const bool tangents = kTangents && range.records == SM_RECORDS_TANGENTS;
  const bool isPacked = kPacked && range.records == SM_RECORDS_PACKED;
#ifdef SM_PACKED_DECODER
  if (isPacked) packedRuns();
#endif
  if (kDenseRows && local < range.denseWorkgroups) {
#ifdef SM_PACKED_DECODER
    if (isPacked) {
      accumulatePackedDense(range, local);
      return;
    }
#endif
    accumulateDense(range, local, tangents);
    return;
  }
  // The member's sparse active target that owns it, the same way (their workgroups follow the
  // dense ones).
  lo = range.activeBase;
  hi = range.activeBase + range.activeCount;
  while (hi - lo > 1u) {
    const uint mid = (lo + hi) >> 1;
    if (activeTargets[mid].firstWorkgroup <= local) lo = mid; else hi = mid;
  }
  const ActiveTarget entry = activeTargets[lo];
#ifdef SM_PACKED_DECODER
  if (isPacked) {
    accumulatePackedSparse(range, entry, local);
    return;
  }
#endif
  const uint begin = (local - entry.firstWorkgroup) * SM_DELTAS_PER_WORKGROUP + gl_LocalInvocationID.x;

  for (uint k = 0u; k < SM_DELTAS_PER_THREAD; ++k) {
    const uint j = begin + k * SM_ACCUMULATE_WG_SIZE;
    if (j >= entry.deltaCount) break;
    // entry.segment is the same for the whole workgroup: a dynamically uniform index.
    const uint record = tangents ? 2u * (entry.firstDelta + j) : entry.firstDelta + j;
    const uvec4 r = loadRecord(entry.segment, record);
    const uint slot = range.accumBase + (tangents ? 3u : 2u) * r.x;
    const ivec3 p = positionSteps(r, entry.positionFactor);
    const ivec3 nrm = normalSteps(r, entry.normalFactor);
    accumAdd(slot, p);
    accumAdd(slot + 1u, nrm);
    if (tangents) accumAdd(slot + 2u, tangentSteps(loadRecord(entry.segment, record + 1u), entry.tangentFactor));
  }
}
