"""Image regression over many (asset, pose, golden) rows, fanned out on Dask:

    python3 -m sparsemorph.regress MANIFEST --out DIR [--scheduler ADDRESS] [--workers N] [--quiet]

MANIFEST: JSON lines, each {"asset": PATH, "golden": PNG, "weights": {NAME: W} (optional),
"time": T, "animation": NAME|INDEX, "size": [W, H] (256x256), "camera": [YAW, PITCH, ...],
"method": M (sparse), "threshold": T, "fail_fraction": F}; relative paths are the manifest's
directory's. Each row is rendered and compared as `morphrender --compare` compares; DIR gets
report.json (a line of figures per row, and the counts) and, for each row that fails, its render
(<row>.actual.png) and an amplified difference (<row>.diff.png). Exit code 0 when every row
passes, 1 when one fails or cannot be rendered, 2 for bad usage.
"""
import argparse
import json
import pathlib
import sys
import struct
import time
import zlib

import numpy as np

from .dataset import _renderer
from .png import read_png, write_png


def read_manifest(path):
    """The rows of a regression manifest, paths made absolute."""
    path = pathlib.Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as e:
        raise ValueError(f"{path}: cannot be read ({e.strerror})") from None
    rows = []
    for n, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}:{n}: not JSON ({e.msg})") from None
        if not isinstance(row, dict) or "asset" not in row or "golden" not in row:
            raise ValueError(f"{path}:{n}: a row needs \"asset\" and \"golden\"")
        for key in ("asset", "golden"):
            row[key] = str((path.parent / row[key]).resolve())
        rows.append(row)
    return rows


def check_rows(rows, out):
    """On a worker: renders and compares (index, row) pairs; a report entry for each."""
    import sparsemorph
    entries = []
    for index, row in rows:
        entry = {"row": index, "asset": row["asset"], "golden": row["golden"]}
        try:
            size = tuple(row.get("size", (256, 256)))
            asset, renderer = _renderer(row["asset"], size, row.get("method", "sparse"))
            image = renderer.render(asset, row.get("weights"), row.get("time"), row.get("animation"), row.get("camera"))
            result = sparsemorph.compare(image, row["golden"], row.get("threshold", 2.5 / 255.0),
                                         row.get("fail_fraction", 0.002))
            entry.update(result)
            if not result["passed"]:
                entry["actual"] = f"{index:06d}.actual.png"
                write_png(pathlib.Path(out) / entry["actual"], image)
                golden = renderer_golden(row["golden"], image.shape)
                if golden is not None:
                    diff = np.clip(np.abs(image.astype(np.int16) - golden.astype(np.int16)) * 4, 0, 255).astype(np.uint8)
                    diff[..., 3] = 255
                    entry["diff"] = f"{index:06d}.diff.png"
                    write_png(pathlib.Path(out) / entry["diff"], diff)
        except (ValueError, RuntimeError) as e:
            entry["error"] = str(e)
        entries.append(entry)
    return entries


def renderer_golden(path, shape):
    """The golden's 8-bit pixels where it is an RGBA PNG of the render's size, else None."""
    try:
        golden = read_png(path)
    except (ValueError, OSError, struct.error, zlib.error):
        return None
    return golden if golden.shape == shape else None


def run(manifest, out, client=None, workers=2, quiet=False):
    """Checks every row of `manifest` (a path or a list of rows) on `client` or a local cluster;
    writes out/report.json and returns it."""
    import distributed
    rows = read_manifest(manifest) if isinstance(manifest, (str, pathlib.Path)) else manifest
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    own = None
    if client is None:
        own = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = distributed.Client(own)
    try:
        indexed = list(enumerate(rows))
        futures = [client.submit(check_rows, indexed[i:i + 4], str(out), pure=False) for i in range(0, len(indexed), 4)]
        entries, start = [], time.monotonic()
        for future in distributed.as_completed(futures):
            entries += future.result()
            if not quiet:
                rate = len(entries) / max(time.monotonic() - start, 1e-9)
                print(f"regress: {len(entries)}/{len(rows)} rows, {rate:.1f} rows/s", file=sys.stderr)
    finally:
        if own is not None:
            client.close()
            own.close()
    entries.sort(key=lambda e: e["row"])
    report = {"rows": entries,
              "passed": sum(1 for e in entries if e.get("passed")),
              "failed": sum(1 for e in entries if "error" not in e and not e.get("passed")),
              "errors": sum(1 for e in entries if "error" in e)}
    (out / "report.json").write_text(json.dumps(report, indent=1, sort_keys=True) + "\n")
    return report


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m sparsemorph.regress", description=__doc__.split("\n\n")[0])
    p.add_argument("manifest")
    p.add_argument("--out", required=True)
    p.add_argument("--scheduler")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.workers < 1:
        p.error("--workers must be at least 1")
    import distributed
    try:
        report = run(a.manifest, a.out, distributed.Client(a.scheduler) if a.scheduler else None, a.workers, a.quiet)
    except ValueError as e:
        print(f"regress: {e}", file=sys.stderr)
        return 2
    print(f"regress: {report['passed']} passed, {report['failed']} failed, {report['errors']} could not be rendered "
          f"(see {a.out}/report.json)")
    return 0 if report["failed"] == 0 and report["errors"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
