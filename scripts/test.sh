#!/usr/bin/env bash
# Quick start, command 2: install what is missing, build Release (build/), run the whole test suite.
# The GPU tests run on lavapipe with the Khronos validation layer (synchronization validation
# included) and fail on any error or warning it reports. About 10 minutes from a fresh clone on
# two cores (docs/TESTING.md). CI (.ci/run) runs this, then the sanitizer and fuzz passes
# (scripts/sanitize.sh, scripts/fuzz.sh); SPARSEMORPH_TSAN=1 adds the ThreadSanitizer pass here.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SPARSEMORPH_BUILD_DIR:-$root/build}
bash "$root/scripts/setup.sh"

echo "== Release build in $build"
bash "$root/scripts/build.sh"
ctest --test-dir "$build" --output-on-failure --timeout 900 -j "$(nproc)"

if [[ "${SPARSEMORPH_TSAN:-0}" == 1 ]]; then
  echo "== ThreadSanitizer in $build-tsan"
  SPARSEMORPH_TSAN_BUILD_DIR="$build-tsan" bash "$root/scripts/tsan.sh"
fi
