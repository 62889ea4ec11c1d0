#!/usr/bin/env bash
# The sanitizer pass (CI runs it after scripts/test.sh): the whole suite built with
# AddressSanitizer + UndefinedBehaviorSanitizer (RelWithDebInfo, $SPARSEMORPH_BUILD_DIR-sanitize or
# build-sanitize/), so that no out-of-bounds access, leak or undefined behaviour goes unnoticed.
# About 17 minutes on two cores.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${SPARSEMORPH_SANITIZE_BUILD_DIR:-${SPARSEMORPH_BUILD_DIR:-$root/build}-sanitize}
bash "$root/scripts/setup.sh"
SPARSEMORPH_BUILD_DIR=$build SPARSEMORPH_PRESET=asan bash "$root/scripts/build.sh"
# The profile and SwiftShader runs repeat suites the plain run covers under the sanitizers already
# (another device's limits, not other host code), and SwiftShader's own allocations are no leaks
# of ours (TwoDrivers runs a tool there too): left to the Release run, which keeps CI within its time.
# python_pip_install builds its own uninstrumented module with pip (as the README's pass already
# did: 280 s of a core here for nothing the sanitizers see).
ctest --test-dir "$build" --output-on-failure --timeout 900 -j "$(nproc)" -LE 'profiles|swiftshader' \
  -E '^TwoDrivers\.|^python_pip_install$'
