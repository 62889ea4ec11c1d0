#!/usr/bin/env bash
# Re-renders every golden image listed in goldens.txt with the built morphrender.
#   bash tests/golden/update_goldens.sh [BUILD_DIR]      (or: cmake --build build --target update_goldens)
# Do this only when a change is meant to alter the images (new shading, new asset, a fixed bug),
# look at every changed PNG before committing, and say why in the commit message. A render that
# changed by accident is what the golden tests exist to catch.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$root/build}
morphrender="$build/apps/morphrender/morphrender"
samples="$root/../shared/gltf-samples"
[[ -x "$morphrender" ]] || { echo "update_goldens: build morphrender first ($morphrender)" >&2; exit 1; }
while IFS='|' read -r name asset args; do
  name=$(echo "$name" | xargs)
  asset=$(echo "$asset" | xargs)
  [[ -z "$name" || "$name" == \#* ]] && continue
  if [[ "$asset" == samples:* ]]; then
    [[ -d "$samples" ]] || { echo "update_goldens: $samples is absent, $name kept as it is"; continue; }
    asset="$samples/${asset#samples:}"
  else
    asset="$root/$asset"
  fi
  # shellcheck disable=SC2086  # the arguments are meant to split
  (cd "$root" && "$morphrender" "$asset" --size 256x256 $args --validation --out "$root/tests/golden/$name.png")
done < "$root/tests/golden/goldens.txt"
