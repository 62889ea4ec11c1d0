#pragma once
// Fault injection for the tests of the failure paths (not installed: sparsemorph_testing).
#include <cstdint>

#include "sparsemorph/vulkan/memory_budget.h"

namespace sparsemorph {

struct FaultInjection {
  // The n-th allocation through `budget` from now (0: the next one) is refused as if the device
  // were out of memory, whatever the limit.
  static void failAllocation(DeviceMemoryBudget& budget, std::uint64_t n) {
    budget.failIn_.store(static_cast<std::int64_t>(n));
  }
};

}  // namespace sparsemorph
