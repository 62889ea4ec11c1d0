#!/usr/bin/env python3
"""Seed corpora for the fuzz targets (tests/fuzz/), one folder per target under OUT.

gltf / glb: the small files of ../shared/gltf-samples (where present) made self-contained
(buffers and images as data URIs; the same as GLB), and hand-made files in the shape the tests
build (sparse targets, CUBICSPLINE weights, a skin, node channels, animation pointers, VRM).
obj: a corner of the bundled head's OBJ target set (its first vertices, the faces on them and
two targets), and a small generated set. sparse / animation: structured byte strings for the
readers in fuzz_entries.cpp, from a fixed random seed so the corpora repeat.
"""
import base64, json, os, random, struct, sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT.parent / "shared" / "gltf-samples"
LIMIT = 64 * 1024  # larger samples make slow seeds


def data_uri(raw):
    return "data:application/octet-stream;base64," + base64.b64encode(raw).decode()


def self_contained(path):
    """The .gltf's JSON with every external buffer and image as a data URI, and the bytes."""
    doc = json.loads(path.read_text())
    for kind in ("buffers", "images"):
        for item in doc.get(kind, []):
            uri = item.get("uri")
            if uri and not uri.startswith("data:"):
                item["uri"] = data_uri((path.parent / uri).read_bytes())
    return doc


def glb(doc):
    """A GLB with buffer 0 as its BIN chunk."""
    doc = json.loads(json.dumps(doc))
    binary = b""
    if doc.get("buffers"):
        first = doc["buffers"][0]
        if first.get("uri", "").startswith("data:"):
            binary = base64.b64decode(first["uri"].split(",", 1)[1])
            del first["uri"]
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
    if binary:
        chunks += struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks


def floats(*values):
    return struct.pack("<%df" % len(values), *values)


def handmade():
    """A triangle with a sparse target, a CUBICSPLINE weight channel, a two-joint skin, a node
    channel, an animation pointer and VRM 1.0 expressions, all in one small file."""
    buf = bytearray()
    def view(raw):
        offset = len(buf)
        buf.extend(raw)
        buf.extend(b"\0" * (-len(buf) % 4))
        return {"buffer": 0, "byteOffset": offset, "byteLength": len(raw)}
    views = [view(floats(0, 0, 0, 1, 0, 0, 0, 1, 0)),          # 0 positions
             view(floats(0, 0, 1) * 3),                         # 1 normals
             view(struct.pack("<I", 2)), view(floats(0, 0, 0.5)),  # 2, 3 sparse target
             view(floats(0, 1)),                                # 4 times
             view(floats(0, 0, 0, 0, 1, 0)),                    # 5 cubic weights
             view(struct.pack("<8B", 0, 1, 0, 0, 1, 0, 0, 0) + struct.pack("<4B", 0, 1, 0, 0)),  # 6 joints
             view(floats(0.5, 0.5, 0, 0, 1, 0, 0, 0, 0.25, 0.75, 0, 0)),  # 7 weights
             view(floats(*([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1] * 2))),  # 8 inverse binds
             view(floats(0, 0, 0, 1, 0, 0.7071, 0, 0.7071))]    # 9 rotations
    acc = lambda v, c, t, ct=5126, **kw: dict(bufferView=v, count=c, type=t, componentType=ct, **kw)
    accessors = [acc(0, 3, "VEC3", min=[0, 0, 0], max=[1, 1, 0]), acc(1, 3, "VEC3"),
                 dict(count=3, type="VEC3", componentType=5126,
                      sparse=dict(count=1, indices=dict(bufferView=2, componentType=5125), values=dict(bufferView=3))),
                 acc(4, 2, "SCALAR", min=[0], max=[1]), acc(5, 6, "SCALAR"),
                 acc(6, 3, "VEC4", 5121), acc(7, 3, "VEC4"), acc(8, 2, "MAT4"), acc(9, 2, "VEC4")]
    doc = {
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_animation_pointer", "VRMC_vrm"],
        "buffers": [{"byteLength": len(buf), "uri": data_uri(bytes(buf))}],
        "bufferViews": views, "accessors": accessors,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "JOINTS_0": 5, "WEIGHTS_0": 6},
                                    "targets": [{"POSITION": 2}]}],
                    "weights": [0.0], "extras": {"targetNames": ["lift"]}}],
        "nodes": [{"mesh": 0, "skin": 0}, {"children": [2]}, {"translation": [0, 1, 0]}],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": 7}],
        "scenes": [{"nodes": [0, 1]}], "scene": 0,
        "animations": [{"name": "all", "samplers": [
            {"input": 3, "output": 4, "interpolation": "CUBICSPLINE"},
            {"input": 3, "output": 8, "interpolation": "LINEAR"},
            {"input": 3, "output": 4, "interpolation": "STEP"}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}},
                         {"sampler": 1, "target": {"node": 2, "path": "rotation"}},
                         {"sampler": 2, "target": {"path": "pointer", "extensions": {
                             "KHR_animation_pointer": {"pointer": "/meshes/0/weights"}}}}]}],
        "extensions": {"VRMC_vrm": {"specVersion": "1.0", "expressions": {"preset": {"happy": {
            "morphTargetBinds": [{"node": 0, "index": 0, "weight": 0.5}]}}}}},
    }
    return doc


def obj_seeds():
    seeds = []
    head = ROOT / "assets" / "head" / "head.obj"
    targets = sorted((ROOT / "assets" / "head" / "targets").glob("*.obj"))[:2]
    if head.exists() and targets:
        def corner(path, keep=200):
            out, v = [], 0
            for line in path.read_text().splitlines():
                if line.startswith("v "):
                    v += 1
                    if v <= keep:
                        out.append(line)
                elif line.startswith("f ") and all(int(p.split("/")[0]) <= keep for p in line.split()[1:]):
                    out.append(line)
            return "\n".join(out)
        seeds.append("\n#target\n".join([corner(head)] + [corner(t) for t in targets]))
    grid = ["v %d %d 0" % (x, y) for y in range(4) for x in range(4)]
    faces = ["f %d %d %d %d" % (y * 4 + x + 1, y * 4 + x + 2, y * 4 + x + 6, y * 4 + x + 5) for y in range(3) for x in range(3)]
    moved = ["v %d %d %g" % (x, y, 0.5 if x == 1 else 0) for y in range(4) for x in range(4)]
    seeds.append("\n".join(grid + ["vt 0 0", "vn 0 0 1"] + faces) + "\n#target\n" + "\n".join(moved + faces))
    return [s.encode() for s in seeds]


def sparse_seeds(rng):
    seeds = []
    for n in range(24):
        vertices, targets, flags = rng.randrange(1, 300), rng.randrange(0, 6), rng.randrange(256) & ~16
        raw = struct.pack("<HBB", vertices, targets, flags)
        for _ in range(vertices):
            raw += floats(*[rng.uniform(-1, 1) for _ in range(3)], 0, 0, 1)
        if flags & 8:
            raw += struct.pack("<H", 3 * vertices) + struct.pack("<%dI" % (3 * vertices), *[rng.randrange(vertices) for _ in range(3 * vertices)])
        for _ in range(targets):
            moved = sorted(rng.sample(range(vertices), rng.randrange(0, min(vertices, 40) + 1)))
            raw += struct.pack("<H", len(moved))
            for v in moved:
                raw += struct.pack("<H", v) + floats(*[rng.uniform(-0.1, 0.1) for _ in range(6 + 3 * bool(flags & 2))])
        raw += floats(*[rng.uniform(-1, 2) for _ in range(targets)])
        seeds.append(raw)
    return seeds


def animation_seeds(rng):
    seeds = []
    for n in range(24):
        kind, interp, keys = rng.randrange(256) | 8 | 64, rng.randrange(3), rng.randrange(1, 12)
        t = sorted(rng.uniform(0, 5) for _ in range(keys))
        raw = struct.pack("<BBB", kind, interp, keys) + floats(*t)
        raw += floats(*[rng.uniform(-1, 1) for _ in range(keys * 3 * 16)])
        seeds.append(raw)
    return seeds


def main():
    out = Path(sys.argv[1])
    folders = {name: out / name for name in ("gltf", "glb", "obj", "sparse", "animation")}
    for f in folders.values():
        f.mkdir(parents=True, exist_ok=True)
    docs = [("handmade", handmade())]
    if SAMPLES.is_dir():
        for path in sorted(SAMPLES.rglob("*.gltf")):
            if sum(p.stat().st_size for p in path.parent.iterdir() if p.is_file()) <= LIMIT:
                docs.append((path.relative_to(SAMPLES).parts[0] + "-" + path.stem, self_contained(path)))
        for path in sorted(list(SAMPLES.rglob("*.glb")) + list(SAMPLES.rglob("*.vrm"))):
            if path.stat().st_size <= LIMIT:
                (folders["glb"] / (path.relative_to(SAMPLES).parts[0] + "-" + path.name)).write_bytes(path.read_bytes())
    else:
        print("fuzz_seeds: %s is absent: hand-made seeds only" % SAMPLES)
    for name, doc in docs:
        (folders["gltf"] / (name + ".gltf")).write_text(json.dumps(doc))
        (folders["glb"] / (name + ".from-gltf.glb")).write_bytes(glb(doc))
    for i, s in enumerate(obj_seeds()):
        (folders["obj"] / ("set%d.txt" % i)).write_bytes(s)
    rng = random.Random(20261215)
    for i, s in enumerate(sparse_seeds(rng)):
        (folders["sparse"] / ("mesh%02d.bin" % i)).write_bytes(s)
    for i, s in enumerate(animation_seeds(rng)):
        (folders["animation"] / ("track%02d.bin" % i)).write_bytes(s)
    for name, f in folders.items():
        print("fuzz_seeds: %-9s %3d seeds" % (name, len(list(f.iterdir()))))


if __name__ == "__main__":
    main()
