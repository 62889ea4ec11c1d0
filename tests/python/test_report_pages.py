"""The regression report pages in a real browser: headless Chromium (Debian's `chromium`) opens
regress's report.html and morphrender's --report page from file://, offline; the DOM it built
shows the counts, every image loaded at its natural size, and the golden/actual toggle showing
the golden, or the actual with #show=actual. The pages name nothing outside themselves."""
import json
import re
import shutil
import subprocess

import pytest

from sparsemorph import regress
from conftest import HEAD, morphrender

distributed = pytest.importorskip("distributed")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def dom(page, tmp_path, fragment=""):
    """The page's DOM after its scripts ran, as headless Chromium saw it."""
    if not CHROMIUM:
        pytest.skip("no chromium (packages.txt installs Debian's): the page is not opened in a browser")
    r = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                        f"--user-data-dir={tmp_path / 'chromium-profile'}", "--virtual-time-budget=5000", "--dump-dom",
                        page.resolve().as_uri() + fragment], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "</html>" in r.stdout, r.stderr[-2000:]
    return r.stdout


def images(html):
    return re.findall(r"<img [^>]*>", html)


def attribute(tag, name):
    m = re.search(rf'\b{name}="([^"]*)"', tag)
    return m.group(1) if m else None


def check_self_contained(html):
    assert not re.search(r'<(link|script)[^>]*\b(src|href)=', html), "the page loads something from outside"
    for tag in images(html):
        assert attribute(tag, "src").startswith("data:image/png;base64,"), tag[:120]
        # loaded, at its natural size (the script notes it once the image decoded)
        assert attribute(tag, "data-natural-width") == attribute(tag, "data-width"), tag[-200:]
        assert attribute(tag, "data-natural-height") == attribute(tag, "data-height"), tag[-200:]


def test_the_regression_page_shows_the_counts_the_images_and_the_toggle(tmp_path):
    code, output = morphrender(HEAD, "--size", "48x40", "--out", tmp_path / "base.png")
    assert code == 0, output
    rows = [{"asset": str(HEAD), "golden": "base.png", "size": [48, 40]},
            {"asset": str(HEAD), "golden": "base.png", "size": [48, 40], "weights": {"jawOpen": 1.0}},
            {"asset": str(HEAD), "golden": "base.png", "size": [48, 40], "weights": {"jawOpen": 0.4},
             "threshold": 1.0, "warn_threshold": 0.01},
            {"asset": str(HEAD), "golden": "none.png", "size": [48, 40]}]
    manifest = tmp_path / "m.jsonl"
    manifest.write_text("".join(json.dumps(r) + "\n" for r in rows))
    out = tmp_path / "report"
    assert regress.main([str(manifest), "--out", str(out), "--workers", "1", "--quiet", "--html"]) == 1
    page = out / "report.html"
    html = dom(page, tmp_path)
    counts = re.search(r'<p id="counts"[^>]*>', html).group(0)
    assert (attribute(counts, "data-passed"), attribute(counts, "data-warning"), attribute(counts, "data-failed"),
            attribute(counts, "data-missing")) == ("1", "1", "1", "1")
    assert "1 failed" in html and "1 missing" in html and "of 4 rows" in html
    failing = re.findall(r'<article class="row (\w+)"', html)
    assert failing == ["failed", "missing"]
    assert '"jawOpen": 1.0' in html  # the failing row's pose
    check_self_contained(html)
    assert len(images(html)) == 3 + 2 + 2 + 1  # golden, actual, diff, the toggle's two; missing: actual; 2 thumbnails
    stacks = re.findall(r'<div class="stack"[^>]*>', html)
    assert [attribute(s, "data-showing") for s in stacks] == ["expected"]
    flipped = dom(page, tmp_path, "#show=actual")
    assert [attribute(s, "data-showing") for s in re.findall(r'<div class="stack"[^>]*>', flipped)] == ["actual"]


def test_morphrenders_report_page_opens_in_the_browser(tmp_path):
    code, output = morphrender(HEAD, "--size", "48x40", "--out", tmp_path / "base.png")
    assert code == 0, output
    code, output = morphrender(HEAD, "--size", "48x40", "--weight", "jawOpen=1", "--compare", tmp_path / "base.png",
                               "--report", tmp_path / "report")
    assert code == 1 and "the report page is" in output, output
    pages = list((tmp_path / "report").glob("*_base.html"))  # named by the golden's path
    assert len(pages) == 1, pages
    html = dom(pages[0], tmp_path, "#show=actual")
    assert 'data-failed="1"' in html and "jawOpen=1" in html
    check_self_contained(html)
    assert [attribute(s, "data-showing") for s in re.findall(r'<div class="stack"[^>]*>', html)] == ["actual"]


def test_the_benchmark_page_charts_every_method_with_its_ratio_and_the_base_beside(tmp_path):
    import os
    morphbench = os.environ.get("SPARSEMORPH_MORPHBENCH", "")
    if not morphbench:
        pytest.skip("morphbench is not built (SPARSEMORPH_BUILD_BENCHMARKS=OFF)")
    quick = ["--procedural", "vertices=1500,targets=8,density=0.2,active=3", "--procedural",
             "vertices=800,targets=4,density=0.5,active=2", "--methods", "none,cpu,dense-attribute,sparse",
             "--no-auto", "--quiet", "--frames", "8", "--warmup", "1", "--size", "32x32"]
    run = lambda *a: subprocess.run([morphbench, *quick, *map(str, a)], capture_output=True, text=True, timeout=300)  # noqa: E731
    r = run("--json", tmp_path / "base.json", "--html", tmp_path / "run.html")
    assert r.returncode == 0, r.stdout + r.stderr
    html = dom(tmp_path / "run.html", tmp_path)
    check_self_contained(html)
    charts = re.findall(r'<figure class="workload" data-workload="([^"]+)"', html)
    assert len(charts) == 2 and len(re.findall(r"<svg", html)) == 2
    bars = re.findall(r'<rect class="([^"]+)" data-method="([^"]+)"', html)
    assert sorted(m for _, m in bars) == sorted(["cpu", "dense-attribute", "sparse"] * 2)
    assert all("baseline" in c for c, m in bars if m == "dense-attribute")
    assert len(re.findall(r"ms baseline</text>", html)) == 2
    # cpu and sparse carry their ratio to dense-attribute, where both medians are above 0 (on so
    # small a workload a method can cost less than the floor's noise, and then there is no ratio).
    for chart in html.split('<figure class="workload"')[1:]:
        values = re.findall(r'<text class="value"[^>]*>(-?[0-9.]+) ms(, [0-9.]+x| baseline)?</text>', chart)
        assert len(values) == 3, values
        baseline = [float(v) for v, suffix in values if suffix == " baseline"]
        assert len(baseline) == 1, values
        for v, suffix in values:
            if suffix != " baseline":
                assert bool(suffix) == (float(v) > 0 and baseline[0] > 0), values
    assert "AMD" in html or "model name" not in html  # the machine line (lscpu's model name)
    # Against a base: its bars beside the new run's, marked.
    r = run("--compare", tmp_path / "base.json", "--html", tmp_path / "compared.html")
    assert r.returncode == 0, r.stdout + r.stderr
    compared = dom(tmp_path / "compared.html", tmp_path)
    assert len(re.findall(r'class="bar[^"]* base-run"', compared)) == 6
    assert len(re.findall(r'class="bar[^"]* new-run"', compared)) == 6
    assert "compared with" in compared
