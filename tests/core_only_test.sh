#!/usr/bin/env bash
# The core as a consumer gets it (docs/embedding.md, "CMake"): configured with the `core` preset and
# every optional package made unfindable (CMAKE_DISABLE_FIND_PACKAGE_<Name>), so that a configure
# that still looked one up fails; sparsemorph::core and sparsemorph::scene built and installed;
# examples/evaluate (core) and examples/pose (a scene built in code, posed offscreen) built against
# that install and run; then examples/pose again as a parent project that adds sparsemorph with
# add_subdirectory, whose own build type must stand. No installed binary may carry a source path.
set -euo pipefail
source_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
unfindable=()
for package in TinyGLTF draco meshoptimizer OpenImageIO glfw3 GTest benchmark nlohmann_json Python3 pybind11 PkgConfig; do
  unfindable+=("-DCMAKE_DISABLE_FIND_PACKAGE_$package=ON")
done
cmake -S "$source_root" --preset core -B "$scratch/core" --no-warn-unused-cli "${unfindable[@]}" > "$scratch/configure.log" ||
  { cat "$scratch/configure.log"; echo "core_only_test: the core-only configure failed" >&2; exit 1; }
cmake --build "$scratch/core" --target sparsemorph_core sparsemorph_scene
cmake --install "$scratch/core" --prefix "$scratch/prefix" > /dev/null
for header in assets.h tools.h sparsemorph.h assets tools; do
  [[ ! -e $scratch/prefix/include/sparsemorph/$header ]] ||
    { echo "core_only_test: a core-only install has $header, whose part was not built" >&2; exit 1; }
done
if grep -rl --binary-files=text "$source_root" "$scratch/prefix/lib"; then
  echo "core_only_test: an installed library carries the source path $source_root" >&2
  exit 1
fi
for example in evaluate pose; do
  cmake -S "$source_root/examples/$example" -B "$scratch/$example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_PREFIX_PATH="$scratch/prefix" --no-warn-unused-cli "${unfindable[@]}" > "$scratch/$example.log" ||
    { cat "$scratch/$example.log"; exit 1; }
  cmake --build "$scratch/$example" > /dev/null
  "$scratch/$example/$example"
done

# A parent project: sparsemorph as a subdirectory, only its core and scene parts built.
mkdir -p "$scratch/parent"
cat > "$scratch/parent/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(parent LANGUAGES CXX)
add_subdirectory("$source_root" sparsemorph)
add_subdirectory("$source_root/examples/pose" pose)
CMAKE
cmake -S "$scratch/parent" -B "$scratch/parent-build" -G Ninja -DCMAKE_BUILD_TYPE=Debug --no-warn-unused-cli "${unfindable[@]}" \
      > "$scratch/parent.log" || { cat "$scratch/parent.log"; exit 1; }
grep -q "^CMAKE_BUILD_TYPE:STRING=Debug$" "$scratch/parent-build/CMakeCache.txt" ||
  { echo "core_only_test: the subproject changed the parent's build type" >&2; exit 1; }
for option in ASSETS TOOLS APPS BENCHMARKS PYTHON TESTS INSTALL; do
  grep -q "^SPARSEMORPH_BUILD_$option:BOOL=OFF$\|^SPARSEMORPH_$option:BOOL=OFF$" "$scratch/parent-build/CMakeCache.txt" ||
    { echo "core_only_test: SPARSEMORPH_..._$option is not OFF in a subproject" >&2; exit 1; }
done
cmake --build "$scratch/parent-build" --target pose > /dev/null
"$scratch/parent-build/pose/pose"
echo "core_only_test: core and scene alone, installed and as a subproject"
