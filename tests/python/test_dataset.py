"""The dataset tool on a local Dask cluster: 64 poses on 2 worker processes give the bytes one
process gives; a rerun renders nothing; a worker killed mid-run loses nothing and renders nothing
twice; a bad row is reported and the run goes on."""
import csv
import hashlib
import json
import os
import pathlib
import signal

import numpy as np
import pytest

import sparsemorph
from sparsemorph import dataset
from conftest import HEAD, read_png

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def poses(tmp_path_factory):
    head = sparsemorph.load(str(HEAD))
    rng = np.random.default_rng(7)
    path = tmp_path_factory.mktemp("poses") / "poses.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(head.target_names)
        for _ in range(64):
            row = np.zeros(len(head.target_names))
            row[rng.choice(row.size, 4, replace=False)] = rng.uniform(-0.5, 1.5, 4)
            w.writerow([f"{x:.4f}" for x in row])
    return path


@pytest.fixture(scope="module")
def expected(poses, device, tmp_path_factory):
    """Each row's sha256 rendered in this process, one by one."""
    head = sparsemorph.load(str(HEAD))
    renderer = sparsemorph.Renderer(device, 64, 64)
    out = tmp_path_factory.mktemp("alone")
    return [dataset.write_png(out / f"{i}.png", renderer.render(head, sparsemorph.weights_from(p, head)).image)
            for i, p in enumerate(dataset.read_poses(poses))]


def manifest(out):
    return [json.loads(line) for line in (out / "manifest.jsonl").read_text().splitlines()]


def counted(counts):
    """The row counts of a render_poses result, without its reasons."""
    return {k: counts[k] for k in ("rendered", "skipped", "failed")}


@pytest.fixture
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_two_workers_give_one_process_bytes_and_a_rerun_renders_nothing(poses, expected, client, tmp_path):
    out = tmp_path / "set"
    assert counted(dataset.render_poses(str(HEAD), str(poses), out, size=(64, 64), client=client, batch=4, quiet=True)) == {
        "rendered": 64, "skipped": 0, "failed": 0}
    entries = sorted(manifest(out), key=lambda e: e["row"])
    assert [e["row"] for e in entries] == list(range(64))
    assert [e["sha256"] for e in entries] == expected
    for e in entries:
        assert hashlib.sha256((out / e["file"]).read_bytes()).hexdigest() == e["sha256"]
    stamps = {f: (out / f).stat().st_mtime_ns for f in os.listdir(out)}
    assert counted(dataset.render_poses(str(HEAD), str(poses), out, size=(64, 64), client=client, quiet=True)) == {
        "rendered": 0, "skipped": 64, "failed": 0}
    written = ("manifest.jsonl", "dataset.json")  # what every run writes again
    assert {f: (out / f).stat().st_mtime_ns for f in os.listdir(out) if f not in written} == {
        f: t for f, t in stamps.items() if f not in written}
    # A file changed since is rendered again, alone.
    (out / "000005.png").write_bytes(b"not a png")
    assert dataset.render_poses(str(HEAD), str(poses), out, size=(64, 64), client=client, quiet=True)["rendered"] == 1


def test_a_killed_worker_loses_nothing_and_renders_nothing_twice(poses, expected, client, tmp_path):
    pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(done, total):
        if not killed and done < total:
            os.kill(pids[0], signal.SIGKILL)
            killed.append(done)

    out = tmp_path / "set"
    counts = dataset.render_poses(str(HEAD), str(poses), out, size=(64, 64), client=client, batch=2, quiet=True,
                                  on_progress=kill_one)
    assert killed, "the run ended before a worker could be killed"
    assert counted(counts) == {"rendered": 64, "skipped": 0, "failed": 0}
    entries = sorted(manifest(out), key=lambda e: e["row"])
    assert [e["row"] for e in entries] == list(range(64)), "each row once"
    assert [e["sha256"] for e in entries] == expected


def test_a_bad_row_is_reported_and_the_run_goes_on(client, tmp_path, capsys):
    path = tmp_path / "poses.csv"
    path.write_text("timeCode,blendShapes.JawOpen,blendShapes.EyeBlinkLeft\n0,0.5,0\n0.033,nan,1\n0.066,0,1\n")
    out = tmp_path / "set"
    counts = dataset.render_poses(str(HEAD), str(path), out, size=(32, 32), client=client, batch=1)
    assert counted(counts) == {"rendered": 2, "skipped": 0, "failed": 1}
    bad = [e for e in manifest(out) if "error" in e]
    assert len(bad) == 1 and bad[0]["row"] == 1 and "not finite" in bad[0]["error"]
    assert "dataset: 2 rendered, 1 failed of 3 rows" in capsys.readouterr().err
    with pytest.raises(ValueError, match=r"short.csv:2: 2 values for 3 columns"):
        (tmp_path / "short.csv").write_text("a,b,c\n1,2\n")
        dataset.read_poses(tmp_path / "short.csv")


def test_depth_masks_and_a_camera_come_with_their_matrices_and_resume_by_file(poses, device, client, tmp_path):
    out = tmp_path / "set"
    rows = dataset.read_poses(poses)[:6]
    camera = (30.0, 5.0)
    assert counted(dataset.render_poses(str(HEAD), rows, out, size=(48, 40), client=client, batch=4, quiet=True,
                                        camera=camera, depth=True, mask=True)) == {"rendered": 6, "skipped": 0, "failed": 0}
    head = sparsemorph.load(str(HEAD))
    renderer = sparsemorph.Renderer(device, 48, 40)
    for e in sorted(manifest(out), key=lambda e: e["row"]):
        weights = sparsemorph.weights_from(rows[e["row"]], head)
        r = renderer.render(head, weights, camera=camera, depth=True, mask=True)
        assert np.array_equal(read_png(out / e["file"]), r.image)
        assert np.array_equal(np.load(out / e["depth_file"]), r.depth)
        assert np.array_equal(read_png(out / e["mask_file"]), r.mask.astype(np.uint8) * 255)
        view, projection = renderer.camera_matrices(head, weights, camera=camera)
        assert np.allclose(e["view"], view) and np.allclose(e["projection"], projection)
    assert dataset.render_poses(str(HEAD), rows, out, size=(48, 40), client=client, quiet=True, camera=camera,
                                depth=True, mask=True)["skipped"] == 6
    (out / "000002.depth.npy").unlink()  # a row missing one of its files is rendered again, alone
    assert dataset.render_poses(str(HEAD), rows, out, size=(48, 40), client=client, quiet=True, camera=camera,
                                depth=True, mask=True)["rendered"] == 1
    with pytest.raises(SystemExit) as usage:
        dataset.main([str(HEAD), "--poses", str(poses), "--out", str(out), "--camera", "1,2,x"])
    assert usage.value.code == 2


def test_camera_and_time_columns_pose_each_row(device, client, tmp_path):
    path = tmp_path / "turntable.csv"
    path.write_text("jawOpen,camera.yaw,camera.distance\n1,0,0\n0.5,90,0.9\n0,180,0\n")
    out = tmp_path / "turntable"
    assert dataset.render_poses(str(HEAD), str(path), out, size=(40, 40), client=client, quiet=True,
                                camera=(0, 12))["rendered"] == 3
    head = sparsemorph.load(str(HEAD))
    renderer = sparsemorph.Renderer(device, 40, 40)
    entries = sorted(manifest(out), key=lambda e: e["row"])
    cameras = [(0, 12, 0, 30), (90, 12, 0.9, 30), (180, 12, 0, 30)]
    for e, jaw, camera in zip(entries, (1.0, 0.5, 0.0), cameras):
        assert e["camera"] == list(camera)
        assert np.array_equal(read_png(out / e["file"]), renderer.render(head, {"jawOpen": jaw}, camera=camera).image)
    samples = pathlib.Path(os.environ.get("SPARSEMORPH_GLTF_SAMPLES", ""))
    walker = samples / "CesiumMan/glTF-Binary/CesiumMan.glb"
    if not walker.is_file():
        pytest.skip(f"{walker} is absent")
    path.write_text("time\n0\n0.5\n1.0\n")
    out = tmp_path / "walk"
    assert dataset.render_poses(str(walker), str(path), out, size=(40, 40), client=client, quiet=True)["rendered"] == 3
    man = sparsemorph.load(str(walker))
    for e in sorted(manifest(out), key=lambda e: e["row"]):
        assert np.array_equal(read_png(out / e["file"]), renderer.render(man, time=e["time"]).image), e
