// GLSL-only helpers that turn accumulator sums into deltas, shared by morph_finalize.comp and the
// renderer's vertex shader so that the fused and the finalized paths compute identical values.
// Include after morph_interface.h.
#ifndef SPARSEMORPH_MORPH_DECODE_GLSL
#define SPARSEMORPH_MORPH_DECODE_GLSL

// `sum` is one packed accumulator word as its (low, high) 32-bit halves.
vec3 sm_decode(uvec2 sum, float unit) {
  return vec3(float(sm_accum_field32(sum.x, sum.y, 0u)), float(sm_accum_field32(sum.x, sum.y, 1u)),
              float(sm_accum_field32(sum.x, sum.y, 2u))) * unit;
}

// base + decoded sum; an untouched vertex (sum 0) keeps its base value bit for bit.
vec3 sm_morph_position(vec3 base, uvec2 sum, float unit) {
  return (sum.x | sum.y) != 0u ? base + sm_decode(sum, unit) : base;
}

// The base direction plus the decoded sum, renormalized; a zero-length result keeps the base.
vec3 sm_morph_direction(vec3 base, uvec2 sum, float unit) {
  if ((sum.x | sum.y) == 0u) return base;
  const vec3 m = base + sm_decode(sum, unit);
  const float len2 = dot(m, m);
  return len2 > 0.0 ? m * inversesqrt(len2) : base;
}

#endif
