#!/usr/bin/env bash
# Quick start, command 2: install what is missing, build, run the whole test suite twice:
#   1. the Release build (build/), as users build it;
#   2. an AddressSanitizer + UndefinedBehaviorSanitizer build (build-sanitize/), so that no
#      out-of-bounds access, leak or undefined behaviour goes unnoticed.
# The GPU tests run on lavapipe with the Khronos validation layer (synchronization validation
# included) and fail on any error or warning it reports. SPARSEMORPH_SKIP_SANITIZE=1 skips pass 2.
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
