// The sparse-vertex method's data, shared by C++ (engine/src/methods/sparse_vertex_method.cpp) and
// GLSL (sparse_vertex_gather.glsl). Per mesh, vertex-major: for every vertex, the offset of its
// first record and one mask word per 32 targets (bit t % 32 of word t / 32: target t moves the
// vertex, and has a record); the records of a vertex in target order. Per morph: the frame's
// active mask (bit set: the weight is nonzero) and each target's weight times its steps. A vertex
// fetches one record per set bit of (its mask AND the active mask), at offset + the number of its
// mask bits below: only the active targets' deltas, in the vertex stage, no compute pass.
// Targets that move much of the mesh are dense rows instead (engine/src/morph/target_encoding.h):
// one record per vertex of the target's range, after the sparse records, no mask bit; every
// vertex loops over the frame's dense entries in the parameter block (a loop of the same length
// in every lane) and fetches its record of each whose range holds it.
#ifndef SPARSEMORPH_SPARSE_VERTEX_INTERFACE_H
#define SPARSEMORPH_SPARSE_VERTEX_INTERFACE_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/vec4.hpp>
namespace sparsemorph::gpu {
using uint = std::uint32_t;
using uvec4 = glm::uvec4;
using vec4 = glm::vec4;
#endif

// Descriptor bindings of the method's set (set 1 of the renderer's pipeline; set 0 of the pose pass).
#define SM_SV_BINDING_VERTICES 0  // usamplerBuffer R32G32B32A32_UINT: per vertex [offset, mask words...], whole texels
#define SM_SV_BINDING_RECORDS 1   // usamplerBuffer R32G32B32A32_UINT: a record a texel (two with tangents);
                                  // it and the table past maxTexelBufferElements: storage buffers
                                  // (the SM_SV_STORAGE_RECORDS builds)
#define SM_SV_BINDING_ACTIVE 2    // usamplerBuffer R32_UINT: the frame's active mask words past SM_SV_UNIFORM_WORDS
#define SM_SV_BINDING_SCALES 3    // samplerBuffer R32G32B32A32_SFLOAT: per target weight x (position, normal, tangent) step
#define SM_SV_BINDING_PARAMS 4    // uniform SparseVertexParams
#define SM_SV_BINDING_WEIGHTS 5   // samplerBuffer R32_SFLOAT: the weights as written (mapped weights)
#define SM_SV_BINDING_STEPS 6     // samplerBuffer R32G32B32A32_SFLOAT: per target (position, normal, tangent) step
#define SM_SV_BINDING_COUNT 7

// The pose pass (sparse_vertex_pose.comp): its own set, after the method's.
#define SM_SV_POSE_BINDING_BASE 0          // MorphVertex[]: the base
#define SM_SV_POSE_BINDING_OUTPUT 1        // MorphVertex[]: the posed vertices
#define SM_SV_POSE_BINDING_TANGENTS 2      // vec4[]: the base tangents (a placeholder without)
#define SM_SV_POSE_BINDING_TANGENTS_OUT 3  // vec4[]: morphed tangents (xyz renormalized, w kept)
#define SM_SV_POSE_BINDING_COUNT 4
#define SM_SV_POSE_WG_SIZE 64
// Active mask words held in the parameter block itself (2,048 targets): one uniform read per
// word, the same for every lane; the rest come from the texel buffer.
#define SM_SV_UNIFORM_WORDS 64
// Dense rows a mesh keeps at most (the densest targets; the rest stay sparse), all listed in the
// parameter block with mapped weights.
#define SM_SV_MAX_DENSE 256

// The variant, a specialization constant of the vertex stage and the pose pass (constant_id
// SM_SV_SPEC_VARIANT, past the renderer's own): a bit for mapped weights, one for records with
// tangents, one for rows past one texel (more than three mask words), one for records taken two
// at a time (narrow rows only; the host picks it for dense poses), one for dense rows.
#define SM_SV_SPEC_VARIANT 16
#define SM_SV_VARIANT_MAPPED 1
#define SM_SV_VARIANT_TANGENTS 2
#define SM_SV_VARIANT_WIDE 4
#define SM_SV_VARIANT_PAIRS 8
// Some dense entry is listed: the dense loop is compiled in (lavapipe runs a loop's body once
// even where no lane enters it, so a mesh or frame without dense rows leaves it out).
#define SM_SV_VARIANT_DENSE 16
// No sparse target is active (host weights): the mask gather is compiled out, as the dense loop
// is without dense entries.
#define SM_SV_VARIANT_NO_SPARSE 32

// Specialization constant: the dense loop's length where it is fixed, 0 where it runs to
// denseCount. Fixed, the driver unrolls it and reads each entry from a constant offset of the
// parameter block: on lavapipe (AMD EPYC, the scan preset, 8 dense rows) 0.95 ms a frame against
// the loop's 2.2. The host lists the frame's entries padded to one of SM_SV_DENSE_LENGTHS'
// lengths with empty ranges; past the longest, the loop runs to denseCount.
#define SM_SV_SPEC_DENSE_LENGTH 17
#define SM_SV_DENSE_LENGTHS 1, 2, 3, 4, 6, 8, 12, 16, 24, 32

// A vertex's row: ceil((maskWords + 1) / 4) texels of [offset, mask word 0, 1, ...], zero-padded:
// up to three mask words (96 targets) in one fetch.
// A record: position xyz then normal xyz as signed 16-bit multiples of the target's steps, in
// words x = px | py << 16, y = pz | nx << 16, z = ny | nz << 16; w = 0. With tangents a second
// texel follows: x = tx | ty << 16, y = tz.
// Host weights: the active mask and the scales as setWeights made them. Mapped weights (the
// mapped variant; `mapped` = 1 for the record): every mask bit taken, each record's weight read as written (zero, NaN and
// Inf skipped) and multiplied by its target's steps here: no host pass over the targets.
// Dense entries: host weights list the frame's active dense targets with their scales; mapped
// weights list every dense target, each weight read as written.
struct SparseVertexParams {
  uint maskWords;      // mask words per vertex: ceil(targets / 32)
  uint recordTexels;   // texels per record: 1, or 2 with tangents
  uint vertexCount;
  uint mapped;
  uint denseCount;     // entries listed in denseRows
  uint pad0;
  uint pad1;
  uint pad2;
  uvec4 activeWords[SM_SV_UNIFORM_WORDS / 4];  // the first active mask words
  uvec4 denseRows[SM_SV_MAX_DENSE];   // x: the record of its first vertex, y: that vertex, z: vertices, w: target
  vec4 denseScales[SM_SV_MAX_DENSE];  // host weights: entry i's weight x its (position, normal, tangent) steps
};

#ifdef __cplusplus
static_assert(sizeof(SparseVertexParams) == 32 + SM_SV_UNIFORM_WORDS * 4 + SM_SV_MAX_DENSE * 32);
// One uniform block on every device: within maxUniformBufferRange's required minimum (16384).
static_assert(sizeof(SparseVertexParams) <= 16384);
}  // namespace sparsemorph::gpu
#endif

#endif
