#!/usr/bin/env bash
# Quick start, command 2: install what is missing, build, run the whole test suite.
# The GPU tests run on lavapipe with the Khronos validation layer (synchronization validation
# included) and fail on any error or warning it reports.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SPARSEMORPH_BUILD_DIR:-$root/build}
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
ctest --test-dir "$build" --output-on-failure --timeout 900 -j "$(nproc)"
