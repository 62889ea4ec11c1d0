// The one definition of every struct, constant and bit-level helper shared by the C++ engine and
// the GLSL shaders. It is valid C++20 and valid GLSL 4.60 (with the int64 extensions, or with
// SM_INT32 defined: then its 64-bit helpers are left out); the engine
// checks sizes and offsets with static_asserts in engine/src/morph_interface_checks.cpp.
//
// Data flow of one evaluation of a batch of M members (instances of one or several meshes; a
// MorphInstance is a batch of one), see docs/format.md:
//   weights --compact (one workgroup per member)--> per member: ActiveTarget list, MorphState;
//            per batch: WorkRange list + the VkDispatchIndirectCommand (state slot 0)
//   WorkRanges + ActiveTargets + delta records --accumulate (one indirect dispatch)--> accumulators
//   accumulator + base --finalize (optional, per member)--> morphed vertices
#ifndef SPARSEMORPH_MORPH_INTERFACE_H
#define SPARSEMORPH_MORPH_INTERFACE_H

#ifdef __cplusplus
#include <cstdint>
namespace sparsemorph::gpu {
using uint = std::uint32_t;
using std::int64_t;
using std::uint64_t;
#define SM_INLINE constexpr
#else
#define SM_INLINE
#endif

// ---- workgroup shapes ------------------------------------------------------------------------
#define SM_COMPACT_MAX_WG_SIZE 128  // compact runs one subgroup wide, at most this many invocations
#define SM_ACCUMULATE_WG_SIZE 64
#define SM_DELTAS_PER_THREAD 4
#define SM_DELTAS_PER_WORKGROUP (SM_ACCUMULATE_WG_SIZE * SM_DELTAS_PER_THREAD)
#define SM_FINALIZE_WG_SIZE 64

// A member's dense pass runs where it reads at most this many times the active dense rows'
// records: it visits every vertex of their span for each of them (lavapipe runs a lane's
// skipped iteration anyway), so rows far apart in the mesh cost less as the records they are
// (a row keeps each record's index) in the sparse workgroups. Measured on lavapipe (AMD EPYC,
// RESULTS.md, "Each target in its cheapest encoding").
#define SM_DENSE_PASS_MAX_READS 2u

// Delta records may be split over this many storage-buffer bindings ("segments"), so a delta set
// larger than maxStorageBufferRange (128 MiB on lavapipe) still works. No target straddles two.
#define SM_MAX_SEGMENTS 8

// ---- descriptor set 0 ------------------------------------------------------------------------
#define SM_BINDING_WEIGHTS 0          // float[targetCount], written by the host
#define SM_BINDING_TARGETS 1          // TargetInfo[targetCount]
#define SM_BINDING_ACTIVE 2           // ActiveTarget[targetCount], written by compact
#define SM_BINDING_STATE 3            // MorphState, written by compact; also the indirect-dispatch buffer
#define SM_BINDING_ACCUM 4            // stride * vertexCount sums: packed position, normal (, tangent) (accumulator_words.glsl)
#define SM_BINDING_BASE 5             // float[6 * vertexCount]: base position xyz, base normal xyz
#define SM_BINDING_OUTPUT 6           // float[6 * vertexCount]: morphed position xyz, normal xyz
#define SM_BINDING_BASE_TANGENTS 7    // vec4[vertexCount]: base tangent xyz, handedness w (tangent meshes)
#define SM_BINDING_OUTPUT_TANGENTS 8  // vec4[vertexCount]: morphed tangent (tangent meshes)
#define SM_BINDING_MEMBERS 9          // BatchMember[memberCount], written by the host
#define SM_BINDING_RANGES 10          // range counter + WorkRange[memberCount], written by compact
#define SM_BINDING_INFLUENCES 11      // skinned meshes: joint influences (skin_interface.h), finalize only
#define SM_BINDING_JOINTS 12          // skinned meshes: SkinHeader + joint matrices of the member, finalize only
#define SM_BINDING_DELTAS 13          // uvec4 records[], an array of SM_MAX_SEGMENTS bindings
#define SM_BINDING_DELTA_TEXELS 14    // the same records as R32G32B32A32_UINT texels, all in one view
#define SM_BINDING_COUNT 15

// Specialization constant 0 of finalize: the mesh has tangents. Then each delta record is two
// uvec4 and the accumulator has three uint64 per vertex instead of two. Of accumulate: some
// member may have tangents (each member says whether it does: BatchMember.tangents).
#define SM_SPEC_TANGENTS 0
#define SM_SPEC_COMPACT_WG_SIZE 1  // morph_compact.comp local size: the device's subgroup size
// Specialization constant 2 of finalize: the mesh is skinned (MorphEvaluator made with a skin).
#define SM_SPEC_SKINNED 2
// Specialization constant 3 of accumulate: read the records from the storage-buffer segments
// (SM_BINDING_DELTAS) rather than from the one texel view (SM_BINDING_DELTA_TEXELS). A batch whose
// records all fit one view reads it (faster on lavapipe); lavapipe offers no dynamic indexing of
// texel-buffer arrays, so records spread over several segments are read as storage buffers.
#define SM_SPEC_STORAGE_RECORDS 3
// Specialization constant 4 of accumulate: some member has dense rows. Without, the dense pass is
// compiled out: lavapipe runs a branch's body under a lane mask even where no lane takes it,
// and a crowd of sparse records measured 20% slower with it left in.
#define SM_SPEC_DENSE_ROWS 4
// Specialization constant 5 of accumulate: some member's records are packed batches
// (SM_RECORDS_PACKED); without, their decoder is compiled out.
#define SM_SPEC_PACKED_RECORDS 5
// Specialization constant 6 of accumulate: entries of a packed batch each invocation keeps in
// registers, SM_PACKED_BATCH / the device's subgroup size (packed_records.glsl).
#define SM_SPEC_PACKED_RUN 6

// ---- delta record: 16 bytes (32 with tangents), one uvec4 load (two) per delta ----------------
// x: vertex index
// y: position delta x (low 16 bits), y (high 16 bits)   each a signed 16-bit multiple of
// z: position delta z (low),         normal delta x (high)   TargetInfo.positionStep,
// w: normal delta y (low),           normal delta z (high)   normalStep or tangentStep
// tangent meshes only, second uvec4:
// x: tangent delta x (low), y (high);  y: tangent delta z (low);  z, w: zero
#define SM_QUANT_MAX 32767
#define SM_RECORD_BYTES 16          // a delta record
#define SM_TANGENT_RECORD_BYTES 32  // a delta record of a mesh with tangents

// ---- packed records: the same entries, lossless, in batches of SM_PACKED_BATCH ----------------
// A mesh without tangents stores each target's records (sparse or a dense row, in order) as a
// stream of uvec4 from its TargetInfo.firstDelta, after the scheme of Unreal's morph target
// codec (batches of 64, bits per field chosen from the data), here with each field coded as its
// difference from the entry before, and the bits chosen per group of SM_PACKED_GROUP entries of a
// batch (a subgroup decodes a batch, packed_records.glsl):
//   offsets: ceil(batches / 4) uvec4, batch b's start (uvec4 from the stream's) in word b % 4
//   a batch of n <= SM_PACKED_BATCH entries, at its start:
//     H0: its first entry, a record exactly as above
//     H1: uvec4 of the widths of groups 0..3 (entries [16g, 16g + 16)): bits 0..4 field 0's code,
//         bits 5 + 4 (c - 1) .. field c's (c = 1..6, the six 16-bit values in record order);
//         field 0 is the index step - 1 (code 31: 32 bits), the others the difference zigzagged
//         (2d for d >= 0, -2d - 1 below: code 15 is 17 bits, for differences of up to 65535)
//     payload: entries 1..n-1 in order, each at its group's widths, its fields 0..6 in order,
//         least significant bit first, words in order (x, y, z, w of each uvec4); group 0 holds
//         entries 1..15 (entry 0 is H0)
// An entry spans at most 32 + 6 * 17 = 134 bits, so three uvec4 hold it from any start; each
// segment ends with SM_PACKED_TAIL_TEXELS zero uvec4 so that every such read stays in the buffer.
// Widths per 16 entries rather than per 64 took the bundled head from 8.7 to 7.5 bytes a delta
// (a field's width is set by its largest difference, and an index jump or a normal's crease
// widened a whole batch); zigzag instead of a minimum per field keeps the header at 32 bytes.
#define SM_PACKED_BATCH 64
#define SM_PACKED_GROUP 16
#define SM_PACKED_HEADER_TEXELS 2
#define SM_PACKED_TAIL_TEXELS 3

// WorkRange.records: how a member's records are laid out.
#define SM_RECORDS_PLAIN 0u     // 16-byte records
#define SM_RECORDS_TANGENTS 1u  // 32-byte records (the mesh has tangents)
#define SM_RECORDS_PACKED 2u    // packed batches (above)

// ---- accumulator: three 21-bit two's-complement fields in one uint64 -------------------------
// Integer addition is associative, so the sum is the same whatever order the atomics land in:
// evaluation is deterministic bit for bit. Fields 0 and 1 must stay within +-(2^20 - 1), field 2
// within +-(2^21 - 1); compact picks the unit so that they do (see MorphState.positionUnit).
#define SM_ACCUM_FIELD_BITS 21
#define SM_ACCUM_RANGE 1048576.0

// A target is stored as sparse records (one per vertex it moves, its index in x) or, where it
// moves much of the mesh (engine/src/morph/target_encoding.h), as a dense row: one record per
// vertex of [firstVertex, firstVertex + deltaCount), zero where it moves none, summed per vertex
// by the accumulate pass with one atomic per vertex for all the dense targets, not one per delta.
struct TargetInfo {
  uint segment;     // which delta binding holds this target's records
  uint firstDelta;  // first record within that segment (packed: its stream's first uvec4)
  uint deltaCount;  // number of records (sparse: vertices this target moves; dense: the row's length)
  uint dense;       // 1: a dense row
  float positionStep;   // position delta = quantized value * positionStep
  float normalStep;     // normal delta = quantized value * normalStep
  float positionBound;  // >= largest |position delta component| of this target
  float normalBound;    // >= largest |normal delta component| of this target
  float tangentStep;    // tangent delta = quantized value * tangentStep (0 without tangents)
  float tangentBound;
  uint firstVertex;     // a dense row's first vertex (0 for sparse records); packed: a multiple of SM_PACKED_BATCH
  uint pad2;
};

struct ActiveTarget {
  uint segment;
  uint firstDelta;
  uint deltaCount;
  uint firstWorkgroup;   // sparse: exclusive prefix sum of the workgroups of earlier ones; dense: the row's first vertex
  float positionFactor;  // weight * positionStep / positionUnit
  float normalFactor;    // weight * normalStep / normalUnit
  uint target;           // index into the target table, for debugging and tools
  float tangentFactor;   // weight * tangentStep / tangentUnit
};

struct MorphState {
  uint dispatchX;  // VkDispatchIndirectCommand for the accumulate pass (offset 0)
  uint dispatchY;
  uint dispatchZ;
  uint activeCount;       // targets with |weight| > threshold and at least one delta (sparse and dense)
  uint workgroupCount;    // accumulate workgroups that carry work (dispatchX * dispatchY >= this)
  float positionUnit;     // value of one accumulator step for positions
  float normalUnit;       // value of one accumulator step for normals
  uint activeDeltaCount;  // records the accumulate pass reads (a dense row's every entry)
  float tangentUnit;      // value of one accumulator step for tangents
  uint pad0;
  uint pad1;
  uint pad2;
};

// One member of a batch: where its weights, targets, active list, state and sums are.
struct BatchMember {
  uint weightBase;   // first weight; also the first entry of its ActiveTarget list (one per target)
  uint targetBase;   // first TargetInfo (members of one mesh share the mesh's table)
  uint targetCount;
  uint accumBase;    // first accumulator word (uint64) of its vertices
  uint stateSlot;    // MorphStateSlot holding its MorphState (0 for a batch of one)
  uint tangents;     // 1: 32-byte records, three accumulator words per vertex
  float threshold;   // a target is active when |weight| > threshold
  uint packed;       // 1: its records are packed batches (SM_RECORDS_PACKED)
};

// The accumulate workgroups of one member: compact allocates [firstWorkgroup, + its count) with
// one atomic per member, so the ranges are sorted by firstWorkgroup in allocation order. Its
// first denseWorkgroups sum the active dense rows over [denseFirstVertex, + SM_DELTAS_PER_WORKGROUP
// per workgroup), the rest its sparse active targets' records.
struct WorkRange {
  uint firstWorkgroup;
  uint activeBase;   // its BatchMember.weightBase: its sparse ActiveTargets start there
  uint activeCount;  // sparse active targets; the dense ones follow them
  uint accumBase;
  uint records;           // SM_RECORDS_PLAIN, _TANGENTS or _PACKED
  uint denseCount;        // active dense rows
  uint denseWorkgroups;
  uint denseFirstVertex;  // the lowest first vertex of the active dense rows
};
// The ranges binding starts with an allocation counter, (ranges << 44) | workgroups in a uint64,
// or (ranges << CompactParams.workgroupBits) | workgroups in a uint in the 32-bit variants (the
// batch keeps both fields within their bits: batch_rule.cpp), zero between evaluations (the
// member taking the last range resets it); the WorkRanges follow here.
#define SM_RANGES_HEADER_BYTES 32
#define SM_RANGE_WORKGROUP_BITS 44

// Members' states are 256 bytes apart so that each can be bound as a uniform block at its own
// offset (256 is the largest minUniformBufferOffsetAlignment Vulkan allows). Slot 0 holds the
// batch's indirect-dispatch arguments (and, in a batch of one, the member's state).
#define SM_STATE_SLOT_BYTES 256
struct MorphStateSlot {
  MorphState state;
  uint pad[52];
};

struct CompactParams {  // push constants of morph_compact.comp and morph_accumulate.comp
  uint memberCount;
  uint maxGroupsX;     // maxComputeWorkGroupCount[0] of the device
  uint workgroupBits;  // 32-bit variants: the allocation counter's low bits that count workgroups
  uint pad1;
};

struct FinalizeParams {  // push constants of morph_finalize.comp
  uint vertexCount;
  uint skin;  // 1: skin after the morph (skinned meshes whose joints were set); 0: the morph alone
  uint pad1;
  uint pad2;
};

// ---- bit helpers, identical in both languages --------------------------------------------------
// Signed 16-bit halves of a 32-bit word.
SM_INLINE int sm_unpack_lo16(uint v) { return int(v << 16) >> 16; }
SM_INLINE int sm_unpack_hi16(uint v) { return int(v) >> 16; }

// Three signed fixed-point values packed into one uint64 so that packed sums stay exact sums.
// (GLSL without 64-bit integers, the 32-bit variants of shaders/methods/sparse/, has none of these.)
#if defined(__cplusplus) || !defined(SM_INT32)
SM_INLINE uint64_t sm_pack_accum(int64_t c0, int64_t c1, int64_t c2) {
  return uint64_t(c0) + (uint64_t(c1) << 21) + (uint64_t(c2) << 42);
}
SM_INLINE int64_t sm_sign_extend21(uint64_t v) { return int64_t(v << 43) >> 43; }
// Field k (0, 1, 2) of a packed sum.
SM_INLINE int64_t sm_accum_field(uint64_t sum, uint k) {
  int64_t f0 = sm_sign_extend21(sum);
  if (k == 0) return f0;
  int64_t rest = (int64_t(sum) - f0) >> 21;
  int64_t f1 = sm_sign_extend21(uint64_t(rest));
  if (k == 1) return f1;
  return (rest - f1) >> 21;
}
#endif

// The same fields from the sum's two 32-bit halves with 32-bit arithmetic only, for shaders that
// decode per vertex: 64-bit shifts and int64 -> float conversions are emulated on many devices
// (lavapipe on AVX2 among them). Field k is sign-extend(raw bits of k + carry of field k - 1),
// the carry being 1 where the field below is negative. Equal to sm_accum_field(sum, k) for
// every sum within the documented ranges (tests/delta_encoding_test.cpp checks it).
SM_INLINE int sm_accum_field32(uint lo, uint hi, uint k) {
  const int f0 = int(lo << 11) >> 11;
  if (k == 0u) return f0;
  const uint w1 = (((lo >> 21) | (hi << 11)) & 0x1FFFFFu) + (f0 < 0 ? 1u : 0u);
  const int f1 = int(w1 << 11) >> 11;
  if (k == 1u) return f1;
  return (int(hi) >> 10) + int(w1 >> 21) + (f1 < 0 ? 1 : 0);
}

#ifdef __cplusplus
}  // namespace sparsemorph::gpu
#endif
#endif  // SPARSEMORPH_MORPH_INTERFACE_H
