// The sparse-vertex gather (sparse_vertex_interface.h): the summed deltas of the active targets
// that move one vertex. One definition for the method's vertex shader and its pose pass; the
// includer defines SM_SV_SET, the set the method's bindings are in.
#include "sparse_vertex_interface.h"

#ifdef SM_SV_STORAGE_RECORDS
// A table or records past maxTexelBufferElements (65,536 on SwiftShader and in the spec's
// minimum): the same bindings as storage buffers (this module's own build, shaders/CMakeLists.txt).
layout(set = SM_SV_SET, binding = SM_SV_BINDING_VERTICES, std430) readonly buffer SvVertices { uvec4 svVertexTexels[]; };
layout(set = SM_SV_SET, binding = SM_SV_BINDING_RECORDS, std430) readonly buffer SvRecords { uvec4 svRecordTexels[]; };
uvec4 sm_sv_vertex_texel(uint i) { return svVertexTexels[i]; }
uvec4 sm_sv_record_texel(uint i) { return svRecordTexels[i]; }
#else
layout(set = SM_SV_SET, binding = SM_SV_BINDING_VERTICES) uniform usamplerBuffer svVertices;
layout(set = SM_SV_SET, binding = SM_SV_BINDING_RECORDS) uniform usamplerBuffer svRecords;
uvec4 sm_sv_vertex_texel(uint i) { return texelFetch(svVertices, int(i)); }
uvec4 sm_sv_record_texel(uint i) { return texelFetch(svRecords, int(i)); }
#endif
layout(set = SM_SV_SET, binding = SM_SV_BINDING_ACTIVE) uniform usamplerBuffer svActive;
layout(set = SM_SV_SET, binding = SM_SV_BINDING_SCALES) uniform samplerBuffer svScales;
layout(set = SM_SV_SET, binding = SM_SV_BINDING_PARAMS, std140) uniform SvParams { SparseVertexParams svParams; };
layout(set = SM_SV_SET, binding = SM_SV_BINDING_WEIGHTS) uniform samplerBuffer svWeights;
layout(set = SM_SV_SET, binding = SM_SV_BINDING_STEPS) uniform samplerBuffer svSteps;

// The variant (sparse_vertex_interface.h): mapped weights, tangents, rows past one texel,
// records two at a time, dense rows and no sparse target, each a bit of a specialization
// constant (and the dense loop's length another), so that no pipeline carries a branch it never
// takes: the driver folds the constant's branches when it makes the pipeline. On
// lavapipe a branch left in is not skipped: both sides run under a lane mask, and a loop's body
// runs once even when no lane enters it, so what a loop body holds costs every vertex.
layout(constant_id = SM_SV_SPEC_VARIANT) const int SM_SV_VARIANT = 0;
const bool SM_SV_IS_MAPPED = (SM_SV_VARIANT & SM_SV_VARIANT_MAPPED) != 0;
const bool SM_SV_IS_TANGENTS = (SM_SV_VARIANT & SM_SV_VARIANT_TANGENTS) != 0;
const bool SM_SV_IS_WIDE = (SM_SV_VARIANT & SM_SV_VARIANT_WIDE) != 0;
const bool SM_SV_IS_PAIRS = (SM_SV_VARIANT & SM_SV_VARIANT_PAIRS) != 0;
const bool SM_SV_IS_DENSE = (SM_SV_VARIANT & SM_SV_VARIANT_DENSE) != 0;
const bool SM_SV_IS_NO_SPARSE = (SM_SV_VARIANT & SM_SV_VARIANT_NO_SPARSE) != 0;

layout(constant_id = SM_SV_SPEC_DENSE_LENGTH) const uint SM_SV_DENSE_LENGTH = 0u;

// Target t's weight times its steps (a weight that adds nothing: zero).
vec4 sm_sv_scales(int t) {
  if (SM_SV_IS_MAPPED) {
    const float w = texelFetch(svWeights, t).x;
    return isnan(w) || isinf(w) ? vec4(0.0) : w * texelFetch(svSteps, t);
  }
  return texelFetch(svScales, t);
}

vec2 sm_sv_halves(uint word) {  // the two signed 16-bit halves, low first
  return vec2(float(int(word << 16) >> 16), float(int(word) >> 16));
}

// The first texel of vertex v's row, fetched (the pose pass; the vertex stage gets it as an input).
uvec4 sm_sv_first(uint v) { return sm_sv_vertex_texel(v * ((svParams.maskWords + 4u) / 4u)); }

// Record `record`, scaled by `s` (its target's weight x steps), added.
void sm_sv_add_scaled(uint record, vec4 s, inout vec3 dp, inout vec3 dn, inout vec3 dt) {
  uvec4 r;
  if (SM_SV_IS_TANGENTS) {
    r = sm_sv_record_texel(record * 2u);
    const uvec4 q = sm_sv_record_texel(record * 2u + 1u);
    const vec2 f = sm_sv_halves(q.x), g = sm_sv_halves(q.y);
    dt += s.z * vec3(f.x, f.y, g.x);
  } else {
    r = sm_sv_record_texel(record);
  }
  const vec2 a = sm_sv_halves(r.x), c = sm_sv_halves(r.y), e = sm_sv_halves(r.z);
  dp += s.x * vec3(a.x, a.y, c.x);
  dn += s.y * vec3(c.y, e.x, e.y);
}

// Record `record` of target t, added.
void sm_sv_add(uint record, int t, inout vec3 dp, inout vec3 dn, inout vec3 dt) {
  sm_sv_add_scaled(record, sm_sv_scales(t), dp, dn, dt);
}

// The listed dense rows whose range holds vertex v, in list order (target order).
void sm_sv_dense(uint v, inout vec3 dp, inout vec3 dn, inout vec3 dt) {
  const uint count = SM_SV_DENSE_LENGTH > 0u ? SM_SV_DENSE_LENGTH : svParams.denseCount;
  for (uint i = 0u; i < count; ++i) {
    const uvec4 row = svParams.denseRows[i];
    const uint k = v - row.y;  // wraps past the range below it
    // Selects, not a branch: lavapipe runs a branch's body under a lane mask anyway.
    const bool inside = k < row.z;
    const vec4 s = SM_SV_IS_MAPPED ? sm_sv_scales(int(row.w)) : svParams.denseScales[i];
    sm_sv_add_scaled(row.x + (inside ? k : 0u), inside ? s : vec4(0.0), dp, dn, dt);
  }
}

// Takes the lowest set bit of `bits` (lowest word first; words are picked by selects, as a vector
// indexed by a variable costs more): its record and its target.
void sm_sv_next(inout uvec3 bits, uvec3 mask, uvec3 starts, out uint record, out int target) {
  const bool inX = bits.x != 0u, inY = !inX && bits.y != 0u;
  const uint word = inX ? bits.x : inY ? bits.y : bits.z;
  const uint full = inX ? mask.x : inY ? mask.y : mask.z;
  const int b = findLSB(word);
  const uint bit = 1u << uint(b);
  bits = uvec3(inX ? bits.x ^ bit : bits.x, inY ? bits.y ^ bit : bits.y, inX || inY ? bits.z : bits.z ^ bit);
  record = (inX ? starts.x : inY ? starts.y : starts.z) + uint(bitCount(full & (bit - 1u)));
  target = b + (inX ? 0 : inY ? 32 : 64);
}

// `first` is the vertex's first row texel (the vertex stage has it as a vertex input). The dense
// rows first, then the sparse records, each in target order, so that every run and every stage
// sums alike.
void sm_sv_gather(uint v, uvec4 first, out vec3 dp, out vec3 dn, out vec3 dt) {
  dp = vec3(0.0);
  dn = vec3(0.0);
  dt = vec3(0.0);
  if (SM_SV_IS_DENSE) sm_sv_dense(v, dp, dn, dt);
  if (SM_SV_IS_NO_SPARSE) return;
if (!SM_SV_IS_WIDE) {
    // Up to three mask words (96 targets): the row is `first` alone, and one loop takes the set
    // bits of all three, lowest word first (one loop body per vertex at least, not one per word):
    // one record an iteration, or two (the pairs variant: half the iterations where a vertex has
    // many, one more fetch in the body every vertex runs once). The same sums in the same order.
    const uvec3 mask = first.yzw;  // words past maskWords are zero
    uvec3 bits = mask;  // mapped: every target that moves the vertex; its weight is read as written
    if (!SM_SV_IS_MAPPED) bits &= svParams.activeWords[0].xyz;
    const uint below1 = first.x + uint(bitCount(mask.x));
    const uint below2 = below1 + uint(bitCount(mask.y));
    const uvec3 starts = uvec3(first.x, below1, below2);
    while ((bits.x | bits.y | bits.z) != 0u) {
      uint record;
      int target;
      sm_sv_next(bits, mask, starts, record, target);
      if (SM_SV_IS_PAIRS) {
        const bool two = (bits.x | bits.y | bits.z) != 0u;
        uint second = record;
        int other = target;
        if (two) sm_sv_next(bits, mask, starts, second, other);
        sm_sv_add(record, target, dp, dn, dt);
        if (two) sm_sv_add(second, other, dp, dn, dt);
      } else {
        sm_sv_add(record, target, dp, dn, dt);
      }
    }
    return;
  }
  // Rows past one texel: word by word, a loop per word, each from its 16-byte texel (a texel a
  // fetch, not a word: the table then fits maxTexelBufferElements four times as large a mesh).
  uint offset = first.x;
  const uint words = svParams.maskWords;
  const uint row = v * ((words + 4u) / 4u) * 4u;  // in words
  for (uint w = 0u; w < words; ++w) {
    const uint word = row + 1u + w;
    const uint mask = sm_sv_vertex_texel(word >> 2u)[word & 3u];
    uint bits = mask;  // mapped: every target that moves the vertex
    if (!SM_SV_IS_MAPPED) {
      bits &= w < uint(SM_SV_UNIFORM_WORDS) ? svParams.activeWords[w / 4u][w % 4u] : texelFetch(svActive, int(w)).x;
    }
    while (bits != 0u) {
      const int b = findLSB(bits);
      bits &= bits - 1u;
      sm_sv_add(offset + uint(bitCount(mask & ((1u << uint(b)) - 1u))), int(w * 32u) + b, dp, dn, dt);
    }
    offset += uint(bitCount(mask));
  }
}

// The base direction plus its delta, renormalized; a zero-length sum keeps the base (as the
// CPU reference does).
vec3 sm_sv_direction(vec3 base, vec3 delta) {
  if (delta == vec3(0.0)) return base;
  const vec3 m = base + delta;
  const float len2 = dot(m, m);
  return len2 > 0.0 ? m * inversesqrt(len2) : base;
}
