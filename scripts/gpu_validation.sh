#!/usr/bin/env bash
# The GPU suites that matter once under GPU-assisted validation (shader reads and writes of
# storage and texel buffers out of bounds, docs/TESTING.md), on an existing build: the methods
# against the reference, batches, the goldens. About 4 minutes on lavapipe with 2 cores.
# GpuAssistedValidation.ReportsAPlantedOutOfBoundsRead shows the mode active.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SPARSEMORPH_BUILD_DIR:-$root/build}
# One process keeps one core busy: the suite in as many gtest shards as there are cores, at once.
shards=$(nproc)
pids=()
for ((i = 0; i < shards; ++i)); do
  GTEST_TOTAL_SHARDS=$shards GTEST_SHARD_INDEX=$i SPARSEMORPH_GPU_VALIDATION=1 SPARSEMORPH_DEVICE=${SPARSEMORPH_DEVICE:-llvmpipe} \
    "$build/tests/gpu_tests" --gtest_filter='GpuTest.*:Workloads/*:Methods/*:Goldens/*:GpuAssistedValidation.*' --gtest_brief=1 &
  pids+=($!)
done
status=0
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
exit $status
