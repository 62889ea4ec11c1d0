#!/usr/bin/env bash
# Quick start, command 1: install what is missing, build, run the main job.
# Until morphbench lands (issue 5) the main job is morphdemo: it morphs a procedural face-sized
# mesh on the GPU (lavapipe by default), checks it against the CPU reference and prints the result.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
"${SPARSEMORPH_BUILD_DIR:-$root/build}/apps/morphdemo/morphdemo" "$@"
