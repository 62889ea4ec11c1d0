#!/usr/bin/env bash
# Installs the built library into a scratch prefix, then configures, builds and runs the
# headless evaluator example from its installed source (share/doc/sparsemorph/examples/evaluate),
# which finds the core alone with find_package(sparsemorph COMPONENTS core): the path an engine
# takes, at the compiler's default C++ standard. Its link line and its binary must name none of
# the assets part's dependencies (tinygltf, Draco, meshoptimizer, OpenImageIO).
set -euo pipefail
build_dir=$1
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build_dir" --prefix "$scratch/prefix" > /dev/null
source_dir=$scratch/prefix/share/doc/sparsemorph/examples/evaluate
[[ -f $source_dir/main.cpp ]] || { echo "install_consumer_test: the examples are not installed as source" >&2; exit 1; }
cmake -S "$source_dir" -B "$scratch/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$scratch/prefix"
cmake --build "$scratch/build"
link=$(ninja -C "$scratch/build" -t commands evaluate | tail -n 1)
if grep -Eiq 'draco|meshoptimizer|OpenImageIO|tinygltf|sparsemorph_assets|sparsemorph_tools' <<< "$link"; then
  echo "install_consumer_test: the example links more than the core: $link" >&2
  exit 1
fi
if ldd "$scratch/build/evaluate" | grep -Eiq 'draco|meshoptimizer|OpenImageIO'; then
  echo "install_consumer_test: the example loads an assets dependency:" >&2
  ldd "$scratch/build/evaluate" >&2
  exit 1
fi
"$scratch/build/evaluate" | tee "$scratch/out.txt"
grep -q "match the reference" "$scratch/out.txt"
grep -q "C++ 2020" "$scratch/out.txt"  # C++20 reached the consumer through the targets
