// One libFuzzer executable per target: SM_FUZZ_TARGET names the entry (fuzz_entries.h).
#include <cstdio>
#include <cstdlib>

#include "fuzz_entries.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const sparsemorph::fuzz::Entry entry = sparsemorph::fuzz::entryNamed(SM_FUZZ_TARGET);
  if (!entry(sparsemorph::fuzz::Bytes(data, size))) {
    std::fprintf(stderr, "fuzz %s: invariant broken\n", SM_FUZZ_TARGET);
    std::abort();
  }
  return 0;
}
