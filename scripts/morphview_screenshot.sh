#!/usr/bin/env bash
# Regenerates docs/morphview.png, the picture in README.md and docs/morphview.md: the bundled head mid-blink
# and smiling, panels open, in a virtual X display (Debian package xvfb). Run after a build.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
view=${MORPHVIEW:-${SPARSEMORPH_BUILD_DIR:-$root/build}/apps/morphview/morphview}
script=$(mktemp)
trap 'rm -f "$script"' EXIT
cat >"$script" <<'ACTIONS'
set mouthSmileLeft 0.8
set eyeBlinkLeft 0.6
set jawOpen 0.35
set browInnerUp 0.5
frames 40
screenshot docs/morphview.png
ACTIONS
cd "$root"
bash tests/run_in_xvfb.sh "$view" assets/head/head.glb --size 1100x640 --ui-script "$script"
