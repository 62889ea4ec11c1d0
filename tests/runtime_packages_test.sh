#!/usr/bin/env bash
# packages-runtime.txt against the binaries: every shared library that morphrender, morphbench
# and the Python module link directly comes from a package the list names (or from libc6 or
# libgcc-s1, which every Debian system has), and every package listed is installed here.
#   tests/runtime_packages_test.sh SOURCE_DIR BINARY...
set -euo pipefail
root=$1
shift
mapfile -t listed < <(grep -vE '^\s*(#|$)' "$root/packages-runtime.txt")
allowed=" ${listed[*]} libc6 libgcc-s1 "
status=0
for package in "${listed[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
    { echo "runtime_packages: $package is listed but not installed"; status=1; }
done
for binary in "$@"; do
  while read -r library; do
    path=$(ldd "$binary" | awk -v l="$library" '$1 == l {print $3}')
    [[ -n $path ]] || { echo "runtime_packages: $binary: $library not found"; status=1; continue; }
    # dpkg knows a file by the path its package ships it at: with merged /usr, /lib or /usr/lib.
    real=$(readlink -f "$path")
    package=""
    for candidate in "$path" "$real" "${real#/usr}" "/usr$real"; do
      package=$( (dpkg -S "$candidate" 2>/dev/null || true) | head -1 | cut -d: -f1)
      [[ -n $package ]] && break
    done
    if [[ $allowed != *" $package "* ]]; then
      echo "runtime_packages: $binary links $library from $package, which packages-runtime.txt does not list"
      status=1
    fi
  done < <(readelf -d "$binary" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
done
[[ $status == 0 ]] && echo "runtime_packages: ${#listed[@]} packages listed cover what $# binaries link"
exit $status
