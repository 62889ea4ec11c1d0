#!/usr/bin/env bash
# The check to run on a machine with a GPU (docs/devices.md): builds, runs the GPU tests on the
# first non-CPU device (not lavapipe), then the benchmark presets there, and prints one summary
# table. Within 10 minutes with the build: each step's timeout below, ctest's per-test one under
# its own, so that no step is cut by the next one's clock. Writes its logs and JSON to OUTDIR
# (default gpu-check/).
# The goldens are lavapipe's pixels: on a GPU they may differ within rasterization, which the
# summary shows apart from the morph tests.
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SPARSEMORPH_BUILD_DIR:-$root/build}
out=${OUTDIR:-$root/gpu-check}
mkdir -p "$out"
lscpu | grep -m1 'Model name' | tee "$out/cpu.txt"
command -v nvidia-smi > /dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader | tee "$out/gpu.txt"

SPARSEMORPH_BUILD_DIR=$build bash "$root/scripts/build.sh" > "$out/build.log" 2>&1 ||
  { tail -30 "$out/build.log"; echo "gpu_check: the build failed ($out/build.log)"; exit 1; }
bench=$build/benchmarks/morphbench
# The device: the first that is not a CPU, by the tools' own list ("0: NAME (discrete GPU)").
device=$("$bench" --list-devices 2>/dev/null | grep -v '(CPU)' | grep -m1 -E '^ *[0-9]+:' | sed -E 's/^ *([0-9]+):.*/\1/')
if [ -z "$device" ]; then
  echo "gpu_check: no GPU among the Vulkan devices:"; "$bench" --list-devices; exit 1
fi
"$bench" --list-devices | tee "$out/devices.txt"
export SPARSEMORPH_DEVICE=$device SPARSEMORPH_CACHE_DIR=$out/cache
echo "== GPU tests on device $device"
# The Python tests are pinned to llvmpipe in ctest (and the pip install is a packaging test):
# they run below on this device instead. SwiftShader's and the profiles' runs are lavapipe's.
timeout 200 ctest --test-dir "$build" -L gpu -LE 'profiles|swiftshader' -E 'python_tests|python_pip_install' -j4 \
  --timeout 150 > "$out/ctest.log" 2>&1
tests_rc=$?
echo "== Python tests on device $device"
PYTHONPATH=$build/python SPARSEMORPH_MORPHRENDER=$build/apps/morphrender/morphrender SPARSEMORPH_SOURCE_DIR=$root \
  SPARSEMORPH_MORPHBENCH=$bench SPARSEMORPH_GLTF_SAMPLES=$root/../shared/gltf-samples \
  timeout 120 /usr/bin/python3 -m pytest -q -p no:cacheprovider "$root/tests/python" > "$out/python.log" 2>&1
python_rc=$?
tail -1 "$out/python.log"
echo "== benchmark presets on device $device"
timeout 100 "$bench" --preset all --frames 60 --warmup 10 --quiet --json "$out/presets.json" > "$out/presets.txt" 2>&1
bench_rc=$?
# Each target's encoding on this device: dense rows against records only (the dense-above share
# for GPUs is not yet measured on one: docs/format.md).
echo "== dense rows against records on device $device"
timeout 45 "$bench" --preset scan --procedural vertices=29000,targets=57,density=0.1,active=8 --frames 60 --warmup 10 --quiet \
  --methods none,sparse,sparse:dense-above=1,sparse:dense-above=0,sparse-vertex,sparse-vertex:dense-above=1,sparse-vertex:dense-above=0,dense-attribute,dense-attribute:layout=packed \
  --dense-binding active > "$out/encodings.txt" 2>&1
grep -E '^(==|   (sparse|dense))' "$out/encodings.txt"
# The sparse method's records plain against packed (the default for GPUs, reasoned from lavapipe's
# figures, not measured on one: benchmarks/RESULTS.md, "Packed records").
echo "== plain against packed records on device $device"
timeout 30 "$bench" --preset scan --frames 60 --warmup 10 --quiet \
  --methods none,sparse:records=plain,sparse:records=packed,dense-attribute:layout=packed \
  --dense-binding active > "$out/records.txt" 2>&1
grep -E '^(==|   (sparse|dense))' "$out/records.txt"

python3 - "$out" "$tests_rc" "$bench_rc" <<'EOF'
import json, re, sys
out, tests_rc, bench_rc = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
log = open(f"{out}/ctest.log", errors="replace").read()
m = re.search(r"(\d+)% tests passed, (\d+) tests failed out of (\d+)", log)
failed = re.findall(r"\d+ - (\S+) \(Failed\)", log)
print(f"\n{'GPU tests':<28} {m.group(0) if m else 'did not finish (rc %d)' % tests_rc}")
for name in failed[:20]:
    print(f"  failed: {name}{'  (a golden: lavapipe pixels)' if name.startswith('Goldens/') else ''}")
try:
    records = json.load(open(f"{out}/presets.json"))
    records = records.get("records", records.get("results", records)) if isinstance(records, dict) else records
except Exception as e:
    print(f"benchmark presets: no JSON (rc {bench_rc}): {e}")
    sys.exit(0)
dense = {r["workload"]: r["frame_ms_median"] for r in records if r.get("method") == "dense-attribute"}
print(f"\n{'workload':<22} {'method':<16} {'morph ms':>9} {'frame ms':>9} {'dense-attr/it':>13} {'in bound':>8}")
for r in records:
    base = dense.get(r["workload"])
    ratio = f"{base / r['frame_ms_median']:.2f}x" if base and r["frame_ms_median"] > 0 else "-"
    print(f"{r['workload'][:22]:<22} {r['method']:<16} {r['morph_ms_median']:>9.3f} {r['frame_ms_median']:>9.3f} "
          f"{ratio:>13} {str(r['within_bound']):>8}")
print(f"\ndevice: {records[0].get('device', '?')}, driver {records[0].get('driver', '?')}" if records else "")
EOF
exit $(( tests_rc != 0 || python_rc != 0 || bench_rc != 0 ))
