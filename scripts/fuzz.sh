#!/usr/bin/env bash
# The fuzz pass: builds the libFuzzer targets with clang (ASan + UBSan, build-fuzz/), makes their
# seed corpora (scripts/fuzz_seeds.py) and runs each target for SPARSEMORPH_FUZZ_SECONDS (default
# 45) from them. Fails on any crash, leak, sanitizer report or broken invariant; the input that
# did it is left in $out/crashes (keep it under tests/fuzz/regressions/<target>/ once fixed).
# SPARSEMORPH_FUZZ_RUNS=N runs N executions per target instead of a time (docs/TESTING.md).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SPARSEMORPH_FUZZ_BUILD_DIR:-$root/build-fuzz}
out=${SPARSEMORPH_FUZZ_OUT:-$build/runs}
seconds=${SPARSEMORPH_FUZZ_SECONDS:-45}
runs=${SPARSEMORPH_FUZZ_RUNS:-}
targets=${SPARSEMORPH_FUZZ_TARGETS:-gltf glb obj sparse animation}

mkdir -p "$build"
cmake -S "$root" --preset fuzz -B "$build" > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j "$(nproc)"
rm -rf "$out/seeds"
mkdir -p "$out/crashes"
python3 "$root/scripts/fuzz_seeds.py" "$out/seeds"
# Validation-layer-free: the fuzz targets never touch Vulkan. Leaks are errors here too.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
for t in $targets; do
  corpus="$out/corpus/$t"
  mkdir -p "$corpus"
  limit=(-max_total_time="$seconds")
  what="$seconds s"
  if [[ -n "$runs" ]]; then limit=(-runs="$runs"); what="$runs runs"; fi
  echo "== fuzz $t ($what)"
  if ! "$build/tests/fuzz/fuzz_$t" "${limit[@]}" -max_len=262144 -timeout=20 -rss_limit_mb=4096 \
       -artifact_prefix="$out/crashes/$t-" -print_final_stats=1 "$corpus" "$out/seeds/$t" \
       > "$out/$t.log" 2>&1; then
    echo "fuzz $t FAILED:"; tail -60 "$out/$t.log"; status=1
  fi
  grep -E "^stat::(number_of_executed_units|peak_rss_mb)|cov: " "$out/$t.log" | tail -3 || true
done
exit $status
