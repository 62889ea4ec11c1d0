// The dense-attribute baseline, the classic renderer's way: each bound target's dense delta
// position and delta normal are vertex attributes, summed here with their weights. Compiled once
// per slot count (SM_DENSE_SLOTS, 1..SM_DENSE_ATTRIBUTE_SLOTS) so that a pipeline fetches only the
// targets it binds, and per layout: mesh_dense_attribute.vert (two snorm16 attributes a target)
// and mesh_dense_packed.vert (SM_DENSE_PACKED: the whole 16-byte record as one uvec4, unpacked here).
#include "dense_interface.h"
#include "mesh_vertex_interface.glsl"

#ifndef SM_DENSE_SLOTS
#error "SM_DENSE_SLOTS must be defined (the build compiles one module per slot count)"
#endif

#if SM_DENSE_PACKED
// Slot i: its record at location FIRST + i (dense_interface.h's words).
layout(location = SM_DENSE_ATTRIBUTE_FIRST_LOCATION) in uvec4 inRecord[SM_DENSE_SLOTS];
float sm_dense_lo(uint word) { return float(int(word << 16) >> 16); }
float sm_dense_hi(uint word) { return float(int(word) >> 16); }
#else
// Slot i: delta position at location FIRST + 2i, delta normal at FIRST + 2i + 1 (snorm16, xyz used).
layout(location = SM_DENSE_ATTRIBUTE_FIRST_LOCATION) in vec4 inDelta[2 * SM_DENSE_SLOTS];
#endif

// Set 1 (the method's own, methods/dense_attribute/): the bound slots' factors.
layout(set = SM_RENDER_PROGRAM_SET, binding = SM_DENSE_SET_SLOT_WEIGHTS, std140) uniform Slots { DenseSlotWeights slots; };

void main() {
  vec3 dp = vec3(0.0);
  vec3 dn = vec3(0.0);
  for (int i = 0; i < SM_DENSE_SLOTS; ++i) {
    const vec2 w = (i % 2 == 0) ? slots.weight[i / 2].xy : slots.weight[i / 2].zw;
#if SM_DENSE_PACKED
    // The slot's factors are for snorm16 values (q / 32767); the records hold q in +-32767.
    const uvec4 r = inRecord[i];
    const vec2 f = w * (1.0 / 32767.0);
    dp += f.x * vec3(sm_dense_lo(r.x), sm_dense_hi(r.x), sm_dense_lo(r.y));
    dn += f.y * vec3(sm_dense_lo(r.z), sm_dense_hi(r.z), sm_dense_lo(r.w));
#else
    dp += w.x * inDelta[2 * i].xyz;
    dn += w.y * inDelta[2 * i + 1].xyz;
#endif
  }
  vec3 position = inPosition + dp;
  vec3 normal = inNormal;
  if (dn != vec3(0.0)) {
    const vec3 m = normal + dn;
    const float len2 = dot(m, m);
    if (len2 > 0.0) normal = m * inversesqrt(len2);
  }
  sm_emit_vertex(position, normal, 0.0);  // only the fused sparse path knows the heat
}
