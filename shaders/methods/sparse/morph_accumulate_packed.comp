#version 460
// The accumulate pass with the packed records' decoder (accumulate_pass.glsl): for batches where
// some member's records are packed batches; the same sums as morph_accumulate.comp otherwise.
#extension GL_GOOGLE_include_directive : require
#define SM_PACKED_DECODER 1
#include "accumulate_pass.glsl"
