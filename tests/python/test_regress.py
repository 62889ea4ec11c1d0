"""The regression tool on a local Dask cluster: rows whose goldens morphrender wrote pass, a row
whose golden is another pose fails with its render and a difference image, a row that cannot be
rendered is reported, and the counts and exit code say so."""
import json

import pytest

from sparsemorph import regress
from conftest import HEAD, morphrender, read_png

distributed = pytest.importorskip("distributed")


def test_goldens_pass_a_changed_pose_fails_with_a_diff_and_errors_are_reported(tmp_path):
    for name, args in {"base": [], "open": ["--weight", "jawOpen=1"], "smile": ["--weight", "mouthSmileLeft=1"]}.items():
        code, output = morphrender(HEAD, "--size", "64x48", *args, "--out", tmp_path / f"{name}.png")
        assert code == 0, output
    rows = [
        {"asset": str(HEAD), "golden": "base.png", "size": [64, 48]},
        {"asset": str(HEAD), "golden": "open.png", "size": [64, 48], "weights": {"jawOpen": 1.0}},
        {"asset": str(HEAD), "golden": "smile.png", "size": [64, 48], "weights": {"mouthSmileLeft": 1.0}},
        {"asset": str(HEAD), "golden": "base.png", "size": [64, 48], "weights": {"jawOpen": 1.0}},
        {"asset": "absent.glb", "golden": "base.png"},
        {"asset": str(HEAD), "golden": "base.png", "weights": {"jawOpn": 1.0}},
    ]
    manifest = tmp_path / "manifest.jsonl"
    manifest.write_text("".join(json.dumps(r) + "\n" for r in rows))
    out = tmp_path / "report"
    assert regress.main([str(manifest), "--out", str(out), "--workers", "2", "--quiet"]) == 1
    report = json.loads((out / "report.json").read_text())
    assert (report["passed"], report["failed"], report["errors"]) == (3, 1, 2)
    entries = report["rows"]
    assert [e["row"] for e in entries] == list(range(6))
    assert all(entries[i]["passed"] for i in range(3))
    failed = entries[3]
    assert not failed["passed"] and failed["failing_pixels"] > 0
    assert read_png(out / failed["actual"]).shape == (48, 64, 4)
    assert read_png(out / failed["diff"]).max() > 0
    assert "absent.glb: cannot open the file (no such file)" in entries[4]["error"]
    assert "did you mean 'jawOpen'?" in entries[5]["error"]
    with pytest.raises(ValueError, match=r"manifest.jsonl:1: a row needs"):
        manifest.write_text('{"asset": "x.glb"}\n')
        regress.read_manifest(manifest)


def test_accept_makes_and_replaces_goldens_inside_the_root_only_and_junit_says_what_happened(tmp_path):
    """A missing golden is its own outcome; --accept writes the render as it (and over a failing
    one) only under the goldens' root, a rerun passes; the JUnit file has a testcase per row; the
    report carries the pose and the expected image beside actual and difference."""
    import xml.etree.ElementTree as ET
    goldens = tmp_path / "goldens"
    (goldens / "a").mkdir(parents=True)
    (goldens / "b").mkdir()
    code, output = morphrender(HEAD, "--size", "48x40", "--out", goldens / "a" / "ah.png")
    assert code == 0, output
    outside = tmp_path / "elsewhere.png"
    rows = [
        {"asset": str(HEAD), "golden": "a/ah.png", "size": [48, 40]},                                 # passes
        {"asset": str(HEAD), "golden": "b/ah.png", "size": [48, 40], "weights": {"jawOpen": 1.0}},   # missing
        {"asset": str(HEAD), "golden": "a/ah.png", "size": [48, 40], "weights": {"jawOpen": 0.7}},   # fails
        {"asset": str(HEAD), "golden": str(outside), "size": [48, 40]},                              # outside, missing
    ]
    manifest = goldens / "manifest.jsonl"
    manifest.write_text("".join(json.dumps(r) + "\n" for r in rows))
    out, junit = tmp_path / "report", tmp_path / "junit.xml"
    assert regress.main([str(manifest), "--out", str(out), "--workers", "1", "--quiet", "--junit", str(junit)]) == 1
    report = json.loads((out / "report.json").read_text())
    assert (report["passed"], report["failed"], report["missing"], report["accepted"]) == (1, 1, 2, 0)
    rows_out = report["rows"]
    assert rows_out[1]["missing"] and "--accept creates it" in rows_out[1]["summary"]
    assert rows_out[2]["pose"] == {"weights": {"jawOpen": 0.7}, "method": "sparse", "size": [48, 40]}
    expected = read_png(out / rows_out[2]["expected"])
    assert (expected == read_png(goldens / "a" / "ah.png")).all()  # the golden's pixels beside actual and diff
    assert {rows_out[2]["actual"], rows_out[2]["expected"], rows_out[2]["diff"]} == {
        "000002.actual.png", "000002.expected.png", "000002.diff.png"}
    suite = ET.parse(junit).getroot()
    assert suite.get("tests") == "4" and suite.get("failures") == "3" and suite.get("errors") == "0"
    cases = suite.findall(".//testcase")
    assert [c.get("name") for c in cases[:3]] == ["a/ah.png", "b/ah.png", "a/ah.png"]
    assert cases[0].find("failure") is None
    assert "MISSING" in cases[1].find("failure").get("message")
    assert "FAIL: mean error" in cases[2].find("failure").get("message")
    assert "jawOpen" in cases[2].find("failure").text
    assert f"[[ATTACHMENT|{(out / '000002.diff.png').resolve()}]]" in cases[2].find("system-out").text
    # --accept: the missing golden made, the failing one replaced, the one outside refused (an error).
    before = read_png(goldens / "a" / "ah.png")
    assert regress.main([str(manifest), "--out", str(out), "--workers", "1", "--quiet", "--accept"]) == 1
    report = json.loads((out / "report.json").read_text())
    assert (report["passed"], report["accepted"], report["errors"]) == (1, 2, 1)
    assert "outside" in report["rows"][3]["error"] and not outside.exists()
    assert (goldens / "b" / "ah.png").exists() and not (read_png(goldens / "a" / "ah.png") == before).all()
    # The outside row dropped, the rerun passes: what was accepted is what renders.
    manifest.write_text("".join(json.dumps(r) + "\n" for r in rows[1:3]))
    assert regress.main([str(manifest), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    link = goldens / "link"
    link.symlink_to(tmp_path)  # a link out of the root is outside too
    manifest.write_text(json.dumps({"asset": str(HEAD), "golden": "link/via.png", "size": [48, 40]}) + "\n")
    assert regress.main([str(manifest), "--out", str(out), "--workers", "1", "--quiet", "--accept"]) == 1
    assert "outside" in json.loads((out / "report.json").read_text())["rows"][0]["error"]
    assert not (tmp_path / "via.png").exists()


def test_a_row_within_its_failure_but_past_its_warning_passes_with_a_warning(tmp_path):
    import xml.etree.ElementTree as ET
    code, output = morphrender(HEAD, "--size", "48x40", "--out", tmp_path / "base.png")
    assert code == 0, output
    rows = [{"asset": str(HEAD), "golden": "base.png", "size": [48, 40], "weights": {"jawOpen": 0.5},
             "threshold": 1.0, "warn_threshold": 0.01},
            {"asset": str(HEAD), "golden": "base.png", "size": [48, 40], "threshold": 1.0, "warn_threshold": 0.01}]
    manifest = tmp_path / "m.jsonl"
    manifest.write_text("".join(json.dumps(r) + "\n" for r in rows))
    out, junit = tmp_path / "report", tmp_path / "j.xml"
    assert regress.main([str(manifest), "--out", str(out), "--workers", "1", "--quiet", "--junit", str(junit)]) == 0
    report = json.loads((out / "report.json").read_text())
    assert (report["passed"], report["warnings"], report["failed"]) == (2, 1, 0)
    assert report["rows"][0]["warning"] and report["rows"][0]["warning_pixels"] > 0
    assert not report["rows"][1]["warning"]
    cases = ET.parse(junit).getroot().findall(".//testcase")
    assert cases[0].find("failure") is None and "WARNING" in cases[0].find("system-out").text
    assert cases[1].find("system-out") is None
