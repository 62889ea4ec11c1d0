#include "reference_probe.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <vector>

#include "copy_probe.h"

#include "stats.h"

namespace morphbench {

namespace sm = sparsemorph;

ReferenceResult measureReference(const sm::GpuDevice& device, std::uint64_t activeDeltas, std::uint32_t repeats) {
  ReferenceResult out;
  out.bytes = activeDeltas * 48;
  const std::uint64_t elements = std::max<std::uint64_t>((activeDeltas * 3 + 1) / 2, 1);
  // Timed like the methods' morph passes (measure.h, batchedMs): 20 copies back to back in one
  // command buffer, wall time / 20. lavapipe's timestamps do not bracket compute work.
  out.copyShaderMs = statsOf(sm::measureCopyShaderMs(device, elements, 20, repeats)).median;

  // memcpy of half the bytes: it reads and writes each once, so it touches as many as the pass.
  std::vector<std::byte> from(out.bytes / 2 + 1, std::byte{1});
  std::vector<std::byte> to(from.size());
  std::vector<double> host;
  for (std::uint32_t r = 0; r < repeats + 2; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    std::memcpy(to.data(), from.data(), from.size());
    const auto t1 = std::chrono::steady_clock::now();
    // Read one byte back so the copy cannot be optimized away.
    if (to[static_cast<std::size_t>(r) % to.size()] != std::byte{1}) return out;
    if (r >= 2) host.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  out.memcpyMs = statsOf(host).median;
  return out;
}

}  // namespace morphbench
