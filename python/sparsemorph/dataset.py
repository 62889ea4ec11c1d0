"""Renders one PNG per pose row of a CSV, fanned out on Dask, resumable:

    python3 -m sparsemorph.dataset ASSET --poses POSES.csv --out DIR [--size WxH] [--method M]
        [--convention arkit|mediapipe|audio2face] [--camera YAW,PITCH[,DISTANCE[,FOV]]]
        [--frame rest|pose] [--look-at NAME|X,Y,Z] [--depth] [--mask] [--force]
        [--scheduler ADDRESS [--connect-timeout S] | --workers N] [--batch N] [--quiet]

POSES.csv: a header of target names (any spelling weights_from() matches), or Audio2Face's
`timeCode` and `blendShapes.<Name>` columns; a row a pose. The header is checked against the
asset before any work: every unknown name at once, with what it may have meant; MediaPipe's
`_neutral` is ignored with --convention mediapipe. Optional columns `camera.yaw`, `camera.pitch`,
`camera.distance`, `camera.fov` set a row's camera (over --camera) and `time` its animation time
(a skinned character's walk).

The camera frames the asset at rest (with a time column, its whole animation) and holds still:
only the mesh moves, so an image's scale says nothing about its weights. --frame pose frames
each pose on its own bounds; --look-at frames one node or mesh, or aims at a point.

DIR gets 000000.png, 000001.png, ..., dataset.json (the asset's target_names, what the run was
asked) and manifest.jsonl, a line per row, sorted: {"row", "file", "sha256", "weights" (as the
CSV gave them, every column, by target name), "made_by"} or {"row", "error", ...}; with --depth
or --mask also <row>.depth.npy / <row>.mask.png and their "depth_file", "depth_sha256" /
"mask_file", "mask_sha256", and with --depth or --camera the row's "view" and "projection"
matrices (Renderer.camera_matrices). load_manifest(DIR) reads it back.

A rerun renders a row again when anything that made it changed: "made_by" holds a hash of the
asset's files, of the settings (size, method, camera, framing, depth and mask, the library
version) and of the row's pose; a row that failed, or whose files are missing or changed, is
rendered again too. It says how many it redoes and why; --force renders every row.

Without --scheduler a local cluster of N worker processes is started; with one, that cluster is
used as it is, whatever its workers' thread counts: each thread of a worker keeps its own Device
and Renderer. A row that fails is written with its error and the run goes on; the rows of a
worker that dies are rendered again elsewhere (Dask reruns its tasks). Ctrl-C or SIGTERM stops
cleanly with a resumable manifest (exit 130 / 143). Exit 0 when every row rendered, 1 when one
failed or the scheduler did not answer, 2 for bad usage or input.
"""
import argparse
import collections
import difflib
import hashlib
import json
import os
import pathlib
import signal
import sys
import threading
import time

import numpy as np

from .conventions import CONVENTIONS, _key, match_name, read_number_csv
from .png import write_png

MANIFEST = "manifest.jsonl"
DATASET = "dataset.json"
CAMERA_COLUMNS = ("camera.yaw", "camera.pitch", "camera.distance", "camera.fov")
TIME_COLUMN = "time"
FRAMES = ("rest", "pose")


def read_poses(path, convention="arkit"):
    """The rows of a poses CSV as dicts of column -> value, in file order. Audio2Face's
    `blendShapes.` prefix is dropped and its `timeCode` left out; with convention "mediapipe" its
    `_neutral` is left out. Read by read_number_csv: a missing file raises FileNotFoundError; an
    empty or duplicated column name, a short row or a value that is not a number ValueError naming
    the file and line."""
    if convention not in CONVENTIONS:
        raise ValueError(f"unknown convention '{convention}' ({', '.join(CONVENTIONS)})")
    header, rows = read_number_csv(path)
    names = [h[len("blendShapes."):] if h.startswith("blendShapes.") else h for h in header]
    seen = {}
    for c, n in enumerate(names):  # "blendShapes.JawOpen" and "JawOpen" are one column
        if n in seen:
            raise ValueError(f"{path}:1: columns {seen[n] + 1} and {c + 1} are both '{n}'")
        seen[n] = c
    dropped = {"timeCode"} | ({"_neutral"} if convention == "mediapipe" else set())
    columns = [(c, n) for c, n in enumerate(names) if n not in dropped]
    return [{n: values[c] for c, n in columns} for _, values in rows]


def check_names(names, asset, where, convention="arkit"):
    """Column name -> target name for each weight column of `names` (camera and time columns are
    not weights). Every name the asset does not have raises one ValueError listing them all, each
    with the target it may have meant."""
    targets = list(asset.target_names)
    mapping, unknown = {}, []
    for n in names:
        if n in CAMERA_COLUMNS or n == TIME_COLUMN:
            continue
        t = match_name(n, targets)
        if t is None:
            unknown.append(n)
        elif t in mapping.values():
            first = next(k for k, v in mapping.items() if v == t)
            raise ValueError(f"{where}: columns '{first}' and '{n}' both name target '{t}'")
        else:
            mapping[n] = t
    if unknown:
        keys = {_key(t): t for t in targets}

        def hint(n):
            if n == "_neutral" and convention != "mediapipe":
                return " (MediaPipe's: give --convention mediapipe)"
            close = difflib.get_close_matches(_key(n), list(keys), n=1, cutoff=0.6)
            return f" (did you mean '{keys[close[0]]}'?)" if close else ""

        shown = ", ".join(targets[:8]) + (f" and {len(targets) - 8} more" if len(targets) > 8 else "")
        raise ValueError(f"{where}: {len(unknown)} column(s) name no target of {asset.path}: " +
                         ", ".join(f"'{n}'{hint(n)}" for n in unknown) + f" (its targets: {shown or 'none'})")
    return mapping


# Per worker thread: one Device, and a Renderer and Asset per (asset, size, method). A Device's
# queue takes one thread at a time, so a worker process with several threads (Dask's default is
# one per core) gives each its own; measured against one Device behind a lock in the closing note.
_local = threading.local()


def _renderer(asset_path, size, method):
    import sparsemorph
    state = getattr(_local, "state", None)
    if state is None:
        state = _local.state = {"device": sparsemorph.Device()}
    key = (asset_path, tuple(size), method)
    if key not in state:
        state[key] = (sparsemorph.load(asset_path), sparsemorph.Renderer(state["device"], size[0], size[1], method=method))
    return state[key]


def _write_npy(path, array):
    """A .npy written beside and renamed (no reader sees half a file); its sha256."""
    tmp = pathlib.Path(str(path) + f".{os.getpid()}.{threading.get_ident()}.tmp")
    with open(tmp, "wb") as f:
        np.save(f, array)
    os.replace(tmp, path)
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


def _split_row(pose, camera):
    """A row's weights (as given), camera (its camera.* columns over `camera`, over
    DEFAULT_CAMERA) and animation time (its time column, else None)."""
    import sparsemorph
    weights = {k: v for k, v in pose.items() if k not in CAMERA_COLUMNS and k != TIME_COLUMN}
    if any(k in pose for k in CAMERA_COLUMNS):
        base = list(camera or ()) + list(sparsemorph.DEFAULT_CAMERA[len(camera or ()):])
        camera = tuple(pose.get(k, base[i]) for i, k in enumerate(CAMERA_COLUMNS))
    return weights, camera, pose.get(TIME_COLUMN)


def _save_row(out, row, asset, given, weights, renderer, image, depth, mask, camera, time_, view):
    """Writes one row's files; its manifest entry (each file with its sha256)."""
    name = f"{row:06d}"
    entry = {"row": row, "file": f"{name}.png", "sha256": write_png(pathlib.Path(out) / f"{name}.png", image),
             "weights": given}
    if depth is not None:
        entry["depth_file"] = f"{name}.depth.npy"
        entry["depth_sha256"] = _write_npy(pathlib.Path(out) / entry["depth_file"], depth)
    if mask is not None:
        entry["mask_file"] = f"{name}.mask.png"
        entry["mask_sha256"] = write_png(pathlib.Path(out) / entry["mask_file"], mask.astype(np.uint8) * 255)
    if camera is not None:
        entry["camera"] = [float(x) for x in camera]
    if time_ is not None:
        entry["time"] = float(time_)
    if depth is not None or camera is not None:  # what the depth (or a landmark's pixel) needs
        v, p = renderer.camera_matrices(asset, weights, time=time_, camera=camera, **view)
        entry["view"], entry["projection"] = v.tolist(), p.tolist()
    return entry


def render_rows(asset_path, size, method, rows, out, camera=None, depth=False, mask=False, frame="rest",
                look_at=None):
    """On a worker: renders (row, pose, made_by) triples to out/<row>.png (and <row>.depth.npy,
    <row>.mask.png when asked), the batch in one render_batch (one evaluation); a manifest entry
    for each. Pose names are the asset's target names (check_names). A row whose pose is bad gets
    its error; should the batch fail, its rows are drawn one by one so that only the bad ones fail."""
    asset, renderer = _renderer(asset_path, size, method)
    view = {"frame": frame, "look_at": look_at}
    index = {n: i for i, n in enumerate(asset.target_names)}
    entries = {}
    good = []  # (row, given weights, weights array, camera, time)
    for row, pose, _ in rows:
        try:
            given, row_camera, row_time = _split_row(pose, camera)
            weights = np.zeros(len(index), dtype=np.float32)
            for n, v in given.items():
                if not np.isfinite(v):
                    raise ValueError(f"the value of '{n}' is not finite")
                weights[index[n]] = v
            good.append((row, given, weights, row_camera, row_time))
        except (ValueError, KeyError) as e:
            entries[row] = {"row": row, "error": str(e), "weights": {k: v for k, v in pose.items()
                                                                     if k not in CAMERA_COLUMNS and k != TIME_COLUMN}}

    def outputs(result):  # (images, depth or None, mask or None)
        return result.image, result.depth, result.mask

    batch = None
    try:
        if good:
            times = [g[4] for g in good]
            batch = outputs(renderer.render_batch(
                asset, np.stack([g[2] for g in good]), cameras=[g[3] for g in good] if good[0][3] is not None else None,
                time=times if times[0] is not None else None, depth=depth, mask=mask, **view))
    except (ValueError, TypeError, RuntimeError):
        batch = None
    for i, (row, given, weights, row_camera, row_time) in enumerate(good):
        try:
            if batch is not None:
                image, d, m = (None if x is None else x[i] for x in batch)
            else:
                image, d, m = outputs(renderer.render(asset, weights, time=row_time, camera=row_camera, depth=depth,
                                                      mask=mask, **view))
            entries[row] = _save_row(out, row, asset, given, weights, renderer, image, d, m, row_camera, row_time,
                                     view)
        except (ValueError, TypeError, RuntimeError) as e:
            entries[row] = {"row": row, "error": str(e), "weights": given}
    for row, _, made_by in rows:
        entries[row]["made_by"] = made_by
    return [entries[row] for row, _, _ in rows]


def _sha256(data):
    return hashlib.sha256(data).hexdigest()


def _asset_digest(path):
    """A hash of the asset's content: the file, and for a .gltf the buffers and images it names."""
    path = pathlib.Path(path)
    h = hashlib.sha256(path.read_bytes())
    if path.suffix.lower() == ".gltf":
        try:
            doc = json.loads(path.read_text())
            uris = [b.get("uri", "") for k in ("buffers", "images") for b in doc.get(k, []) if isinstance(b, dict)]
        except (ValueError, UnicodeDecodeError, AttributeError):
            uris = []
        for uri in uris:
            extra = path.parent / uri
            if uri and not uri.startswith("data:") and extra.is_file():
                h.update(extra.read_bytes())
    return h.hexdigest()


def _pose_digest(pose):
    return _sha256(json.dumps(pose, sort_keys=True).encode())


def _previous_entries(out):
    """The last manifest line of each row (a resume appends; the last word wins)."""
    manifest = pathlib.Path(out) / MANIFEST
    entries = {}
    if not manifest.exists():
        return entries
    for line in manifest.read_text().splitlines():
        try:
            e = json.loads(line)
        except json.JSONDecodeError:
            continue  # a line cut short by a crash of this process
        if isinstance(e, dict) and isinstance(e.get("row"), int):
            entries[e["row"]] = e
    return entries


def _files_intact(out, e):
    files = [(e.get(k + "file", ""), e.get(k + "sha256")) for k in ("", "depth_", "mask_") if k + "sha256" in e]
    return bool(files) and all((pathlib.Path(out) / f).is_file() and
                               _sha256((pathlib.Path(out) / f).read_bytes()) == digest for f, digest in files)


def _why_again(out, previous, made_by, force):
    """Why a row is rendered (again): None when its entry stands."""
    if force:
        return "--force"
    if previous is None:
        return "new"
    if "error" in previous:
        return "failed before"
    before = previous.get("made_by", {})
    for part, why in (("asset", "the asset changed"), ("settings", "the settings changed"),
                      ("pose", "its pose changed")):
        if before.get(part) != made_by[part]:
            return why
    if not _files_intact(out, previous):
        return "a file is missing or changed"
    return None


def _write_manifest(out, entries):
    """manifest.jsonl rewritten once: sorted by row, one line a row, renamed into place."""
    tmp = pathlib.Path(out) / f"{MANIFEST}.{os.getpid()}.tmp"
    tmp.write_text("".join(json.dumps(entries[row], sort_keys=True) + "\n" for row in sorted(entries)))
    os.replace(tmp, pathlib.Path(out) / MANIFEST)


def load_manifest(out):
    """A dataset directory's manifest: (rows, weights), rows the manifest's entries in row order
    (dicts as manifest.jsonl has them, failed rows with their "error") and weights a float64
    (N, K) array, a row each, in the order of dataset.json's "target_names" (the asset's
    target_names), 0 where the CSV gave no value."""
    out = pathlib.Path(out)
    try:
        names = json.loads((out / DATASET).read_text())["target_names"]
    except (OSError, ValueError, KeyError, TypeError):
        raise ValueError(f"{out / DATASET}: missing or not a dataset's description (rendered by an older version? "
                         "rerun the dataset tool into it)") from None
    entries = _previous_entries(out)
    rows = [entries[r] for r in sorted(entries)]
    index = {n: i for i, n in enumerate(names)}
    weights = np.zeros((len(rows), len(names)))
    for i, e in enumerate(rows):
        for n, v in e.get("weights", {}).items():
            if n in index:
                weights[i, index[n]] = v
    return rows, weights


def checked_inputs(asset, poses, out, method="default", frame="rest", convention="arkit"):
    """Everything a run can check before any work, each a ValueError saying what is wrong: the
    method, the framing, --out, the asset (loaded) and the poses' names against it. Returns
    (the asset's absolute path, the loaded asset, the poses with target names for their keys)."""
    import sparsemorph
    if frame not in FRAMES:
        raise ValueError(f"frame must be rest or pose, not '{frame}'")
    if method not in sparsemorph.METHODS:
        close = difflib.get_close_matches(str(method), sparsemorph.METHODS, n=1)
        raise ValueError(f"unknown method '{method}'" + (f" (did you mean '{close[0]}'?)" if close else "") +
                         f"; methods: {', '.join(sparsemorph.METHODS)}")
    where = str(poses) if isinstance(poses, (str, os.PathLike)) else "poses"
    if isinstance(poses, (str, os.PathLike)):
        poses = read_poses(poses, convention)
    out = pathlib.Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{out}: --out names a file, not a directory")
    if not pathlib.Path(asset).is_file():
        raise ValueError(f"{asset}: no such file")
    asset = str(pathlib.Path(asset).resolve())
    loaded = sparsemorph.load(asset)  # a malformed asset fails here, before any worker starts
    mapping = check_names(list(dict.fromkeys(n for p in poses for n in p)), loaded, where, convention)
    return asset, loaded, [{mapping.get(k, k): float(v) for k, v in p.items()} for p in poses]


class Interrupted(Exception):
    """Ctrl-C or SIGTERM stopped a run; the manifest holds what was done."""

    def __init__(self, signum, counts):
        super().__init__(signal.Signals(signum).name)
        self.signum, self.counts = signum, counts


def render_poses(asset, poses, out, *, size=(256, 256), method="default", client=None, workers=2, batch=8,
                 quiet=False, on_progress=None, camera=None, depth=False, mask=False, frame="rest", look_at=None,
                 convention="arkit", force=False):
    """Renders every pose (a list of dicts, or a CSV path) that out/manifest.jsonl does not hold as
    made from the same inputs, on `client` (a distributed.Client) or a local cluster of `workers`
    processes; `camera`, `frame` and `look_at` as Renderer.render takes them, `depth` / `mask` add
    <row>.depth.npy / <row>.mask.png. Checks the poses' names against the asset first. Returns
    {"rendered", "skipped", "failed", "redone"} (redone: rows made before and rendered again),
    and "why" (reason -> rows). on_progress(done, total) is called as batches finish. Ctrl-C
    (KeyboardInterrupt) or Interrupted leave a manifest a rerun resumes from."""
    import distributed
    import sparsemorph
    asset, loaded, poses = checked_inputs(asset, poses, out, method, frame, convention)
    out = pathlib.Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"{out}: cannot be made ({e.strerror})") from None
    camera = tuple(float(x) for x in camera) if camera is not None else None
    if isinstance(look_at, (list, tuple)):
        look_at = tuple(float(x) for x in look_at)
    settings = {"size": list(size), "method": method, "camera": camera, "depth": bool(depth), "mask": bool(mask),
                "frame": frame, "look_at": look_at, "version": sparsemorph.__version__}
    made = {"asset": _asset_digest(asset), "settings": _sha256(json.dumps(settings, sort_keys=True).encode())}
    (out / DATASET).write_text(json.dumps({"asset": asset, "target_names": list(loaded.target_names),
                                           "rows": len(poses), **settings}, indent=1) + "\n")
    previous = _previous_entries(out)
    kept, todo, why = {}, [], collections.Counter()
    for row, pose in enumerate(poses):
        made_by = {**made, "pose": _pose_digest(pose)}
        reason = _why_again(out, previous.get(row), made_by, force)
        if reason is None:
            kept[row] = previous[row]
        else:
            todo.append((row, pose, made_by))
            why[reason] += 1
    redo = sum(n for r, n in why.items() if r != "new")
    counts = {"rendered": 0, "skipped": len(kept), "failed": 0, "redone": 0, "why": dict(why)}
    if redo and not quiet:
        print(f"dataset: rendering {redo} of {len(poses)} rows again: " +
              ", ".join(f"{n} {r}" for r, n in why.items() if r != "new"), file=sys.stderr)
    entries = dict(kept)
    own = None
    try:
        if todo and client is None:
            own = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                           dashboard_address=None)
            client = distributed.Client(own)
        # By module name, also under `python3 -m`: the workers import it rather than unpickle this copy.
        from sparsemorph.dataset import render_rows as task
        futures = [client.submit(task, asset, tuple(size), method, todo[i:i + batch], str(out), camera, depth,
                                 mask, frame, look_at, pure=False)
                   for i in range(0, len(todo), batch)]
        start, finished = time.monotonic(), 0
        with open(out / MANIFEST, "a") as manifest:  # appended as rows finish: a crash leaves them
            for future in distributed.as_completed(futures) if futures else ():
                for entry in future.result():
                    manifest.write(json.dumps(entry, sort_keys=True) + "\n")
                    entries[entry["row"]] = entry
                    counts["failed" if "error" in entry else "rendered"] += 1
                    counts["redone"] += entry["row"] in previous
                    finished += 1
                manifest.flush()
                if on_progress:
                    on_progress(finished, len(todo))
                if not quiet:
                    rate = counts["rendered"] / max(time.monotonic() - start, 1e-9)
                    eta = (len(todo) - finished) / (finished / max(time.monotonic() - start, 1e-9))
                    print(f"dataset: {counts['rendered']} rendered, {counts['failed']} failed of {len(todo)} rows, "
                          f"{rate:.1f} images/s, ETA {eta:.0f} s", file=sys.stderr)
    except KeyboardInterrupt:
        raise Interrupted(signal.SIGINT, counts) from None
    except Interrupted as e:
        e.counts = counts
        raise
    finally:
        _write_manifest(out, {r: e for r, e in entries.items() if r < len(poses)})
        if own is not None:
            client.close()
            own.close()
    return counts


def connect(tool, address, timeout):
    """A distributed.Client of the scheduler at `address`, or None after one line on stderr saying
    that none answered within `timeout` seconds."""
    import distributed
    try:
        return distributed.Client(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as e:
        reason = str(e).splitlines()[0] if str(e) else type(e).__name__
        print(f"{tool}: no Dask scheduler answered at {address} within {timeout:g} s ({reason[:160]})", file=sys.stderr)
        return None


def _size(text):
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"takes WxH (e.g. 256x256), not '{text}'") from None
    if not (0 < w <= 16384 and 0 < h <= 16384):
        raise argparse.ArgumentTypeError(f"takes WxH with each side 1 to 16384, not '{text}'")
    return w, h


def _at_least_one(text):
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"takes a whole number of at least 1, not '{text}'") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"takes a whole number of at least 1, not {n}")
    return n


def _camera(text):
    try:
        camera = tuple(float(x) for x in text.split(","))
    except ValueError:
        camera = ()
    if not 2 <= len(camera) <= 4 or not all(np.isfinite(camera)):
        raise argparse.ArgumentTypeError(f"takes YAW,PITCH[,DISTANCE[,FOV]] in degrees, not '{text}'")
    if len(camera) > 2 and camera[2] < 0:
        raise argparse.ArgumentTypeError(f"DISTANCE is 0 (frame the asset) or more, not {camera[2]}")
    if len(camera) > 3 and not 0 < camera[3] < 180:
        raise argparse.ArgumentTypeError(f"FOV is in (0, 180) degrees, not {camera[3]}")
    return camera


def _look_at(text):
    try:
        point = tuple(float(x) for x in text.split(","))
        if len(point) == 3 and all(np.isfinite(point)):
            return point
    except ValueError:
        pass
    if not text:
        raise argparse.ArgumentTypeError("takes a node or mesh name, or X,Y,Z")
    return text


def _positive_seconds(text):
    try:
        s = float(text)
    except ValueError:
        s = -1.0
    if not 0 < s <= 3600:
        raise argparse.ArgumentTypeError(f"takes seconds, more than 0 and at most 3600, not '{text}'")
    return s


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m sparsemorph.dataset", description=__doc__.split("\n\n")[0])
    p.add_argument("asset")
    p.add_argument("--poses", required=True, help="a CSV: a header of target names, a row a pose")
    p.add_argument("--out", required=True, help="the directory for the PNGs and manifest.jsonl")
    p.add_argument("--size", type=_size, default=(256, 256), help="WxH, each 1 to 16384 (256x256)")
    p.add_argument("--method", default="default", help="a Renderer method (default: the first exact one the device takes)")
    p.add_argument("--convention", choices=CONVENTIONS, default="arkit",
                   help="the CSV's naming: mediapipe ignores its _neutral column (arkit)")
    p.add_argument("--scheduler", help="a running Dask scheduler's address; none: a local cluster")
    p.add_argument("--connect-timeout", type=_positive_seconds, default=10.0,
                   help="seconds to wait for --scheduler to answer (10)")
    p.add_argument("--workers", type=_at_least_one, help="local worker processes (2); not with --scheduler")
    p.add_argument("--batch", type=_at_least_one, default=8, help="rows per task, at least 1 (8)")
    p.add_argument("--camera", type=_camera, help="YAW,PITCH[,DISTANCE[,FOV]] in degrees, as morphrender's "
                                                  "(distance 0 frames the asset)")
    p.add_argument("--frame", choices=FRAMES, default="rest",
                   help="rest: one framing for every row, only the mesh moves (default); pose: each row its own")
    p.add_argument("--look-at", type=_look_at, help="frame a node or mesh of this name, or aim at X,Y,Z")
    p.add_argument("--depth", action="store_true", help="also <row>.depth.npy: float32 distances along the view "
                                                        "axis, 0 where nothing was drawn")
    p.add_argument("--mask", action="store_true", help="also <row>.mask.png: 255 where something was drawn")
    p.add_argument("--force", action="store_true", help="render every row, whatever the manifest holds")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.scheduler and a.workers is not None:
        p.error("--workers starts a local cluster; with --scheduler the cluster's own workers render")
    def on_signal(signum, frame):
        raise Interrupted(signum, {})

    previous = signal.signal(signal.SIGTERM, on_signal)
    client = None
    try:
        import distributed
        if a.scheduler:
            # Input first: a bad asset, CSV or option is found before anything waits on the network.
            checked_inputs(a.asset, a.poses, a.out, a.method, a.frame, a.convention)
            client = connect("dataset", a.scheduler, a.connect_timeout)
            if client is None:
                return 1
        counts = render_poses(a.asset, a.poses, a.out, size=a.size, method=a.method, client=client,
                              workers=a.workers or 2, batch=a.batch, quiet=a.quiet, camera=a.camera, depth=a.depth, mask=a.mask, frame=a.frame, look_at=a.look_at,
                              convention=a.convention, force=a.force)
    except (ValueError, FileNotFoundError) as e:
        print(f"dataset: {e}", file=sys.stderr)
        return 2
    except (Interrupted, KeyboardInterrupt) as e:
        signum = e.signum if isinstance(e, Interrupted) else signal.SIGINT
        done = e.counts.get("rendered", 0) if isinstance(e, Interrupted) else 0
        print(f"dataset: stopped by {signal.Signals(signum).name} after {done} rendered; {a.out}/{MANIFEST} holds "
              "every finished row: run the same command to go on", file=sys.stderr)
        return 128 + int(signum)
    finally:
        signal.signal(signal.SIGTERM, previous)
        if client is not None:
            client.close()
    redone = f", {counts['redone']} of them again" if counts["redone"] else ""
    print(f"dataset: {counts['rendered']} rendered{redone}, {counts['skipped']} already there, "
          f"{counts['failed']} failed (see {a.out}/{MANIFEST})")
    return 1 if counts["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
