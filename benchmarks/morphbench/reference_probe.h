#pragma once
// Reference figures measured in the same run as the methods: a plain copy shader over as many
// bytes and buffer accesses as the sparse accumulate makes, and a native memcpy of as many bytes.
// They say how close the sparse pass comes to what the device (and the machine) can stream.
#include <cstdint>

#include <sparsemorph/vulkan/context.h>

namespace morphbench {

struct ReferenceResult {
  std::uint64_t bytes = 0;    // read + written by the sparse accumulate (48 per active delta)
  double copyShaderMs = 0.0;  // per copy, batched wall time (see measure.h), median
  double memcpyMs = 0.0;      // host, median
};

// Per active delta the accumulate reads a 16-byte record and does two 64-bit atomics (read and
// write 8 bytes each): 48 bytes and three accesses. The copy shader moves uvec4s (two accesses,
// 32 bytes each), 1.5 per delta: the same bytes and accesses.
ReferenceResult measureReference(const sparsemorph::GpuDevice& device, std::uint64_t activeDeltas,
                                 std::uint32_t repeats);

}  // namespace morphbench
