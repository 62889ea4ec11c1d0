#!/usr/bin/env bash
# Configures (the `release` preset of CMakePresets.json) and builds into build/, or
# $SPARSEMORPH_BUILD_DIR. SPARSEMORPH_PRESET picks another preset; extra arguments go to the
# CMake configure step.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SPARSEMORPH_BUILD_DIR:-$root/build}
cmake -S "$root" --preset "${SPARSEMORPH_PRESET:-release}" -B "$build" "$@"  # later -D flags win
cmake --build "$build" --parallel "$(nproc)"
