"""Images per second from Python (the sparsemorph module): the bundled head rendered in a loop at
256x256 and 512x512, the same poses by render_batch (one evaluation and one submission for up to
batch_frames images), and the dataset tool on a local Dask cluster of 1 and 2 worker processes.
Medians of 3 rounds, render and render_batch interleaved in each round, with the CPU model.
Usage (from the build tree):
    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_bench.py [--poses 64] [--frames 20]
"""
import argparse
import csv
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

HEAD = str(pathlib.Path(__file__).resolve().parents[1] / "assets" / "head" / "head.glb")


def cpu_model():
    out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    return next((l.split(":", 1)[1].strip() for l in out.splitlines() if l.startswith("Model name")), "unknown")


def random_poses(head, count, seed=3):
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(count):
        w = np.zeros(len(head.target_names))
        w[rng.choice(w.size, 7, replace=False)] = rng.uniform(0.0, 1.0, 7)
        rows.append(w)
    return rows


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--poses", type=int, default=64)
    p.add_argument("--frames", type=int, default=20)
    a = p.parse_args()
    head = sparsemorph.load(HEAD)
    poses = random_poses(head, max(a.poses, a.frames))
    device = sparsemorph.Device()
    print(f"python benchmark on {device.name}, lscpu: {cpu_model()}; medians of 3 rounds")
    for size in (256, 512):
        renderer = sparsemorph.Renderer(device, size, size)
        frames = np.stack(poses[:a.frames])
        renderer.render(head, poses[0])  # pipelines and textures
        renderer.render_batch(head, frames)
        loop, batch = [], []
        for _ in range(3):
            start = time.perf_counter()
            for w in frames:
                renderer.render(head, w)
            loop.append(a.frames / (time.perf_counter() - start))
            start = time.perf_counter()
            renderer.render_batch(head, frames)
            batch.append(a.frames / (time.perf_counter() - start))
        print(f"render loop {size}x{size}: {statistics.median(loop):.1f} images/s ({a.frames} images)")
        print(f"render_batch {size}x{size}: {statistics.median(batch):.1f} images/s ({a.frames} images, "
              f"{renderer.batch_frames} to a submission); ratio {statistics.median(batch) / statistics.median(loop):.2f}x")
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "poses.csv"
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(head.target_names)
            w.writerows([[f"{x:.4f}" for x in row] for row in poses[:a.poses]])
        for workers in (1, 2):
            rates = []
            for _ in range(3):
                out = pathlib.Path(tmp) / "out"
                shutil.rmtree(out, ignore_errors=True)
                start = time.perf_counter()
                dataset.render_poses(HEAD, str(path), out, size=(256, 256), workers=workers, quiet=True)
                rates.append(a.poses / (time.perf_counter() - start))
            print(f"dataset 256x256, {workers} worker(s): {statistics.median(rates):.1f} images/s "
                  f"({a.poses} poses, cluster start included)")


if __name__ == "__main__":
    sys.exit(main())
