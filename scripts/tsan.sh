#!/usr/bin/env bash
# The optional ThreadSanitizer pass (scripts/test.sh runs it with SPARSEMORPH_TSAN=1): the library
# and tests/gpu_concurrency_test.cpp built with -fsanitize=thread in build-tsan/, then run under
# the validation layer like every GPU test. Fails on any data race TSan reports.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SPARSEMORPH_TSAN_BUILD_DIR:-$root/build-tsan}
mkdir -p "$build"
cmake -S "$root" --preset tsan -B "$build" > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j "$(nproc)"
TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$root/tests/tsan/tsan.supp} "$build/tests/tsan/tsan_tests"
