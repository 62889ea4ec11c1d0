"""Image regression over many (asset, pose, golden) rows, fanned out on Dask:

    python3 -m sparsemorph.regress MANIFEST --out DIR [--accept [--goldens DIR]] [--junit FILE] [--html]
        [--scheduler ADDRESS] [--workers N] [--quiet]

MANIFEST: JSON lines, each {"asset": PATH, "golden": PNG, "weights": {NAME: W} (optional),
"time": T, "animation": NAME|INDEX, "size": [W, H] (256x256), "camera": [YAW, PITCH, ...],
"method": M (sparse), "threshold": T (in (0, 1]), "fail_fraction": F (0 to 1), "warn_threshold": W
(0: none, else at most T), "warn_fraction": G (0 to 1), "frame": "rest"|"pose",
"look_at": NAME|[X, Y, Z]}; relative paths are the manifest's directory's. Every key and type is
checked before any work (exit 2, file:line, the form expected). The camera frames each asset at
rest, as the dataset tool does, unless a row says "frame": "pose". Each row is rendered and compared as `morphrender --compare` compares; DIR gets
report.json (per row its figures and pose, and the counts) and, for each row that fails, its render
(<row>.actual.png), the golden's pixels (<row>.expected.png) and an amplified difference
(<row>.diff.png). A row whose golden is missing is its own outcome ("missing"). --accept writes
each failing or missing row's render as its golden, only under --goldens (default: the manifest's
folder; a path or link out of it is refused), and counts it "accepted": a rerun passes. --junit
FILE writes JUnit XML, a testcase per row; --html writes DIR/report.html, one self-contained page
(counts, failing rows with golden, actual, difference and a toggle, passing rows with thumbnails). Exit code 0 when every row passes (or was accepted), 1
when one fails, is missing or cannot be rendered, 2 for bad usage.
"""
import argparse
import difflib
import json
import math
import pathlib
import sys
import struct
import time
import zlib


from .dataset import _at_least_one, _positive_seconds, _renderer, connect
from .junit import write_junit
from .png import read_png, write_png


def _number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _names_to_numbers(v):
    return isinstance(v, dict) and all(isinstance(k, str) and _number(x) and abs(x) <= 1e6 for k, x in v.items())


# Each key a row may have: (its check, the form a row must give it in).
ROW_KEYS = {
    "asset": (lambda v: isinstance(v, str) and v != "", "a path (a string)"),
    "golden": (lambda v: isinstance(v, str) and v != "", "a path to a PNG (a string)"),
    "weights": (_names_to_numbers, "{NAME: WEIGHT, ...}, finite numbers, |w| <= 1e6"),
    "time": (_number, "seconds (a number)"),
    "animation": (lambda v: isinstance(v, str) or (isinstance(v, int) and not isinstance(v, bool) and v >= 0),
                  "a name or an index"),
    "size": (lambda v: isinstance(v, list) and len(v) == 2 and
             all(isinstance(x, int) and not isinstance(x, bool) and 1 <= x <= 16384 for x in v),
             "[W, H], two whole numbers 1 to 16384"),
    "camera": (lambda v: isinstance(v, list) and 2 <= len(v) <= 4 and all(_number(x) for x in v) and
               (len(v) < 3 or v[2] >= 0) and (len(v) < 4 or 0 < v[3] < 180),
               "[YAW, PITCH[, DISTANCE[, FOV]]] in degrees, distance >= 0, fov in (0, 180)"),
    "method": (lambda v: isinstance(v, str), "a method's name"),
    "threshold": (lambda v: _number(v) and 0 < v <= 1, "a number in (0, 1] (a channel's error, 1 = full scale)"),
    "fail_fraction": (lambda v: _number(v) and 0 <= v <= 1, "a fraction of the pixels, 0 to 1"),
    "warn_threshold": (lambda v: _number(v) and 0 <= v <= 1, "0 (no warnings) or a number up to the threshold"),
    "warn_fraction": (lambda v: _number(v) and 0 <= v <= 1, "a fraction of the pixels, 0 to 1"),
    "frame": (lambda v: v in ("rest", "pose"), "\"rest\" or \"pose\""),
    "look_at": (lambda v: (isinstance(v, str) and v != "") or (isinstance(v, list) and len(v) == 3 and
                                                              all(_number(x) for x in v)),
                "a node or mesh name, or [X, Y, Z]"),
}


def check_row(row, where):
    """Raises ValueError ("<where>: ...") for a key a row cannot have or a value of the wrong form."""
    import sparsemorph
    if not isinstance(row, dict):
        raise ValueError(f"{where}: a row is a JSON object, not {type(row).__name__}")
    for key in ("asset", "golden"):
        if key not in row:
            raise ValueError(f"{where}: a row needs \"asset\" and \"golden\"")
    for key, value in row.items():
        if key not in ROW_KEYS:
            close = difflib.get_close_matches(key, list(ROW_KEYS), n=1)
            raise ValueError(f"{where}: unknown key \"{key}\"" + (f" (did you mean \"{close[0]}\"?)" if close else "") +
                             f"; a row takes {', '.join(ROW_KEYS)}")
        check, form = ROW_KEYS[key]
        if not check(value):
            raise ValueError(f"{where}: \"{key}\" must be {form}, not {json.dumps(value)}")
    if row.get("method", "sparse") not in sparsemorph.METHODS:
        raise ValueError(f"{where}: unknown method \"{row['method']}\" ({', '.join(sparsemorph.METHODS)})")


def read_manifest(path):
    """The rows of a regression manifest, each checked (check_row), paths made absolute."""
    path = pathlib.Path(path)
    try:
        lines = path.read_text().splitlines()
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: cannot open the file (no such file)") from None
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
        check_row(row, f"{path}:{n}")
        for key in ("asset", "golden"):
            row[key] = str((path.parent / row[key]).resolve())
        rows.append(row)
    return rows


def _inside(path, root):
    """Whether `path`, links followed, lies under `root`."""
    try:
        pathlib.Path(path).resolve().relative_to(pathlib.Path(root).resolve())
        return True
    except ValueError:
        return False


def _pose(row):
    """What the row drew, for the report: the nonzero weights, time, animation, camera, method, size."""
    pose = {"weights": {k: v for k, v in (row.get("weights") or {}).items() if v != 0},
            "method": row.get("method", "sparse"), "size": list(row.get("size", (256, 256)))}
    for key in ("time", "animation", "camera", "frame", "look_at"):
        if key in row:
            pose[key] = row[key]
    return pose


def check_rows(rows, out, accept_root=None):
    """On a worker: renders and compares (index, row) pairs; a report entry for each. With
    accept_root, a failing or missing golden under it is replaced by the render ("accepted")."""
    import sparsemorph
    entries = []
    for index, row in rows:
        entry = {"row": index, "asset": row["asset"], "golden": row["golden"], "pose": _pose(row)}
        try:
            size = tuple(row.get("size", (256, 256)))
            asset, renderer = _renderer(row["asset"], size, row.get("method", "sparse"))
            image = renderer.render(asset, row.get("weights"), time=row.get("time"), animation=row.get("animation"),
                                    camera=row.get("camera"), frame=row.get("frame", "rest"),
                                    look_at=row.get("look_at")).image
            if not pathlib.Path(row["golden"]).exists():
                entry.update({"passed": False, "missing": True,
                              "summary": "MISSING: no golden at that path; --accept creates it from this render"})
            else:
                result = sparsemorph.compare(image, row["golden"], threshold=row.get("threshold", 2.5 / 255.0),
                                             fail_fraction=row.get("fail_fraction", 0.002),
                                             warn_threshold=row.get("warn_threshold", 0.0),
                                             warn_fraction=row.get("warn_fraction", 0.0))
                entry.update(result.as_dict())
                entry["threshold"] = row.get("threshold", 2.5 / 255.0)
            if not entry["passed"] and accept_root is not None:
                if not _inside(row["golden"], accept_root):
                    raise ValueError(f"{row['golden']}: outside {accept_root}: --accept writes goldens only under it")
                write_png(row["golden"], image)
                entry["accepted"] = True
            elif not entry["passed"]:
                _write_report_images(pathlib.Path(out), index, image, row["golden"], entry,
                                     row.get("threshold", 2.5 / 255.0))
        except (ValueError, TypeError, RuntimeError, FileNotFoundError) as e:
            entry["error"] = str(e)
        entries.append(entry)
    return entries


def _write_report_images(out, index, image, golden_path, entry, threshold):
    """<row>.actual.png, and where the golden is an RGBA PNG of the render's size <row>.expected.png
    and <row>.diff.png (morphrender --report's: per channel |actual - expected| with the threshold at
    mid-grey, alpha opaque). Named by the row, so two goldens of one name never share a file."""
    import sparsemorph
    entry["actual"] = f"{index:06d}.actual.png"
    write_png(out / entry["actual"], image)
    golden = renderer_golden(golden_path, image.shape) if pathlib.Path(golden_path).exists() else None
    if golden is None:
        return
    entry["expected"] = f"{index:06d}.expected.png"
    write_png(out / entry["expected"], golden)
    diff = sparsemorph.difference(image, golden, threshold=threshold)
    entry["diff"] = f"{index:06d}.diff.png"
    write_png(out / entry["diff"], diff)


def renderer_golden(path, shape):
    """The golden's 8-bit pixels where it is an RGBA PNG of the render's size, else None."""
    try:
        golden = read_png(path)
    except (ValueError, OSError, struct.error, zlib.error):
        return None
    return golden if golden.shape == shape else None


def run(manifest, out, *, client=None, workers=2, quiet=False, accept=False, goldens=None, junit=None, html=None):
    """Checks every row of `manifest` (a path or a list of rows) on `client` or a local cluster;
    writes out/report.json (and `junit`, JUnit XML; `html`, the report page) and returns it. accept: a failing or missing
    golden is replaced by the render, only under `goldens` (default: the manifest's folder, or the
    current one for a list of rows)."""
    import distributed
    root = pathlib.Path(goldens) if goldens else (pathlib.Path(manifest).parent if isinstance(manifest, (str, pathlib.Path))
                                                  else pathlib.Path.cwd())
    if isinstance(manifest, (str, pathlib.Path)):
        rows = read_manifest(manifest)
    else:
        rows = list(manifest)
        for n, row in enumerate(rows):
            check_row(row, f"row {n}")
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    own = None
    if client is None:
        own = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = distributed.Client(own)
    try:
        indexed = list(enumerate(rows))
        from sparsemorph.regress import check_rows as task  # by module name, also under `python3 -m`
        accept_root = str(root.resolve()) if accept else None
        futures = [client.submit(task, indexed[i:i + 4], str(out), accept_root, pure=False)
                   for i in range(0, len(indexed), 4)]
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
    failing = [e for e in entries if "error" not in e and not e.get("passed") and not e.get("accepted")]
    report = {"rows": entries,
              "passed": sum(1 for e in entries if e.get("passed")),
              "failed": sum(1 for e in failing if not e.get("missing")),
              "missing": sum(1 for e in failing if e.get("missing")),
              "accepted": sum(1 for e in entries if e.get("accepted")),
              "warnings": sum(1 for e in entries if e.get("passed") and e.get("warning")),
              "errors": sum(1 for e in entries if "error" in e)}
    (out / "report.json").write_text(json.dumps(report, indent=1, sort_keys=True) + "\n")
    if junit:
        write_junit(junit, "sparsemorph.regress", [_junit_case(e, out, root) for e in entries],
                    time.monotonic() - start)
    if html:
        import sparsemorph
        sparsemorph.write_compare_report(f"sparsemorph.regress: {len(entries)} rows", [_page_row(e, out, root) for e in entries],
                                         str(html))
    return report


def _outcome(entry):
    if "error" in entry:
        return "error"
    if entry.get("accepted"):
        return "accepted"
    if entry.get("missing"):
        return "missing"
    if entry.get("passed"):
        return "warning" if entry.get("warning") else "passed"
    return "failed"


def _page_row(entry, out, root):
    """A report entry as a row of the page (sparsemorph.write_compare_report)."""
    golden = pathlib.Path(entry["golden"])
    row = {"name": str(golden.relative_to(root.resolve())) if _inside(golden, root) else str(golden),
           "asset": entry["asset"], "pose": json.dumps(entry["pose"]["weights"]) + "".join(
               f", {k} {json.dumps(v)}" for k, v in entry["pose"].items() if k not in ("weights", "method")),
           "method": entry["pose"]["method"], "outcome": _outcome(entry),
           "summary": entry.get("error") or entry.get("summary", "")}
    for key in ("mean_error", "max_error", "failing_pixels", "pixels", "threshold"):
        if key in entry:
            row[key] = entry[key]
    for key in ("actual", "expected", "diff"):
        if key in entry:
            row[key] = str(pathlib.Path(out) / entry[key])
    if row["outcome"] in ("passed", "warning") and golden.exists():
        row["thumbnail"] = str(golden)
    return row


def _junit_case(entry, out, root):
    """A report entry as a JUnit test case: named by its golden (under the goldens' root where it lies there)."""
    golden = pathlib.Path(entry["golden"])
    name = str(golden.relative_to(root.resolve())) if _inside(golden, root) else str(golden)
    case = {"name": name, "classname": "regress." + pathlib.Path(entry["asset"]).stem,
            "attachments": [str((out / entry[k]).resolve()) for k in ("actual", "expected", "diff") if k in entry]}
    if "error" in entry:
        case["error"] = entry["error"]
    elif entry.get("accepted"):
        case["warning"] = f"accepted: the render was written as {golden}"
    elif entry.get("warning"):
        case["warning"] = entry["summary"]
    elif not entry.get("passed"):
        case["failure"] = f"{entry['summary']}\nrow {entry['row']}: {entry['asset']}, pose {json.dumps(entry['pose'])}"
    return case


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m sparsemorph.regress", description=__doc__.split("\n\n")[0])
    p.add_argument("manifest")
    p.add_argument("--out", required=True)
    p.add_argument("--scheduler", help="a running Dask scheduler's address; none: a local cluster")
    p.add_argument("--connect-timeout", type=_positive_seconds, default=10.0,
                   help="seconds to wait for --scheduler to answer (10)")
    p.add_argument("--workers", type=_at_least_one, help="local worker processes (2); not with --scheduler")
    p.add_argument("--accept", action="store_true",
                   help="write each failing (or missing) row's render as its golden, under --goldens only")
    p.add_argument("--goldens", help="the folder --accept may write in (default: the manifest's)")
    p.add_argument("--junit", help="also write JUnit XML here (a testcase per row)")
    p.add_argument("--html", action="store_true", help="also write DIR/report.html, the page to look at")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.goldens and not a.accept:
        p.error("--goldens is where --accept writes: give --accept with it")
    if a.scheduler and a.workers is not None:
        p.error("--workers starts a local cluster; with --scheduler the cluster's own workers render")
    client = None
    try:
        rows = read_manifest(a.manifest)  # checked before anything waits on the network
        if a.scheduler:
            client = connect("regress", a.scheduler, a.connect_timeout)
            if client is None:
                return 1
        report = run(rows, a.out, client=client, workers=a.workers or 2, quiet=a.quiet, accept=a.accept,
                     goldens=a.goldens or pathlib.Path(a.manifest).parent, junit=a.junit,
                     html=pathlib.Path(a.out) / "report.html" if a.html else None)
    except (ValueError, FileNotFoundError) as e:
        print(f"regress: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("regress: stopped by SIGINT", file=sys.stderr)
        return 130
    finally:
        if client is not None:
            client.close()
    accepted = f", {report['accepted']} accepted (their goldens rewritten)" if report["accepted"] else ""
    missing = f", {report['missing']} without a golden (--accept creates them)" if report["missing"] else ""
    missing += f", {report['warnings']} of the passes with a warning" if report["warnings"] else ""
    print(f"regress: {report['passed']} passed, {report['failed']} failed{missing}{accepted}, {report['errors']} could "
          f"not be rendered (see {a.out}/report.json)")
    return 0 if report["failed"] == 0 and report["missing"] == 0 and report["errors"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
