#include "sparsemorph/vulkan/memory_budget.h"

namespace sparsemorph {

bool DeviceMemoryBudget::reserve(std::uint64_t bytes) {
  std::int64_t fail = failIn_.load();
  while (fail >= 0) {  // the countdown of failAllocation, shared by every thread
    if (failIn_.compare_exchange_weak(fail, fail - 1)) {
      if (fail == 0) return false;
      break;
    }
  }
  std::uint64_t now = used_.load();
  do {
    if (bytes > limit_ || now > limit_ - bytes) return false;
  } while (!used_.compare_exchange_weak(now, now + bytes));
  std::uint64_t peak = peak_.load();
  while (now + bytes > peak && !peak_.compare_exchange_weak(peak, now + bytes)) {
  }
  ++live_;
  ++made_;
  return true;
}

void DeviceMemoryBudget::release(std::uint64_t bytes) {
  used_ -= bytes;
  --live_;
}

}  // namespace sparsemorph
