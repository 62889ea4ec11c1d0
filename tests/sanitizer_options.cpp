// Linked into the test programs of the sanitizer pass (SPARSEMORPH_SANITIZE=ON): the sanitizers
// read these at start-up, so no list-valued environment has to survive ctest's test discovery.
#include <cstdlib>

extern "C" const char* __lsan_default_options() { return "suppressions=" SPARSEMORPH_LSAN_SUPPRESSIONS; }
extern "C" const char* __ubsan_default_options() { return "print_stacktrace=1:halt_on_error=1"; }

namespace {
// Tools the tests start (morphrender, the determinism helper) inherit the suppressions.
const int kExported = ::setenv("LSAN_OPTIONS", "suppressions=" SPARSEMORPH_LSAN_SUPPRESSIONS, 0);
}  // namespace
