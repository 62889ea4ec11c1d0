#pragma once
// What a compute shader asks of a device, read from its SPIR-V (after specialization): its
// workgroup size and the workgroup (shared) memory it declares. Under a device profile every
// compute pipeline the library makes is checked against the profile's limits with it
// (vk::createComputePipeline), since the validation layer checks the real device's.
#include <array>
#include <cstdint>
#include <span>

#include <vulkan/vulkan.h>

namespace sparsemorph::vk {

struct ComputeShape {
  std::array<std::uint32_t, 3> workgroupSize{1, 1, 1};
  std::uint64_t sharedBytes = 0;  // Workgroup variables at their natural sizes (no padding)
};

// Reads LocalSize, LocalSizeId or a WorkgroupSize built-in (spec constants resolved through
// `specialization`, which may be null) and sums the Workgroup variables' sizes. Unknown or
// malformed words leave the defaults (a 1x1x1 workgroup, no shared memory).
ComputeShape computeShapeOf(std::span<const std::uint32_t> spirv, const VkSpecializationInfo* specialization);

}  // namespace sparsemorph::vk
