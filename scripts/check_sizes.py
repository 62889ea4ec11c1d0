#!/usr/bin/env python3
"""Reports source files over 500 lines and functions over 80 lines (docs/ARCHITECTURE.md, "Size"): the
C++ and GLSL of the library, the tools, the tests and the Python binding.

Functions are found with Universal Ctags (`ctags --fields=+ne`), which gives each definition's
first and last line. Generated sources (build folders) and the asset generator's data are not
scanned. Exit status 1 when anything is over its limit.
"""
import json
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
FOLDERS = ["engine", "apps", "benchmarks", "tests", "shaders", "python", "assets/generator"]
SUFFIXES = {".cpp", ".h", ".comp", ".vert", ".frag", ".glsl"}
MAX_FILE_LINES = 500
MAX_FUNCTION_LINES = 80


def sources():
    for folder in FOLDERS:
        for path in sorted((ROOT / folder).rglob("*")):
            if path.suffix in SUFFIXES and path.is_file():
                yield path


def functions(path):
    out = subprocess.run(
        ["ctags", "--output-format=json", "--fields=+ne", "--kinds-C++=f", "--language-force=C++", "-f", "-", str(path)],
        capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        tag = json.loads(line)
        if tag.get("_type") == "tag" and "end" in tag:
            yield tag["name"], tag["line"], tag["end"]


def main():
    problems = []
    for path in sources():
        rel = path.relative_to(ROOT)
        lines = path.read_text(errors="replace").count("\n")
        if lines > MAX_FILE_LINES:
            problems.append(f"{rel}: {lines} lines (at most {MAX_FILE_LINES})")
        if path.suffix in {".cpp", ".h"}:
            for name, first, last in functions(path):
                if last - first + 1 > MAX_FUNCTION_LINES:
                    problems.append(f"{rel}:{first}: {name} is {last - first + 1} lines (at most {MAX_FUNCTION_LINES})")
    for p in problems:
        print(p)
    print(f"check_sizes: {len(problems)} over the limits")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
