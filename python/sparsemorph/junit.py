"""JUnit XML for CI services (GitLab, Jenkins, GitHub's test reporters): one <testcase> per
regression row, its failure's message with the figures, the report's images as paths (Jenkins'
[[ATTACHMENT|path]] lines in <system-out>)."""
import pathlib
import xml.etree.ElementTree as ET


def write_junit(path, suite, cases, seconds=0.0):
    """cases: dicts with "name", "classname", and "failure" or "error" (a message) where the case did
    not pass, "warning" (a message) where it passed with one, "attachments" (paths). Written
    beside and renamed, so a reader never sees half a file."""
    failures = sum(1 for c in cases if "failure" in c)
    errors = sum(1 for c in cases if "error" in c)
    root = ET.Element("testsuites", tests=str(len(cases)), failures=str(failures), errors=str(errors))
    suite_element = ET.SubElement(root, "testsuite", name=suite, tests=str(len(cases)), failures=str(failures),
                                  errors=str(errors), skipped="0", time=f"{seconds:.3f}")
    for c in cases:
        case = ET.SubElement(suite_element, "testcase", name=c["name"], classname=c["classname"], time="0")
        for kind in ("failure", "error"):
            if kind in c:
                ET.SubElement(case, kind, message=c[kind].splitlines()[0][:500]).text = c[kind]
        lines = [f"[[ATTACHMENT|{a}]]" for a in c.get("attachments", [])]
        if "warning" in c:
            lines.insert(0, f"WARNING: {c['warning']}")
        if lines:
            ET.SubElement(case, "system-out").text = "\n".join(lines)
    path = pathlib.Path(path)
    partial = path.with_name(path.name + ".partial")
    ET.ElementTree(root).write(partial, encoding="utf-8", xml_declaration=True)
    partial.replace(path)
