#!/usr/bin/env bash
# The package as a Python user installs it: a venv over Debian's Python (its numpy and Dask seen
# through --system-site-packages), `pip install --no-build-isolation --no-index ./python` (offline:
# Debian's pip and setuptools drive the repository's CMake), then the installed package, away from
# the build tree, renders the bundled head as the build tree's module does.
#   tests/python_install_test.sh SOURCE_DIR BUILD_PYTHON_DIR
set -euo pipefail
root=$(cd "$1" && pwd)
built=$2
python=${PYTHON:-/usr/bin/python3}
scratch=$(mktemp -d)
# pip builds a local directory in place: what it leaves in python/ (ignored by git) goes with the
# scratch directory where this run made it.
leftovers=()
for d in "$root/python/build" "$root/python/sparsemorph.egg-info"; do [ -e "$d" ] || leftovers+=("$d"); done
trap 'rm -rf "$scratch" "${leftovers[@]}"' EXIT

"$python" -m venv --system-site-packages "$scratch/v"
SPARSEMORPH_PIP_BUILD_DIR="$scratch/cmake" "$scratch/v/bin/pip" install --no-build-isolation --no-index \
  --quiet --disable-pip-version-check "$root/python"
cd "$scratch"
env -u PYTHONPATH "$scratch/v/bin/python" - "$root" "$scratch/v" "$built" <<'PY'
import pathlib
import subprocess
import sys

import numpy as np

import sparsemorph

root, venv, built = map(pathlib.Path, sys.argv[1:])
installed = pathlib.Path(sparsemorph.__file__).resolve()
assert installed.is_relative_to(venv.resolve()), f"imported {installed}, not the venv's package"
for typed in ("_sparsemorph.pyi", "py.typed"):
    assert (installed.parent / typed).is_file(), f"{typed} was not installed"
meta = subprocess.run([sys.executable, "-m", "pip", "show", "sparsemorph"], capture_output=True, text=True, check=True)
assert f"Version: {sparsemorph.__version__}" in meta.stdout, meta.stdout
with sparsemorph.Device() as device, sparsemorph.Renderer(device, 48, 40) as renderer:
    head = sparsemorph.load(root / "assets/head/head.glb")
    image = renderer.render(head, {"jawOpen": 1.0}).image
    assert image.shape == (40, 48, 4) and image.dtype == np.uint8
# The build tree's module (another process: one module of the name per interpreter) gives the same bytes.
code = ("import sys, numpy as np, sparsemorph as s\n"
        "with s.Device() as d, s.Renderer(d, 48, 40) as r:\n"
        "    sys.stdout.buffer.write(r.render(s.load(sys.argv[1]), {'jawOpen': 1.0}).image.tobytes())\n")
other = subprocess.run(["/usr/bin/python3", "-c", code, str(root / "assets/head/head.glb")], capture_output=True,
                       env={"PYTHONPATH": str(built), "PATH": "/usr/bin:/bin"}, check=True)
assert other.stdout == image.tobytes(), "the installed module and the build tree's draw different bytes"
print(f"installed sparsemorph {sparsemorph.__version__} in {venv}: renders as the build tree's module")
PY
