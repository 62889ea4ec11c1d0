#version 460
// The streaming reference: copies `count` uvec4s, one load and one store each.
layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Source { uvec4 source[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Destination { uvec4 destination[]; };
layout(push_constant) uniform Push { uint count; };

void main() {
  const uint stride = gl_NumWorkGroups.x * 64u;
  for (uint i = gl_GlobalInvocationID.x; i < count; i += stride) destination[i] = source[i];
}
