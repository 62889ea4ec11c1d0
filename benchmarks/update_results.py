#!/usr/bin/env python3
"""Refreshes the tables of benchmarks/RESULTS.md from the raw output run_all.sh writes.

Each table in RESULTS.md follows a marker line
    <!-- table: results/head.txt head -->
naming the run's output file and the workload (the name after "== " in that file). The fenced
block after the marker is replaced by that workload's lines as morphbench printed them, less the
column legend. Prose is left alone: figures quoted in it must be updated by hand.
"""
import pathlib
import re
import sys

LEGEND = ("morph: GPU timestamps", "of (frame - none", "deltas / cost", "wall clock, submit to fence")


def workload_lines(text, name):
    """The lines of workload `name` in one morphbench output, without the indentation."""
    out, inside = [], False
    for line in text.splitlines():
        if line.startswith("== "):
            inside = line.startswith("== " + name + ":")
            continue
        if inside and line.strip() and not any(line.strip().startswith(l) for l in LEGEND):
            out.append(line[3:] if line.startswith("   ") else line)
    return out


def main():
    root = pathlib.Path(__file__).resolve().parent
    results = root / "RESULTS.md"
    text = results.read_text()
    marker = re.compile(r"<!-- table: (\S+) (\S+) -->\n```\n.*?```", re.S)

    def replace(m):
        source, name = m.group(1), m.group(2)
        lines = workload_lines((root / source).read_text(), name)
        if not lines:
            sys.exit(f"update_results: {source} has no workload '{name}'")
        return f"<!-- table: {source} {name} -->\n```\n" + "\n".join(lines) + "\n```"

    new, count = marker.subn(replace, text)
    results.write_text(new)
    print(f"update_results: {count} tables refreshed in {results}")


if __name__ == "__main__":
    main()
