#!/usr/bin/env bash
# Quick start, command 2: install what is missing, build, run the whole test suite twice, then fuzz:
#   1. the Release build (build/), as users build it;
#   2. an AddressSanitizer + UndefinedBehaviorSanitizer build (build-sanitize/), so that no
#      out-of-bounds access, leak or undefined behaviour goes unnoticed;
#   3. the libFuzzer targets (build-fuzz/, clang, ASan + UBSan), each for
#      SPARSEMORPH_FUZZ_SECONDS (45) from generated seeds (scripts/fuzz.sh).
# The GPU tests run on lavapipe with the Khronos validation layer (synchronization validation
# included) and fail on any error or warning it reports. SPARSEMORPH_SKIP_SANITIZE=1 skips pass 2,
# SPARSEMORPH_SKIP_FUZZ=1 pass 3. SPARSEMORPH_TSAN=1 adds an optional pass 4: the concurrency tests
# under ThreadSanitizer (scripts/tsan.sh).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SPARSEMORPH_BUILD_DIR:-$root/build}
jobs=$(nproc)
bash "$root/scripts/setup.sh"

echo "== pass 1: Release build in $build"
bash "$root/scripts/build.sh"
ctest --test-dir "$build" --output-on-failure --timeout 900 -j "$jobs"

if [[ "${SPARSEMORPH_SKIP_SANITIZE:-0}" != 1 ]]; then
  sanitize="$build-sanitize"
  echo "== pass 2: ASan + UBSan build in $sanitize"
  SPARSEMORPH_BUILD_DIR=$sanitize bash "$root/scripts/build.sh" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSPARSEMORPH_SANITIZE=ON
  ctest --test-dir "$sanitize" --output-on-failure --timeout 900 -j "$jobs"
fi

if [[ "${SPARSEMORPH_SKIP_FUZZ:-0}" != 1 ]]; then
  echo "== pass 3: fuzz targets in $build-fuzz"
  SPARSEMORPH_FUZZ_BUILD_DIR="$build-fuzz" bash "$root/scripts/fuzz.sh"
fi

if [[ "${SPARSEMORPH_TSAN:-0}" == 1 ]]; then
  echo "== pass 4: ThreadSanitizer in $build-tsan"
  SPARSEMORPH_TSAN_BUILD_DIR="$build-tsan" bash "$root/scripts/tsan.sh"
fi
