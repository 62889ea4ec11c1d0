#!/usr/bin/env bash
# Installs the built library into a scratch prefix, then configures, builds and runs the
# headless evaluator example from its installed source (share/doc/sparsemorph/examples/evaluate),
# which finds the core alone with find_package(sparsemorph COMPONENTS core): the path an engine
# takes, at the compiler's default C++ standard. Its link line and its binary must name none of
# the assets part's dependencies (tinygltf, Draco, meshoptimizer, OpenImageIO).
set -euo pipefail
build_dir=$1
source_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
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

# The embedding example: its own instance and device, the core and the assets part, the bundled
# head posed by name into an sRGB target, written as a PNG; the validation layer must stay silent.
embed_dir=$scratch/prefix/share/doc/sparsemorph/examples/embed
cmake -S "$embed_dir" -B "$scratch/embed" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$scratch/prefix"
cmake --build "$scratch/embed"
VK_LOADER_LAYERS_ENABLE='*validation' "$scratch/embed/embed" "$source_root/assets/head/head.glb" "$scratch/open.png" jawOpen=1 \
  2>&1 | tee "$scratch/embed.txt"
[[ ${PIPESTATUS[0]} -eq 0 ]] || { echo "install_consumer_test: the embedding example failed" >&2; exit 1; }
if grep -Eq "VUID|Validation (Error|Warning)" "$scratch/embed.txt"; then
  echo "install_consumer_test: the validation layer reported on the embedding example" >&2
  exit 1
fi
"$scratch/embed/embed" "$source_root/assets/head/head.glb" "$scratch/closed.png" > /dev/null
python3 - "$scratch/open.png" "$scratch/closed.png" "$source_root/assets/head/head.glb" <<'PY'
# The image is the head, lit and textured (not a grey or empty frame), and jawOpen=1 changed it.
import sys, zlib, struct
def pixels(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    chunks, i = {}, 8
    idat = b""
    while i < len(data):
        n, kind = struct.unpack(">I4s", data[i:i + 8])
        body = data[i + 8:i + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
        if kind == b"IDAT":
            idat += body
        i += 12 + n
    raw = zlib.decompress(idat)
    bpp = {2: 3, 6: 4}[colour] * depth // 8
    rows, prev, stride = [], bytearray(w * bpp), w * bpp
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b, c = prev[x], prev[x - bpp] if x >= bpp else 0
            p = a + b - c
            pred = [0, a, b, (a + b) // 2, a if abs(p - a) <= abs(p - b) and abs(p - a) <= abs(p - c) else b if abs(p - b) <= abs(p - c) else c][f]
            line[x] = (line[x] + pred) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows
w, h, bpp, open_rows = pixels(sys.argv[1])
_, _, _, closed_rows = pixels(sys.argv[2])
assert (w, h) == (512, 512), (w, h)
centre = open_rows[h // 2][(w // 2) * bpp:(w // 2) * bpp + 3]
corner = open_rows[0][:3]
assert centre != corner, "the head is not drawn at the centre"
reds = [row[x * bpp] - row[x * bpp + 2] for row in open_rows[::8] for x in range(0, w, 8)]
assert max(reds) > 20, "no warm skin tone: the material or texture is missing"
changed = sum(a != b for a, b in zip(b"".join(open_rows), b"".join(closed_rows)))
assert changed > 1000, f"jawOpen=1 changed {changed} bytes"
print(f"embed: {w}x{h}, jawOpen=1 changed {changed} bytes")
PY

# The Python module, installed beside the library into Debian's python3 layout.
if [[ -d $scratch/prefix/lib/python3.11/dist-packages/sparsemorph || -n $(ls -d "$scratch"/prefix/lib/python3*/dist-packages/sparsemorph 2>/dev/null) ]]; then
  site=$(ls -d "$scratch"/prefix/lib/python3*/dist-packages | head -n 1)
  PYTHONPATH=$site /usr/bin/python3 -c "
import sparsemorph
head = sparsemorph.load('$source_root/assets/head/head.glb')
image = sparsemorph.Renderer(sparsemorph.Device(), 32, 32).render(head, {'jawOpen': 1.0}).image
assert image.shape == (32, 32, 4), image.shape
print('installed python module:', sparsemorph.__file__)
" || { echo "install_consumer_test: the installed Python module does not work" >&2; exit 1; }
fi
