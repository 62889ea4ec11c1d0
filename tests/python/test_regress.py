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
