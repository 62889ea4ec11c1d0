#version 460
// A planted out-of-bounds read (tests/gpu_harness_test.cpp): reads `source` at `index`, past its
// end when the test says so, for GPU-assisted validation to report.
layout(local_size_x = 1) in;
layout(set = 0, binding = 0, std430) readonly buffer Source { uint source[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Destination { uint destination[]; };
layout(push_constant) uniform Push { uint index; };

void main() { destination[0] = source[index]; }
