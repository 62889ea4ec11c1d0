// GLSL-only helpers that turn accumulator sums into deltas, shared by morph_finalize.comp and the
// renderer's vertex shader so that the fused and the finalized paths compute identical values.
// Include after morph_interface.h.
#ifndef SPARSEMORPH_MORPH_DECODE_GLSL
#define SPARSEMORPH_MORPH_DECODE_GLSL

// A sum is either one packed accumulator word as its (low, high) 32-bit halves (uvec2), or its
// three step counts (ivec3: the 32-bit accumulator's words, or the fields of a packed word). Both
// forms of one sum decode to the same value bit for bit.
ivec3 sm_steps(uvec2 sum) {
  return ivec3(sm_accum_field32(sum.x, sum.y, 0u), sm_accum_field32(sum.x, sum.y, 1u), sm_accum_field32(sum.x, sum.y, 2u));
}
vec3 sm_decode(ivec3 steps, float unit) { return vec3(steps) * unit; }
vec3 sm_decode(uvec2 sum, float unit) { return sm_decode(sm_steps(sum), unit); }

// base + decoded sum; an untouched vertex (sum 0) keeps its base value bit for bit.
vec3 sm_morph_position(vec3 base, ivec3 steps, float unit) {
  return steps != ivec3(0) ? base + sm_decode(steps, unit) : base;
}
vec3 sm_morph_position(vec3 base, uvec2 sum, float unit) { return sm_morph_position(base, sm_steps(sum), unit); }

// The base direction plus the decoded sum, renormalized; a zero-length result keeps the base.
vec3 sm_morph_direction(vec3 base, ivec3 steps, float unit) {
  if (steps == ivec3(0)) return base;
  const vec3 m = base + sm_decode(steps, unit);
  const float len2 = dot(m, m);
  return len2 > 0.0 ? m * inversesqrt(len2) : base;
}
vec3 sm_morph_direction(vec3 base, uvec2 sum, float unit) { return sm_morph_direction(base, sm_steps(sum), unit); }

#endif
