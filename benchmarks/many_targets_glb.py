#!/usr/bin/env python3
"""Writes a GLB with one grid primitive and many morph targets, each a sparse accessor without a
bufferView (how exporters write targets: zeros but for the vertices listed), with POSITION and
NORMAL deltas. For measuring what loading such a file costs:

    python3 benchmarks/many_targets_glb.py /tmp/many.glb --targets 1000 --side 160 --moved 400
    /usr/bin/time -v build/apps/morphrender/morphrender /tmp/many.glb --info   # "Maximum resident set size"
"""
import argparse
import json
import random
import struct


def build(targets: int, side: int, moved: int, seed: int) -> bytes:
    rng = random.Random(seed)
    vertices = side * side
    positions = [(x / (side - 1), y / (side - 1), 0.0) for y in range(side) for x in range(side)]
    normals = [(0.0, 0.0, 1.0)] * vertices
    indices = []
    for y in range(side - 1):
        for x in range(side - 1):
            a = y * side + x
            indices += [a, a + 1, a + side, a + 1, a + side + 1, a + side]
    blob = bytearray()
    views, accessors = [], []

    def view(data: bytes) -> int:
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
        blob.extend(data)
        return len(views) - 1

    def vec3s(values) -> bytes:
        return b"".join(struct.pack("<3f", *v) for v in values)

    lo = [min(p[c] for p in positions) for c in range(3)]
    hi = [max(p[c] for p in positions) for c in range(3)]
    accessors.append({"bufferView": view(vec3s(positions)), "componentType": 5126, "count": vertices,
                      "type": "VEC3", "min": lo, "max": hi})
    accessors.append({"bufferView": view(vec3s(normals)), "componentType": 5126, "count": vertices, "type": "VEC3"})
    accessors.append({"bufferView": view(struct.pack(f"<{len(indices)}I", *indices)), "componentType": 5125,
                      "count": len(indices), "type": "SCALAR"})
    target_list = []
    for _ in range(targets):
        start = rng.randrange(0, vertices - moved)
        chosen = list(range(start, start + moved))
        entry = {}
        for attribute, scale in (("POSITION", 0.05), ("NORMAL", 0.2)):
            values = [(rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-scale, scale))
                      for _ in chosen]
            sparse = {"count": moved,
                      "indices": {"bufferView": view(struct.pack(f"<{moved}I", *chosen)), "componentType": 5125},
                      "values": {"bufferView": view(vec3s(values))}}
            accessor = {"componentType": 5126, "count": vertices, "type": "VEC3", "sparse": sparse}
            if attribute == "POSITION":
                accessor["min"] = [min(v[c] for v in values) for c in range(3)]
                accessor["max"] = [max(v[c] for v in values) for c in range(3)]
            accessors.append(accessor)
            entry[attribute] = len(accessors) - 1
        target_list.append(entry)
    document = {
        "asset": {"version": "2.0", "generator": "sparsemorph benchmarks/many_targets_glb.py"},
        "buffers": [{"byteLength": len(blob)}],
        "bufferViews": views,
        "accessors": accessors,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2,
                                    "targets": target_list}],
                    "weights": [0.0] * targets,
                    "extras": {"targetNames": [f"t{i}" for i in range(targets)]}}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }
    text = json.dumps(document, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    while len(blob) % 4:
        blob.append(0)
    out = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + 8 + len(blob))
    out += struct.pack("<I4s", len(text), b"JSON") + text
    out += struct.pack("<I4s", len(blob), b"BIN\0") + bytes(blob)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--targets", type=int, default=1000)
    parser.add_argument("--side", type=int, default=160, help="grid side: side^2 vertices")
    parser.add_argument("--moved", type=int, default=400, help="vertices each target moves")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    with open(args.out, "wb") as f:
        f.write(build(args.targets, args.side, args.moved, args.seed))


if __name__ == "__main__":
    main()
