#pragma once
// The device's streaming reference: a plain copy shader, timed like morphbench's batched morph
// passes, to say how close a morph pass comes to what the device can move.
#include <cstdint>
#include <vector>

#include "sparsemorph/vulkan/gpu_device.h"

namespace sparsemorph {

// Wall time per copy of `elements` uvec4s (one load and one store each), `batch` copies back to
// back in one command buffer: one sample per submission, `repeats` of them after one warm-up.
// Empty when the buffer would exceed one storage-buffer binding (not measured).
std::vector<double> measureCopyShaderMs(const GpuDevice& device, std::uint64_t elements, std::uint32_t batch,
                                        std::uint32_t repeats);

}  // namespace sparsemorph
