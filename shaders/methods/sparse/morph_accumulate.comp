#version 460
// Pass 2, one indirect dispatch for the whole batch with the arguments compact wrote: every
// workgroup takes SM_DELTAS_PER_WORKGROUP consecutive deltas of one sparse active target of one
// member, or as many vertices of its active dense rows, and adds them into that member's packed
// fixed-point accumulator. Per delta: one 16-byte load and at most two 64-bit atomics (six 32-bit
// ones in the 32-bit builds), the fewest buffer accesses we found for a deterministic scatter.
// Built three ways (sparse_variant.glsl): 64-bit atomics, 32-bit atomics (a component a word, the
// same integer sums), and 32-bit without subgroup arithmetic. The body is accumulate_pass.glsl;
// morph_accumulate_packed.comp is the same with the packed records' decoder.
#extension GL_GOOGLE_include_directive : require
#include "accumulate_pass.glsl"
