// The accumulator binding in the variant's form (sparse_variant.glsl): one uint64 a sum (three
// 21-bit fields), or, without 64-bit integers, three 32-bit words a sum (x, y, z step counts).
// A sum is `word` = the member's accumBase + stride * vertex + k (k: 0 position, 1 normal,
// 2 tangent) in both forms; the 32-bit form's words are word * 3 + component.
// Define SM_ACCUM_QUALIFIER (readonly, or empty) before the include.
#ifndef SPARSEMORPH_ACCUMULATOR_WORDS_GLSL
#define SPARSEMORPH_ACCUMULATOR_WORDS_GLSL

#ifdef SM_INT32
layout(set = 0, binding = SM_BINDING_ACCUM, std430) SM_ACCUM_QUALIFIER buffer Accum { uint accum[]; };
#else
layout(set = 0, binding = SM_BINDING_ACCUM, std430) SM_ACCUM_QUALIFIER buffer Accum { uint64_t accum[]; };
#endif

// The step counts of sum `word`.
ivec3 accumSteps(uint word) {
#ifdef SM_INT32
  return ivec3(int(accum[3u * word]), int(accum[3u * word + 1u]), int(accum[3u * word + 2u]));
#else
  const uvec2 sum = unpackUint2x32(accum[word]);
  return ivec3(sm_accum_field32(sum.x, sum.y, 0u), sm_accum_field32(sum.x, sum.y, 1u), sm_accum_field32(sum.x, sum.y, 2u));
#endif
}

#endif
