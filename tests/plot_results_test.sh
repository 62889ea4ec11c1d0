#!/usr/bin/env bash
# plot_results.py on a small morphbench sweep: every chart exists and is a PNG; a file that is not
# morphbench output is refused with its name. Arguments: MORPHBENCH PYTHON PLOT_SCRIPT
set -euo pipefail
morphbench=$1 python=$2 script=$3
# The sanitizer pass preloads ASan and the driver for the programs it tests; only morphbench is
# one of those, not mktemp, od or python.
preload=${LD_PRELOAD:-}
unset LD_PRELOAD
bench() { LD_PRELOAD=$preload "$morphbench" "$@"; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
bench --procedural vertices=2000,targets=16,density=0.05 --sweep active=1,4 --frames 3 --warmup 1 \
  --size 32x32 --quiet --json "$dir/active.json" > /dev/null
bench --procedural vertices=2000,targets=8,active=8 --sweep density=0.05,0.2 --frames 3 --warmup 1 \
  --size 32x32 --quiet --json "$dir/density.json" > /dev/null
"$python" "$script" "$dir/active.json" "$dir/density.json" --out "$dir/png" > "$dir/written.txt"
for chart in frame_vs_active cost_vs_active frame_vs_density cost_vs_density cost_by_workload; do
  file="$dir/png/$chart.png"
  grep -qx "$file" "$dir/written.txt" || { echo "not reported: $file"; exit 1; }
  [ "$(head -c 8 "$file" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || { echo "not a PNG: $file"; exit 1; }
done
echo '{"not": "morphbench"}' > "$dir/other.json"
if "$python" "$script" "$dir/other.json" --out "$dir/png" 2> "$dir/error.txt"; then
  echo "accepted a file that is not morphbench output"; exit 1
fi
grep -q "other.json: no 'records'" "$dir/error.txt" || { cat "$dir/error.txt"; exit 1; }
echo "plot_results: all charts written"
