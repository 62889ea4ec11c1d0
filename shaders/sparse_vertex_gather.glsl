// The sparse-vertex gather (sparse_vertex_interface.h): the summed deltas of the active targets
// that move one vertex. One definition for the method's vertex shader and its pose pass; the
// includer defines SM_SV_SET, the set the method's bindings are in.
#include "sparse_vertex_interface.h"

layout(set = SM_SV_SET, binding = SM_SV_BINDING_VERTICES) uniform usamplerBuffer svVertices;
layout(set = SM_SV_SET, binding = SM_SV_BINDING_RECORDS) uniform usamplerBuffer svRecords;
layout(set = SM_SV_SET, binding = SM_SV_BINDING_ACTIVE) uniform usamplerBuffer svActive;
layout(set = SM_SV_SET, binding = SM_SV_BINDING_SCALES) uniform samplerBuffer svScales;
layout(set = SM_SV_SET, binding = SM_SV_BINDING_PARAMS, std140) uniform SvParams { SparseVertexParams svParams; };
layout(set = SM_SV_SET, binding = SM_SV_BINDING_WEIGHTS) uniform samplerBuffer svWeights;
layout(set = SM_SV_SET, binding = SM_SV_BINDING_STEPS) uniform samplerBuffer svSteps;
layout(set = SM_SV_SET, binding = SM_SV_BINDING_WORDS) uniform usamplerBuffer svWords;

// Target t's weight times its steps, or zero for a weight that adds nothing.
vec4 sm_sv_scales(int t) {
  if (svParams.mapped == 0u) return texelFetch(svScales, t);
  const float w = texelFetch(svWeights, t).x;
  return isnan(w) || isinf(w) ? vec4(0.0) : w * texelFetch(svSteps, t);
}

vec2 sm_sv_halves(uint word) {  // the two signed 16-bit halves, low first
  return vec2(float(int(word << 16) >> 16), float(int(word) >> 16));
}

// The first texel of vertex v's row, fetched (the pose pass; the vertex stage gets it as an input).
uvec4 sm_sv_first(uint v) { return texelFetch(svVertices, int(v * ((svParams.maskWords + 4u) / 4u))); }

// Deltas in target order, so that every run and every stage sums alike.
// The records of one mask word's active targets, added; `offset` moves past the word's records.
void sm_sv_add_word(uint w, uint mask, uint on, inout uint offset, inout vec3 dp, inout vec3 dn, inout vec3 dt) {
  uint bits = mask & on;
  while (bits != 0u) {
    const int b = findLSB(bits);
    bits &= bits - 1u;
    const vec4 s = sm_sv_scales(int(w * 32u) + b);
    if (s == vec4(0.0)) continue;  // a mapped zero weight: its record adds nothing
    const uint record = offset + uint(bitCount(mask & ((1u << uint(b)) - 1u)));
    const uvec4 r = texelFetch(svRecords, int(record * svParams.recordTexels));
    const vec2 a = sm_sv_halves(r.x), c = sm_sv_halves(r.y), e = sm_sv_halves(r.z);
    dp += s.x * vec3(a.x, a.y, c.x);
    dn += s.y * vec3(c.y, e.x, e.y);
    if (svParams.recordTexels > 1u) {
      const uvec4 t = texelFetch(svRecords, int(record * 2u + 1u));
      const vec2 f = sm_sv_halves(t.x), g = sm_sv_halves(t.y);
      dt += s.z * vec3(f.x, f.y, g.x);
    }
  }
  offset += uint(bitCount(mask));
}

// Mask word w's active bits: the frame's, or every bit for mapped weights.
uint sm_sv_on(uint w) {
  if (svParams.mapped != 0u) return 0xFFFFFFFFu;
  return w < uint(SM_SV_UNIFORM_WORDS) ? svParams.activeWords[w / 4u][w % 4u] : texelFetch(svActive, int(w)).x;
}

// `first` is the vertex's first row texel (the vertex stage has it as a vertex input). Deltas in
// target order, so that every run and every stage sums alike. Up to three mask words (96
// targets) the row is that texel alone and the words are unrolled with constant indices: on
// lavapipe a vector or array indexed by a variable costs each vertex more than its records do.
void sm_sv_gather(uint v, uvec4 first, out vec3 dp, out vec3 dn, out vec3 dt) {
  dp = vec3(0.0);
  dn = vec3(0.0);
  dt = vec3(0.0);
  uint offset = first.x;
  const uint words = svParams.maskWords;
  if (words <= 3u) {
    const bool mapped = svParams.mapped != 0u;
    const uvec4 on = mapped ? uvec4(0xFFFFFFFFu) : svParams.activeWords[0];
    sm_sv_add_word(0u, first.y, on.x, offset, dp, dn, dt);
    sm_sv_add_word(1u, first.z, on.y, offset, dp, dn, dt);  // words past maskWords are zero
    sm_sv_add_word(2u, first.w, on.z, offset, dp, dn, dt);
    return;
  }
  const int row = int(v * ((words + 4u) / 4u) * 4u);  // in words
  for (uint w = 0u; w < words; ++w) {
    sm_sv_add_word(w, texelFetch(svWords, row + 1 + int(w)).x, sm_sv_on(w), offset, dp, dn, dt);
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
