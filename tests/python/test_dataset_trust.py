"""Datasets you can trust: a cluster started as users start one (a scheduler and workers of their
own, each with Dask's default thread count) renders every row, also when a worker is killed; a
resume renders again exactly the rows whose inputs changed; the camera holds still; bad input is
refused before any work, each with its own message; SIGTERM leaves a manifest a rerun resumes."""
import csv
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import sparsemorph
from sparsemorph import dataset
from conftest import HEAD, SAMPLES, read_png

distributed = pytest.importorskip("distributed")
PYTHON = sys.executable


def write_poses(path, names, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        w.writerows(rows)
    return path


@pytest.fixture(scope="module")
def head():
    return sparsemorph.load(str(HEAD))


@pytest.fixture(scope="module")
def poses(head, tmp_path_factory):
    """40 poses of 3 active targets, weights with three decimals as a person types them."""
    rng = np.random.default_rng(11)
    rows = []
    for _ in range(40):
        row = np.zeros(len(head.target_names))
        row[rng.choice(row.size, 3, replace=False)] = np.round(rng.uniform(-0.5, 1.5, 3), 3)
        rows.append([repr(float(x)) for x in row])
    return write_poses(tmp_path_factory.mktemp("poses") / "poses.csv", head.target_names, rows)


def own_cluster(tmp_path, workers=2):
    """A scheduler and `workers` workers started as their own processes, as a user starts them
    (`dask scheduler`, `dask worker ADDRESS`: Dask's default thread count, one per core)."""
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([PYTHON, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(file)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    for _ in range(200):
        if file.is_file() and file.stat().st_size:
            break
        time.sleep(0.1)
    address = json.loads(file.read_text())["address"]
    threads = [] if (os.cpu_count() or 1) >= 2 else ["--nthreads", "2"]  # several threads a worker, whatever the core count
    for _ in range(workers):
        procs.append(subprocess.Popen([PYTHON, "-m", "distributed.cli.dask_worker", address, "--no-dashboard",
                                       "--no-nanny", *threads], env=env, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL))
    return address, procs


def stop(procs):
    for p in procs:
        p.kill()
        p.wait()


def test_a_cluster_of_its_own_with_default_threads_renders_every_row_and_survives_a_killed_worker(head, poses, device,
                                                                                                     tmp_path):
    address, procs = own_cluster(tmp_path)
    try:
        client = distributed.Client(address, timeout=30)
        client.wait_for_workers(2, timeout=60)
        assert max(client.nthreads().values()) >= 2, "the workers are meant to have several threads"
        killed = []

        def kill_one(done, total):
            if not killed and done < total:
                procs[1].kill()
                killed.append(done)

        out = tmp_path / "set"
        counts = dataset.render_poses(str(HEAD), str(poses), out, size=(48, 48), client=client, batch=2, quiet=True,
                                      on_progress=kill_one)
        client.close()
    finally:
        stop(procs)
    assert killed, "the run ended before a worker could be killed"
    assert (counts["rendered"], counts["failed"]) == (40, 0)
    rows, _ = dataset.load_manifest(out)
    assert [e["row"] for e in rows] == list(range(40))
    renderer = sparsemorph.Renderer(device, 48, 48)
    for e, pose in zip(rows[::7], dataset.read_poses(poses)[::7]):
        assert np.array_equal(read_png(out / e["file"]), renderer.render(head, pose).image), e["row"]


def test_the_cli_on_a_scheduler_counts_rendered_rows_and_refuses_workers(poses, tmp_path):
    address, procs = own_cluster(tmp_path, workers=1)
    try:
        cmd = [PYTHON, "-m", "sparsemorph.dataset", str(HEAD), "--poses", str(poses), "--out", str(tmp_path / "cli"),
               "--size", "32x32", "--scheduler", address, "--connect-timeout", "30"]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        assert "dataset: 40 rendered, 0 already there, 0 failed" in r.stdout
        assert "dataset: 40 rendered, 0 failed of 40 rows" in r.stderr
        r = subprocess.run(cmd + ["--workers", "5"], capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and "with --scheduler the cluster's own workers render" in r.stderr
    finally:
        stop(procs)


def test_a_resume_renders_again_what_changed_and_says_why(head, poses, tmp_path):
    rows = dataset.read_poses(poses)[:6]
    path = write_poses(tmp_path / "p.csv", head.target_names, [[repr(r[n]) for n in head.target_names] for r in rows])
    out = tmp_path / "set"
    run = lambda **kw: dataset.render_poses(str(HEAD), str(path), out, size=kw.pop("size", (32, 32)), workers=1,
                                            quiet=True, **kw)  # noqa: E731
    assert run()["rendered"] == 6
    assert run()["skipped"] == 6
    # A row's pose changed: that row alone, and why.
    text = path.read_text().splitlines()
    cells = text[3].split(",")
    cells[head.target_names.index("jawOpen")] = "0.9"
    text[3] = ",".join(cells)
    path.write_text("\n".join(text) + "\n")
    c = run()
    assert (c["rendered"], c["redone"], c["skipped"], c["why"]) == (1, 1, 5, {"its pose changed": 1})
    assert dataset.load_manifest(out)[1][2, head.target_names.index("jawOpen")] == 0.9
    # The size, --depth, the method: every row, as a change of settings.
    for kw in ({"size": (40, 32)}, {"size": (40, 32), "depth": True}, {"size": (40, 32), "depth": True,
                                                                        "method": "dense-compute"}):
        c = run(**kw)
        assert (c["redone"], c["why"]) == (6, {"the settings changed": 6}), kw
    assert run(size=(40, 32), depth=True, method="dense-compute")["skipped"] == 6
    assert run(size=(40, 32), depth=True, method="dense-compute", force=True)["why"] == {"--force": 6}
    # One manifest line a row, sorted, after every resume; weights as the CSV gave them.
    lines = (out / "manifest.jsonl").read_text().splitlines()
    assert [json.loads(line)["row"] for line in lines] == list(range(6))
    assert "0.9," in lines[2] or "0.9}" in lines[2]
    entries, weights = dataset.load_manifest(out)
    assert weights.shape == (6, len(head.target_names))
    expected = [[float(x) for x in line.split(",")] for line in path.read_text().splitlines()[1:]]
    assert np.array_equal(weights, np.array(expected))
    assert json.loads((out / "dataset.json").read_text())["target_names"] == list(head.target_names)
    # Fewer rows in the CSV: the manifest holds only the CSV's rows.
    path.write_text("\n".join(path.read_text().splitlines()[:4]) + "\n")
    run(size=(40, 32), depth=True, method="dense-compute")
    assert len((out / "manifest.jsonl").read_text().splitlines()) == 3


def test_the_asset_digest_follows_a_gltf_buffer(tmp_path):
    (tmp_path / "a.gltf").write_text(json.dumps({"buffers": [{"uri": "a.bin", "byteLength": 4}]}))
    (tmp_path / "a.bin").write_bytes(b"\0\0\0\0")
    before = dataset._asset_digest(tmp_path / "a.gltf")
    (tmp_path / "a.bin").write_bytes(b"\0\0\0\1")
    assert dataset._asset_digest(tmp_path / "a.gltf") != before


def eye(view):
    return np.linalg.inv(view)[:3, 3]


def test_the_camera_holds_still_unless_asked_and_faces_the_model(head, device):
    renderer = sparsemorph.Renderer(device, 96, 96)
    rest = renderer.camera_matrices(head, {})
    jaw = renderer.camera_matrices(head, {"jawOpen": 1.0})
    assert np.array_equal(rest[0], jaw[0]) and np.array_equal(rest[1], jaw[1])
    assert not np.allclose(renderer.camera_matrices(head, {"jawOpen": 1.0}, frame="pose")[0], rest[0])
    # At rest the head's silhouette moves only where the mesh does: the mask areas agree within 2%,
    # where the pose's own framing shrinks the head by more (13,750 against 11,745 px at 256x256).
    area = lambda **kw: int(renderer.render(head, kw.pop("w", {}), mask=True, **kw).mask.sum())  # noqa: E731
    neutral, opened = area(), area(w={"jawOpen": 1.0})
    assert abs(opened - neutral) <= 0.02 * neutral
    assert area(w={"jawOpen": 1.0}, frame="pose") < 0.95 * neutral
    # Aimed at a point: it projects to the image's centre. At a mesh by name: that mesh framed.
    view, projection = renderer.camera_matrices(head, {}, look_at=(0.0, 0.1, 0.0))
    clip = projection @ view @ np.array([0.0, 0.1, 0.0, 1.0])
    assert np.allclose(clip[:2] / clip[3], 0.0, atol=1e-5)
    assert np.array_equal(renderer.render(head, look_at="head").image, renderer.render(head).image)
    with pytest.raises(ValueError, match="no drawn node or mesh named 'nose'"):
        renderer.render(head, look_at="nose")
    # glTF models face +Z, the default camera sees them from the front.
    assert eye(rest[0])[2] > 0
    godette = SAMPLES / "Godette_VRM/Godette_vrm_v4.vrm"
    if not godette.is_file():
        pytest.skip(f"{godette} is absent")
    vrm0 = sparsemorph.load(str(godette))  # a VRM 0.x avatar faces -Z: yaw 0 still sees its face
    assert eye(renderer.camera_matrices(vrm0)[0])[2] < 0
    assert eye(renderer.camera_matrices(vrm0, camera=(180, 0))[0])[2] > 0


def test_an_animation_is_framed_once_over_its_whole_span(device):
    walker = SAMPLES / "CesiumMan/glTF-Binary/CesiumMan.glb"
    if not walker.is_file():
        pytest.skip(f"{walker} is absent")
    man = sparsemorph.load(str(walker))
    renderer = sparsemorph.Renderer(device, 64, 64)
    views = [renderer.camera_matrices(man, time=t)[0] for t in (0.0, 0.5, 1.3)]
    assert all(np.array_equal(v, views[0]) for v in views)
    assert not np.allclose(renderer.camera_matrices(man, time=0.5, frame="pose")[0],
                           renderer.camera_matrices(man, time=1.3, frame="pose")[0])


def cli(*args, timeout=120):
    r = subprocess.run([PYTHON, "-m", "sparsemorph.dataset", *map(str, args)], capture_output=True, text=True,
                       timeout=timeout)
    return r.returncode, r.stdout + r.stderr


def test_bad_input_is_refused_before_any_work_each_with_its_own_message(head, tmp_path):
    out = tmp_path / "out"
    made = []

    def csv_with(text):  # a CSV file of its own for each case
        made.append(tmp_path / f"p{len(made)}.csv")
        made[-1].write_text(text)
        return made[-1]

    good = csv_with("jawOpen,eyeBlinkLeft\n0.5,0\n")
    cases = [
        (["--poses", csv_with("jawOpn,eyeBlinkLeft,mouthSmilLeft\n1,0,0\n")],
         "2 column(s) name no target of", "'jawOpn' (did you mean 'jawOpen'?), 'mouthSmilLeft' (did you mean "
                                          "'mouthSmileLeft'?)"),
        (["--poses", csv_with("_neutral,jawOpen\n0,1\n")], "'_neutral' (MediaPipe's: give --convention mediapipe)", ""),
        (["--poses", csv_with(",jawOpen\n0,1\n")], "p3.csv:1: column 1 has no name", ""),
        (["--poses", csv_with("jawOpen,jawOpen\n0,1\n")], "p4.csv:1: columns 1 and 2 are both 'jawOpen'", ""),
        (["--poses", good, "--method", "sparce"], "unknown method 'sparce' (did you mean 'sparse'?)", ""),
        (["--poses", good, "--size", "256"], "--size: takes WxH (e.g. 256x256), not '256'", ""),
        (["--poses", good, "--size", "0x0"], "--size: takes WxH with each side 1 to 16384, not '0x0'", ""),
        (["--poses", good, "--workers", "0"], "--workers: takes a whole number of at least 1, not 0", ""),
        (["--poses", good, "--batch", "0"], "--batch: takes a whole number of at least 1, not 0", ""),
        (["--poses", good, "--camera", "0,0,0,500"], "FOV is in (0, 180) degrees", ""),
        (["--poses", good, "--convention", "blender"], "--convention: invalid choice", ""),
        (["--poses", good, "--frame", "moving"], "--frame: invalid choice", ""),
    ]
    for args, first, second in cases:
        code, text = cli(HEAD, "--out", out, *args)
        assert code == 2, (args, text)
        assert first in text and second in text, (args, text)
        assert "Traceback" not in text, text
    # Two spellings of one target are two columns for it: refused rather than one silently winning.
    code, text = cli(HEAD, "--out", out, "--poses", csv_with("jawOpen,JawOpen\n0,1\n"))
    assert code == 2 and "columns 'jawOpen' and 'JawOpen' both name target 'jawOpen'" in text, text
    code, text = cli(tmp_path / "absent.glb", "--out", out, "--poses", good)
    assert code == 2 and "absent.glb: no such file" in text
    (tmp_path / "file").write_text("")
    code, text = cli(HEAD, "--out", tmp_path / "file", "--poses", good)
    assert code == 2 and "--out names a file" in text
    assert not out.exists(), "nothing is written before the input is known good"
    # A scheduler that does not answer: one line, exit 1, after the stated timeout.
    code, text = cli(HEAD, "--out", out, "--poses", good, "--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "2")
    assert code == 1 and "no Dask scheduler answered at tcp://127.0.0.1:9 within 2 s" in text, text
    assert len(text.strip().splitlines()) == 1, text
    # MediaPipe's own columns pass with its convention, _neutral ignored.
    code, text = cli(HEAD, "--out", out, "--poses", csv_with("_neutral,jawOpen\n0.3,1\n"), "--convention", "mediapipe",
                     "--size", "16x16", "--workers", "1", "--quiet")
    assert code == 0, text
    assert dataset.load_manifest(out)[0][0]["weights"] == {"jawOpen": 1.0}


def test_sigterm_stops_cleanly_and_the_rerun_goes_on(poses, tmp_path):
    out = tmp_path / "set"
    cmd = [PYTHON, "-m", "sparsemorph.dataset", str(HEAD), "--poses", str(poses), "--out", str(out), "--size",
           "32x32", "--workers", "1", "--batch", "1"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in p.stderr:  # the first finished row
        if " rendered, " in line:
            break
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, err
    assert "stopped by SIGTERM" in err and "Traceback" not in err, err
    done = [json.loads(line)["row"] for line in (out / "manifest.jsonl").read_text().splitlines()]
    assert done == sorted(done) and 0 < len(done) < 40
    r = subprocess.run(cmd + ["--quiet"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert f"{40 - len(done)} rendered, {len(done)} already there" in r.stdout


def test_the_python_api_says_type_or_value(head, device):
    renderer = sparsemorph.Renderer(device, 32, 32)
    for call, error, message in [
        (lambda: renderer.render(head, {"jawOpen": "0.5"}), TypeError, "expected a number, not str"),
        (lambda: renderer.render(head, {"jawOpen": 1e30}), ValueError, "past the bound of |w| <= 1e6"),
        (lambda: renderer.render(head, {1: 0.5}), TypeError, "expected a str, not int"),
        (lambda: renderer.render(head, "jawOpen"), TypeError, "expected a dict of target names"),
        (lambda: renderer.render(head, time="1"), TypeError, "time: expected a number"),
        # The values are the library's rule (checkCamera, as morphrender's --camera), with its message.
        (lambda: renderer.render(head, camera=(0, 0, 0, 0)), ValueError, "the field of view in (0, 180) degrees; not yaw 0, pitch 0, distance 0, fov 0"),
        (lambda: renderer.render(head, camera=(0, 0, 0, 500)), ValueError, "fov 500"),
        (lambda: renderer.render(head, camera=(0, 0, -1)), ValueError, "distance 0 (frame) or more"),
        (lambda: renderer.camera_matrices(head, camera=(0, 0, -1)), ValueError, "distance -1"),
        (lambda: renderer.render(head, camera="front"), TypeError, "camera: expected"),
        (lambda: renderer.render(head, frame="moving"), ValueError, "frame must be 'rest'"),
        (lambda: renderer.render("head.glb"), TypeError, "expected a sparsemorph.Asset"),
        (lambda: sparsemorph.Renderer(device, -5, 10), ValueError, "width must be 0 to 4294967295, not -5"),
        (lambda: sparsemorph.Renderer(device, 0, 10), ValueError, "render size 0x10: each side 1 or more"),
        (lambda: sparsemorph.Renderer(device, 8, 8, shading="flat"), ValueError, "shading takes lit, normals or heat, not 'flat'"),
        (lambda: sparsemorph.Renderer(device, "a"), TypeError, "width: expected an int, not str"),
        (lambda: sparsemorph.Renderer(device, 8, 8, samples=3), ValueError, "MSAA samples must be 1, 2, 4 or 8, not 3"),
        (lambda: sparsemorph.Renderer("gpu"), TypeError, "expected a sparsemorph.Device"),
        (lambda: sparsemorph.Device("no such gpu"), ValueError, "no Vulkan device's name contains 'no such gpu'"),
    ]:
        with pytest.raises(error) as raised:
            call()
        assert message in str(raised.value), (message, str(raised.value))
        assert "incompatible function arguments" not in str(raised.value)
    # render takes the spellings weights_from takes.
    expected = renderer.render(head, {"jawOpen": 1.0, "eyeBlinkLeft": 1.0}).image
    assert np.array_equal(renderer.render(head, {"JawOpen": 1.0, "eye_blink_L": 1.0}).image, expected)
    assert np.array_equal(renderer.render(head, sparsemorph.weights_from({"JawOpen": 1, "eyeBlink.L": 1}, head)).image,
                          expected)
    assert sparsemorph.__version__ and "sparse" in sparsemorph.METHODS and "auto" in sparsemorph.METHODS


def test_a_regress_manifest_is_checked_before_any_work(tmp_path):
    from sparsemorph import regress
    golden = tmp_path / "g.png"
    golden.write_bytes(b"")
    for row, message in [
        ({"asset": str(HEAD), "golden": "g.png", "size": "256x256"},
         ':1: "size" must be [W, H], two whole numbers 1 to 16384, not "256x256"'),
        ({"asset": str(HEAD), "golden": "g.png", "weight": {"jawOpen": 1}},
         ':1: unknown key "weight" (did you mean "weights"?)'),
        ({"asset": str(HEAD), "golden": "g.png", "weights": {"jawOpen": "1"}}, ':1: "weights" must be'),
        ({"asset": str(HEAD), "golden": "g.png", "method": "sparce"}, ':1: unknown method "sparce"'),
        ({"asset": str(HEAD), "golden": "g.png", "threshold": 2.5}, ':1: "threshold" must be a number in (0, 1]'),
        ({"asset": str(HEAD)}, ':1: a row needs "asset" and "golden"'),
    ]:
        manifest = tmp_path / "m.jsonl"
        manifest.write_text(json.dumps(row) + "\n")
        r = subprocess.run([PYTHON, "-m", "sparsemorph.regress", str(manifest), "--out", str(tmp_path / "report")],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 2, r.stderr
        assert "m.jsonl" + message in r.stderr and "Traceback" not in r.stderr, r.stderr
    with pytest.raises(ValueError, match=r'row 0: unknown key "camra"'):
        regress.run([{"asset": str(HEAD), "golden": str(golden), "camra": [0, 0]}], tmp_path / "report")


def test_morphrender_frames_as_python_does(head, device, tmp_path):
    from conftest import morphrender
    renderer = sparsemorph.Renderer(device, 64, 64)
    for args, kw in [([], {}), (["--frame", "pose"], {"frame": "pose"}), (["--look-at", "0,0.1,0"],
                                                                           {"look_at": (0, 0.1, 0)})]:
        code, text = morphrender(HEAD, "--weight", "jawOpen=1", "--size", "64x64", *args, "--out", tmp_path / "a.png")
        assert code == 0, text
        assert np.array_equal(read_png(tmp_path / "a.png"), renderer.render(head, {"jawOpen": 1.0}, **kw).image), args
    code, text = morphrender(HEAD, "--frame", "moving", "--out", tmp_path / "b.png")
    assert code == 2 and "--frame takes rest or pose, not 'moving'" in text
    code, text = morphrender(HEAD, "--look-at", "nose", "--out", tmp_path / "b.png")
    assert code == 2 and "no drawn node or mesh named 'nose'" in text  # a bad request, as an unknown target
    code, text = morphrender(HEAD, "--camera", "0,0,0,0", "--out", tmp_path / "b.png")
    assert code == 2 and "the field of view in (0, 180)" in text
