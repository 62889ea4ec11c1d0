#!/usr/bin/env bash
# Installs the built library into a scratch prefix, then configures, builds and runs a consumer
# that finds its core alone with find_package(sparsemorph COMPONENTS core): the path an engine
# takes. The consumer's link line and its binary must name none of the assets part's
# dependencies (tinygltf, Draco, meshoptimizer, OpenImageIO).
set -euo pipefail
build_dir=$1
source_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/install_consumer
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build_dir" --prefix "$scratch/prefix" > /dev/null
cmake -S "$source_dir" -B "$scratch/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$scratch/prefix"
cmake --build "$scratch/build"
link=$(ninja -C "$scratch/build" -t commands consumer | tail -n 1)
if grep -Eiq 'draco|meshoptimizer|OpenImageIO|tinygltf|sparsemorph_assets|sparsemorph_tools' <<< "$link"; then
  echo "install_consumer_test: the core consumer links more than the core: $link" >&2
  exit 1
fi
if ldd "$scratch/build/consumer" | grep -Eiq 'draco|meshoptimizer|OpenImageIO'; then
  echo "install_consumer_test: the core consumer loads an assets dependency:" >&2
  ldd "$scratch/build/consumer" >&2
  exit 1
fi
"$scratch/build/consumer" | tee "$scratch/out.txt"
grep -q "C++ 2020" "$scratch/out.txt"  # C++20 reached the consumer through the targets
