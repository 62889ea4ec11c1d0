#!/usr/bin/python3
"""Turns morphbench --json output into PNG charts (Debian's python3-matplotlib).

    python3 benchmarks/plot_results.py RESULTS.json [MORE.json ...] --out DIR

Writes, for what the files hold:
  DIR/frame_vs_active.png   frame time per method against active targets (a --sweep active=...)
  DIR/cost_vs_active.png    morph cost (frame - none's frame) against active targets
  DIR/frame_vs_density.png  frame time per method against target density (a --sweep density=...)
  DIR/cost_vs_density.png   morph cost against target density
  DIR/cost_by_workload.png  morph cost per method for every workload (always)
and prints the files it wrote.
"""
import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")  # headless
import matplotlib.pyplot as plt  # noqa: E402

MARKERS = "os^dvP*Xh<>"


def methods_of(records):
    """The methods in the order morphbench measured them (its registry's order), none first."""
    names = []
    for r in records:
        if r["method"] not in names:
            names.append(r["method"])
    return sorted(names, key=lambda m: m != "none")


def style(method, methods):
    """none dotted black; every other method its own colour and marker, by its place in the run."""
    if method == "none":
        return "k:"
    i = [m for m in methods if m != "none"].index(method)
    return f"C{i % 10}{MARKERS[i % len(MARKERS)]}-"


def load(paths):
    records, device = [], ""
    for path in paths:
        try:
            with open(path) as f:
                root = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            sys.exit(f"plot_results: {path}: {e}")
        if "records" not in root:
            sys.exit(f"plot_results: {path}: no 'records' (not morphbench --json output)")
        records += [r for r in root["records"] if not r.get("skipped")]
        device = device or root.get("device", "")
    return records, device


def sweep(records, key):
    """Records of workloads named '... KEY=VALUE' (morphbench --sweep), by method."""
    out = {}
    for r in records:
        name = r["workload"]
        if f" {key}=" not in name:
            continue
        x = r["active"] if key == "active" else r["density"] * 100.0
        out.setdefault(r["method"], []).append((x, r["frame_ms_median"], r["morph_cost_ms"]))
    return {m: sorted(v) for m, v in out.items()}


def line_chart(series, column, xlabel, ylabel, title, path):
    fig, ax = plt.subplots(figsize=(7, 4.5))
    methods = sorted(series, key=lambda m: m != "none")
    for method in methods:
        if column == 2 and method == "none":
            continue
        xs = [p[0] for p in series[method]]
        ys = [p[column] for p in series[method]]
        ax.plot(xs, ys, style(method, methods), label=method)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def bar_chart(records, device, path):
    workloads = []
    for r in records:
        if r["workload"] not in workloads:
            workloads.append(r["workload"])
    methods = [m for m in methods_of(records) if m != "none"]
    fig, ax = plt.subplots(figsize=(max(6, 1.4 * len(workloads) + 2), 4.5))
    width = 0.8 / max(len(methods), 1)
    for i, method in enumerate(methods):
        costs = []
        for w in workloads:
            match = [r for r in records if r["workload"] == w and r["method"] == method]
            costs.append(max(match[0]["morph_cost_ms"], 0.0) if match else 0.0)
        ax.bar([k + i * width for k in range(len(workloads))], costs, width, label=method, color=style(method, methods)[:2])
    ax.set_xticks([k + width * (len(methods) - 1) / 2 for k in range(len(workloads))])
    ax.set_xticklabels(workloads, rotation=20, ha="right")
    ax.set_ylabel("morph cost, ms (frame - none's frame)")
    ax.set_title(f"morph cost per workload\n{device}")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("json", nargs="+", help="morphbench --json files")
    parser.add_argument("--out", required=True, help="directory for the PNG files")
    args = parser.parse_args()
    records, device = load(args.json)
    if not records:
        sys.exit("plot_results: the files hold no measured records")
    os.makedirs(args.out, exist_ok=True)
    written = []
    for key, xlabel in (("active", "active targets"), ("density", "target density, % of vertices")):
        series = sweep(records, key)
        if not series:
            continue
        written.append(line_chart(series, 1, xlabel, "frame time, ms (median)", f"frame time vs {xlabel}\n{device}",
                                  os.path.join(args.out, f"frame_vs_{key}.png")))
        written.append(line_chart(series, 2, xlabel, "morph cost, ms (frame - none's frame)",
                                  f"morph cost vs {xlabel}\n{device}", os.path.join(args.out, f"cost_vs_{key}.png")))
    written.append(bar_chart(records, device, os.path.join(args.out, "cost_by_workload.png")))
    for path in written:
        print(path)


if __name__ == "__main__":
    main()
