#!/usr/bin/env bash
# Quick start, command 1: install what is missing, build, run the main job: morphbench on the
# bundled asset (assets/head/head.glb, its animation), every method, on lavapipe unless
# SPARSEMORPH_DEVICE or --device says otherwise. Extra arguments go to morphbench, e.g.
#   bash scripts/bench.sh --preset all --json results.json
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
"${SPARSEMORPH_BUILD_DIR:-$root/build}/benchmarks/morphbench" "$@"
