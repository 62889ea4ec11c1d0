#version 460
// A planted pipeline past the spec's minimum limits (tests/gpu_profile_test.cpp): 256 invocations
// (the minimum maxComputeWorkGroupInvocations is 128) and 20 KiB of shared memory (16 KiB), its
// width a specialization constant so that the check reads the specialized size.
layout(local_size_x_id = 0) in;
layout(set = 0, binding = 0, std430) writeonly buffer Destination { float destination[]; };
shared float scratch[5120];

void main() {
  scratch[gl_LocalInvocationID.x] = float(gl_LocalInvocationID.x);
  barrier();
  destination[gl_LocalInvocationID.x] = scratch[gl_WorkGroupSize.x - 1u - gl_LocalInvocationID.x];
}
