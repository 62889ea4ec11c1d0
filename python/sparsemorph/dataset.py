"""Renders one PNG per pose row of a CSV, fanned out on Dask, resumable:

    python3 -m sparsemorph.dataset ASSET --poses POSES.csv --out DIR [--size WxH] [--method M]
        [--camera YAW,PITCH[,DISTANCE[,FOV]]] [--depth] [--mask]
        [--scheduler ADDRESS] [--workers N] [--batch N] [--quiet]

POSES.csv: a header of target names (any spelling weights_from() matches), or Audio2Face's
`timeCode` and `blendShapes.<Name>` columns; a row a pose. Optional columns `camera.yaw`,
`camera.pitch`, `camera.distance`, `camera.fov` set a row's camera (over --camera) and `time` its
animation time (a skinned character's walk). DIR gets 000000.png, 000001.png, ...
and manifest.jsonl, a line per row: {"row", "file", "sha256", "weights"} or {"row", "error"};
with --depth or --mask also <row>.depth.npy / <row>.mask.png and their "depth_file",
"depth_sha256" / "mask_file", "mask_sha256", and with --depth or --camera the row's "view" and
"projection" matrices (Renderer.camera_matrices).
Without --scheduler a local cluster of N worker processes is started; with one, that cluster is
used as it is. Each worker process keeps one Device and Renderer and renders its rows in batches.
A rerun skips the rows whose manifest line names a file with that sha256; a row that fails is
written with its error and the run goes on; the rows of a worker that dies are rendered again
elsewhere (Dask reruns its tasks), and the manifest is written by this process alone.
"""
import argparse
import csv
import hashlib
import json
import os
import pathlib
import sys
import time

import numpy as np

from .png import write_png


def read_poses(path):
    """The rows of a poses CSV as dicts of name -> value (Audio2Face's `blendShapes.` dropped,
    `timeCode` left out)."""
    try:
        with open(path, newline="") as f:
            rows = [r for r in csv.reader(f) if r]
    except OSError as e:
        raise ValueError(f"{path}: cannot be read ({e.strerror})") from None
    if not rows:
        raise ValueError(f"{path}: no header")
    header = [h.strip() for h in rows[0]]
    columns = [(c, h[len("blendShapes."):] if h.startswith("blendShapes.") else h)
               for c, h in enumerate(header) if h != "timeCode"]
    poses = []
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise ValueError(f"{path}:{line}: {len(row)} values for {len(header)} columns")
        try:
            poses.append({name: float(row[c]) for c, name in columns})
        except ValueError:
            raise ValueError(f"{path}:{line}: not a row of numbers") from None
    return poses


_worker = {}  # per worker process: one Device, and a Renderer and Asset per (asset, size, method)


def _renderer(asset_path, size, method):
    import sparsemorph
    if "device" not in _worker:
        _worker["device"] = sparsemorph.Device()
    key = (asset_path, size, method)
    if key not in _worker:
        _worker[key] = (sparsemorph.load(asset_path), sparsemorph.Renderer(_worker["device"], size[0], size[1], method))
    return _worker[key]


def _save_row(out, row, asset, weights, renderer, image, depth, mask, camera, time_):
    """Writes one row's files; its manifest entry (each file with its sha256)."""
    name = f"{row:06d}"
    entry = {"row": row, "file": f"{name}.png", "sha256": write_png(pathlib.Path(out) / f"{name}.png", image),
             "weights": {n: float(v) for n, v in zip(asset.target_names, weights.tolist()) if v != 0.0}}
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
        view, projection = renderer.camera_matrices(asset, weights, time=time_, camera=camera)
        entry["view"], entry["projection"] = view.tolist(), projection.tolist()
    return entry


def _write_npy(path, array):
    """A .npy written beside and renamed (no reader sees half a file); its sha256."""
    tmp = pathlib.Path(str(path) + f".{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        np.save(f, array)
    os.replace(tmp, path)
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


CAMERA_COLUMNS = ("camera.yaw", "camera.pitch", "camera.distance", "camera.fov")
TIME_COLUMN = "time"


def _split_row(pose, camera):
    """A CSV row's weights, camera (its camera.* columns over `camera`, over DEFAULT_CAMERA) and
    animation time (its time column, else None)."""
    import sparsemorph
    weights = {k: v for k, v in pose.items() if k not in CAMERA_COLUMNS and k != TIME_COLUMN}
    if any(k in pose for k in CAMERA_COLUMNS):
        base = list(camera or ()) + list(sparsemorph.DEFAULT_CAMERA[len(camera or ()):])
        camera = tuple(pose.get(k, base[i]) for i, k in enumerate(CAMERA_COLUMNS))
    return weights, camera, pose.get(TIME_COLUMN)


def render_rows(asset_path, size, method, rows, out, camera=None, depth=False, mask=False):
    """On a worker: renders (row, pose) pairs to out/<row>.png (and <row>.depth.npy, <row>.mask.png
    when asked), the batch in one render_batch (one evaluation); a manifest entry for each. A row
    whose pose is bad gets its error; should the batch fail, its rows are drawn one by one so that
    only the bad ones fail."""
    import sparsemorph
    asset, renderer = _renderer(asset_path, size, method)
    entries = {}
    good = []  # (row, weights, camera, time)
    for row, pose in rows:
        try:
            weights, row_camera, row_time = _split_row(pose, camera)
            good.append((row, sparsemorph.weights_from(weights, asset), row_camera, row_time))
        except (ValueError, RuntimeError) as e:
            entries[row] = {"row": row, "error": str(e)}

    def outputs(result):  # (images, depth or None, mask or None) whatever render returned
        result = result if isinstance(result, tuple) else (result,)
        return result[0], result[1] if depth else None, result[-1] if mask else None

    try:
        batch = None
        if good:
            times = [g[3] for g in good]
            batch = outputs(renderer.render_batch(
                asset, np.stack([g[1] for g in good]), cameras=[g[2] for g in good] if good[0][2] is not None else None,
                time=times if times[0] is not None else None, depth=depth, mask=mask))
    except (ValueError, RuntimeError):
        batch = None
    for i, (row, weights, row_camera, row_time) in enumerate(good):
        try:
            if batch is not None:
                image, d, m = (None if x is None else x[i] for x in batch)
            else:
                image, d, m = outputs(renderer.render(asset, weights, time=row_time, camera=row_camera, depth=depth,
                                                      mask=mask))
            entries[row] = _save_row(out, row, asset, weights, renderer, image, d, m, row_camera, row_time)
        except (ValueError, RuntimeError) as e:
            entries[row] = {"row": row, "error": str(e)}
    return [entries[row] for row, _ in rows]


def _done_rows(out):
    """The rows the manifest has with every file on disk and its sha256 matching."""
    manifest = pathlib.Path(out) / "manifest.jsonl"
    done = {}
    if not manifest.exists():
        return done
    for line in manifest.read_text().splitlines():
        try:
            e = json.loads(line)
        except json.JSONDecodeError:
            continue  # a line cut short by a crash of this process
        files = [(e.get(k + "file", ""), e.get(k + "sha256")) for k in ("", "depth_", "mask_") if k + "sha256" in e]
        if files and all((pathlib.Path(out) / f).is_file() and
                         hashlib.sha256((pathlib.Path(out) / f).read_bytes()).hexdigest() == digest
                         for f, digest in files):
            done[e["row"]] = e
    return done


def render_poses(asset, poses, out, size=(256, 256), method="sparse", client=None, workers=2, batch=8,
                 quiet=False, on_progress=None, camera=None, depth=False, mask=False):
    """Renders every pose (a list of dicts, or a CSV path) not already in out/manifest.jsonl, on
    `client` (a distributed.Client) or a local cluster of `workers` processes; `camera` as
    Renderer.render takes it, `depth` / `mask` add <row>.depth.npy / <row>.mask.png. Returns
    {"rendered", "skipped", "failed"}. on_progress(done, total) is called as batches finish."""
    import distributed
    if isinstance(poses, (str, os.PathLike)):
        poses = read_poses(poses)
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    asset = str(pathlib.Path(asset).resolve())
    done = _done_rows(out)
    todo = [(row, pose) for row, pose in enumerate(poses) if row not in done]
    counts = {"rendered": 0, "skipped": len(poses) - len(todo), "failed": 0}
    own = None
    if client is None:
        own = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
        client = distributed.Client(own)
    try:
        camera = tuple(camera) if camera is not None else None
        futures = [client.submit(render_rows, asset, tuple(size), method, todo[i:i + batch], str(out), camera, depth,
                                 mask, pure=False)
                   for i in range(0, len(todo), batch)]
        start, finished = time.monotonic(), 0
        with open(out / "manifest.jsonl", "a") as manifest:
            for future in distributed.as_completed(futures):
                for entry in future.result():
                    manifest.write(json.dumps(entry, sort_keys=True) + "\n")
                    counts["failed" if "error" in entry else "rendered"] += 1
                    finished += 1
                manifest.flush()
                if on_progress:
                    on_progress(finished, len(todo))
                if not quiet:
                    rate = finished / max(time.monotonic() - start, 1e-9)
                    eta = (len(todo) - finished) / rate if rate > 0 else 0.0
                    print(f"dataset: {finished}/{len(todo)} rows, {rate:.1f} images/s, ETA {eta:.0f} s",
                          file=sys.stderr)
    finally:
        if own is not None:
            client.close()
            own.close()
    return counts


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m sparsemorph.dataset", description=__doc__.split("\n\n")[0])
    p.add_argument("asset")
    p.add_argument("--poses", required=True, help="a CSV: a header of target names, a row a pose")
    p.add_argument("--out", required=True, help="the directory for the PNGs and manifest.jsonl")
    p.add_argument("--size", default="256x256", help="WxH (256x256)")
    p.add_argument("--method", default="sparse")
    p.add_argument("--scheduler", help="a Dask scheduler's address; none: a local cluster")
    p.add_argument("--workers", type=int, default=2, help="local worker processes (2)")
    p.add_argument("--batch", type=int, default=8, help="rows per task (8)")
    p.add_argument("--camera", help="YAW,PITCH[,DISTANCE[,FOV]] in degrees, as morphrender's (distance 0 frames "
                                    "each pose)")
    p.add_argument("--depth", action="store_true", help="also <row>.depth.npy: float32 distances along the view "
                                                        "axis, 0 where nothing was drawn")
    p.add_argument("--mask", action="store_true", help="also <row>.mask.png: 255 where something was drawn")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    try:
        w, h = (int(x) for x in a.size.lower().split("x"))
        if not (0 < w <= 16384 and 0 < h <= 16384) or a.workers < 1 or a.batch < 1:
            raise ValueError
    except ValueError:
        p.error("--size takes WxH, each 1 to 16384, and --workers and --batch at least 1")
    try:
        camera = tuple(float(x) for x in a.camera.split(",")) if a.camera else None
        if camera is not None and not 2 <= len(camera) <= 4:
            raise ValueError
    except ValueError:
        p.error(f"--camera takes YAW,PITCH[,DISTANCE[,FOV]], not '{a.camera}'")
    import distributed
    try:
        client = distributed.Client(a.scheduler) if a.scheduler else None
        counts = render_poses(a.asset, a.poses, a.out, (w, h), a.method, client, a.workers, a.batch, a.quiet,
                              camera=camera, depth=a.depth, mask=a.mask)
    except ValueError as e:
        print(f"dataset: {e}", file=sys.stderr)
        return 2
    print(f"dataset: {counts['rendered']} rendered, {counts['skipped']} already there, {counts['failed']} failed "
          f"(see {a.out}/manifest.jsonl)")
    return 1 if counts["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
