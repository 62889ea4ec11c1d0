#!/usr/bin/env bash
# The runs behind benchmarks/RESULTS.md: the bundled asset (animated, and idle), the presets, the
# sweeps over active targets and density, and dense-attribute binding only active targets. Writes one JSON
# per run, the CPU model (cpu.txt) and the charts into OUTDIR (default benchmarks/results). About 25 minutes on lavapipe
# with 2 cores. Extra arguments (e.g. --device 0) go to every morphbench run.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bench=${MORPHBENCH:-${SPARSEMORPH_BUILD_DIR:-$root/build}/benchmarks/morphbench}
out=${OUTDIR:-$root/benchmarks/results}
mkdir -p "$out"
run() {  # NAME ARGS...
  local name=$1
  shift
  echo "== morphbench $* --json $out/$name.json" | tee "$out/$name.txt"
  "$bench" "$@" "${extra[@]}" --quiet --json "$out/$name.json" | tee -a "$out/$name.txt"
}
extra=("$@")
lscpu | grep -m1 'Model name' | tee "$out/cpu.txt"
# The cost model behind auto is measured afresh: a cached one may predate the methods measured here.
export SPARSEMORPH_CACHE_DIR=$(mktemp -d)
trap 'rm -rf "$SPARSEMORPH_CACHE_DIR"' EXIT
all=none,sparse,sparse-vertex,dense-compute,dense-attribute,cpu
run head --frames 300 --methods "$all"
run head_packed --dense-layout packed --frames 300 --methods none,sparse,sparse-vertex,dense-attribute,cpu
run head_idle --asset "$root/assets/head/head.glb" --active 0 --frames 300
run rigs --preset arkit --preset scan --dense-binding active --frames 300 --methods "$all"
run faces --preset face-14 --preset face-50 --frames 300 --methods "$all"
run face14_packed --preset face-14 --dense-layout packed --frames 300 --methods none,sparse,sparse-vertex,dense-attribute
run face14_active_binding --preset face-14 --dense-binding active --frames 300
run crowd_large --preset crowd --preset large --frames 40 --warmup 5
run million_200 --procedural vertices=1000000,targets=200,density=0.05,active=8 --methods none,sparse,sparse-vertex,cpu \
  --frames 20 --warmup 3
run character --preset character --frames 300 --methods "$all"
run character_unskinned --procedural vertices=25000,targets=52,density=0.04,active=8 --frames 300
run head_instances_64 --instances 64 --methods none,sparse,sparse-vertex,dense-attribute,cpu --frames 30 --warmup 5
run head_instances_64_unbatched --instances 64 --methods none,sparse --unbatched --frames 30 --warmup 5
run sweep_active --procedural vertices=25000,targets=64,density=0.08 --sweep active=0,1,2,4,8,16,32,64 \
  --frames 300
run sweep_density --procedural vertices=25000,targets=8,active=8 --sweep density=0.02,0.05,0.1,0.15,0.2,0.3,0.5 \
  --methods none,sparse,sparse-vertex,dense-compute,dense-attribute --frames 300
# A third-party rig, where one is at hand (not in the repository): RIG=path/to/face.glb.
if [ -n "${RIG:-}" ]; then run rig --asset "$RIG" --active 8 --dense-binding active --frames 300 --methods "$all"; fi
/usr/bin/python3 "$root/benchmarks/plot_results.py" "$out"/sweep_active.json "$out"/sweep_density.json "$out"/faces.json \
  --out "$out"
# The tables of RESULTS.md come from these files (its prose quotes figures by hand).
if [ "$out" = "$root/benchmarks/results" ]; then /usr/bin/python3 "$root/benchmarks/update_results.py"; fi
