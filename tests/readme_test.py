"""The README a newcomer reads: at most 200 lines, no issue numbers, no path outside the
repository; its consumer CMakeLists and example are the files in examples/evaluate/ (which the
install_and_consume test builds and runs), block for block, so what is copied builds as written
(the files' leading comment lines are not shown); and every relative link in README.md and docs/
points at a file that exists, and at a heading of it where it names one."""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1])
readme = (root / "README.md").read_text()
errors = []

if readme.count("\n") > 200:
    errors.append(f"README.md: {readme.count(chr(10))} lines, at most 200")
for n, line in enumerate(readme.splitlines(), 1):
    if re.search(r"\bissues? \d", line):
        errors.append(f"README.md:{n}: names an issue number")
    if re.search(r"(^|[\s(`])\.\./", line):
        errors.append(f"README.md:{n}: a path outside the repository")


def block(lang):
    found = re.findall(r"```" + lang + r"\n(.*?)```", readme, re.S)
    if len(found) != 1:
        errors.append(f"README.md: expected one ```{lang} block, found {len(found)}")
        return None
    return found[0]


def body(path, comment):
    lines = path.read_text().splitlines(keepends=True)
    while lines and lines[0].startswith(comment):
        lines.pop(0)
    return "".join(lines)


for lang, name, comment in (("cmake", "CMakeLists.txt", "#"), ("cpp", "main.cpp", "//")):
    path = root / "examples" / "evaluate" / name
    shown = block(lang)
    if shown is not None and shown != body(path, comment):
        errors.append(f"README.md: its ```{lang} block differs from examples/evaluate/{name}")


def anchors(md):
    """GitHub's heading anchors: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"```.*?```", "", md.read_text(), flags=re.S)
    out = set()
    for h in re.findall(r"^#+ (.*)$", text, re.M):
        out.add(re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-"))
    return out


for md in [root / "README.md", *sorted((root / "docs").glob("*.md"))]:
    text = re.sub(r"```.*?```", "", md.read_text(), flags=re.S)
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"[a-z]+://", target):
            continue
        file, _, anchor = target.partition("#")
        dest = (md.parent / file).resolve() if file else md
        if not dest.exists():
            errors.append(f"{md.relative_to(root)}: link to {target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            errors.append(f"{md.relative_to(root)}: link to {target}: no such heading")

print("\n".join(errors) if errors else "README.md and docs/: fine")
sys.exit(1 if errors else 0)
