"""Images per second of the dataset tool against a one-process render + PNG loop, and on a worker
of several threads: a Device and Renderer per thread (what the tool does) against one Device per
process behind a lock. Each round runs every case once, in turn; medians of the rounds, with the
CPU model. Cluster start-up is counted for the local cluster (a user waits for it), not for the
scheduler and worker started beforehand (a user's cluster is up already).
Usage (from the repository root, after a build):
    PYTHONPATH=build/python /usr/bin/python3 benchmarks/dataset_bench.py [--rows 1000] [--rounds 3]
"""
import argparse
import csv
import json
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import sparsemorph
from sparsemorph import dataset
from sparsemorph.png import write_png

HEAD = str(pathlib.Path(__file__).resolve().parents[1] / "assets" / "head" / "head.glb")


def cpu_model():
    out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    return next((l.split(":", 1)[1].strip() for l in out.splitlines() if l.startswith("Model name")), "unknown")


def write_poses(path, head, rows, seed=5):
    rng = np.random.default_rng(seed)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(head.target_names)
        for _ in range(rows):
            r = np.zeros(len(head.target_names))
            r[rng.choice(r.size, 7, replace=False)] = np.round(rng.uniform(0.0, 1.0, 7), 3)
            w.writerow(r.tolist())


def use_one_locked_device():
    """Run on each worker (client.run): one Device per process, every task behind one lock."""
    import threading
    import sparsemorph.dataset as ds
    lock, state, render_rows = threading.Lock(), {}, ds.render_rows

    def one_per_process(asset_path, size, method):
        if "device" not in state:
            state["device"] = sparsemorph.Device()
        key = (asset_path, tuple(size), method)
        if key not in state:
            state[key] = (sparsemorph.load(asset_path), sparsemorph.Renderer(state["device"], size[0], size[1], method=method))
        return state[key]

    def locked(*args, **kwargs):
        with lock:
            return render_rows(*args, **kwargs)

    ds._renderer, ds.render_rows = one_per_process, locked


def own_cluster(tmp):
    file = tmp / "scheduler.json"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--no-dashboard", "--scheduler-file", str(file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    while not (file.is_file() and file.stat().st_size):
        time.sleep(0.1)
    address = json.loads(file.read_text())["address"]
    procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--no-dashboard",
                                   "--nthreads", "2"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    return address, procs


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--rows", type=int, default=1000)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--size", type=int, default=256)
    a = p.parse_args()
    import distributed
    head = sparsemorph.load(HEAD)
    tmp = pathlib.Path(tempfile.mkdtemp())
    poses = tmp / "poses.csv"
    write_poses(poses, head, a.rows)
    rows = dataset.read_poses(poses)
    size = (a.size, a.size)
    renderer = sparsemorph.Renderer(sparsemorph.Device(), *size)
    address, procs = own_cluster(tmp)
    results = {k: [] for k in ("loop", "dataset 2 workers", "worker of 2 threads: Device per thread",
                               "worker of 2 threads: one Device, locked")}
    try:
        for r in range(a.rounds):
            out = tmp / f"loop{r}"
            out.mkdir()
            start = time.monotonic()
            for i, pose in enumerate(rows):
                write_png(out / f"{i:06d}.png", renderer.render(head, pose).image)
            results["loop"].append(a.rows / (time.monotonic() - start))
            start = time.monotonic()
            c = dataset.render_poses(HEAD, str(poses), tmp / f"local{r}", size=size, workers=2, quiet=True)
            assert c["rendered"] == a.rows, c
            results["dataset 2 workers"].append(a.rows / (time.monotonic() - start))
            for case in ("worker of 2 threads: Device per thread", "worker of 2 threads: one Device, locked"):
                client = distributed.Client(address)  # a fresh client: the worker's modules as imported
                client.wait_for_workers(1)
                client.restart()
                if "locked" in case:
                    client.run(use_one_locked_device)
                start = time.monotonic()
                c = dataset.render_poses(HEAD, str(poses), tmp / f"{case[-6:]}{r}", size=size, client=client, quiet=True)
                assert c["rendered"] == a.rows, c
                results[case].append(a.rows / (time.monotonic() - start))
                client.close()
            for d in tmp.iterdir():
                if d.is_dir():
                    shutil.rmtree(d)
    finally:
        for proc in procs:
            proc.kill()
    print(f"{a.rows} rows at {a.size}x{a.size}, medians of {a.rounds} interleaved rounds; lscpu: {cpu_model()}; "
          f"device: {renderer and sparsemorph.Device().name}")
    loop = statistics.median(results["loop"])
    for k, v in results.items():
        m = statistics.median(v)
        print(f"  {k:42s} {m:7.1f} images/s  ({m / loop:.2f}x the loop; rounds {', '.join(f'{x:.1f}' for x in v)})")


if __name__ == "__main__":
    main()
