"""The Python module against the tools: its images are morphrender's bytes, its poses
--export-obj's numbers; the naming conventions map; bad input raises with the library's message
and leaves the renderer usable."""
import numpy as np
import pytest

import sparsemorph
from conftest import HEAD, ROOT, SAMPLES, morphrender, need_samples, read_png


def rendered_by_morphrender(tmp_path, asset_args, *args):
    out = tmp_path / "morphrender.png"
    code, output = morphrender(*asset_args, *args, "--out", out)
    assert code == 0, output
    return read_png(out)


@pytest.mark.parametrize("case", ["head", "sample", "obj_set", "skinned"])
def test_render_equals_morphrender_bytes(case, device, tmp_path):
    if case == "head":
        asset_args, kwargs, args = [HEAD], {"weights": {"jawOpen": 1.0, "eyeBlinkLeft": 0.5}}, [
            "--weight", "jawOpen=1", "--weight", "eyeBlinkLeft=0.5"]
    elif case == "sample":
        need_samples()
        asset_args, kwargs, args = [SAMPLES / "AnimatedMorphCube/glTF/AnimatedMorphCube.gltf"], {"time": 0.7}, ["--time", "0.7"]
    elif case == "obj_set":
        asset_args, kwargs, args = [ROOT / "assets/head/head.obj", "--targets", ROOT / "assets/head/targets"], {
            "weights": {"mouthSmileLeft": 1.0}}, ["--weight", "mouthSmileLeft=1"]
    else:
        need_samples()
        asset_args, kwargs, args = [SAMPLES / "CesiumMan/glTF-Binary/CesiumMan.glb"], {"time": 0.5}, ["--time", "0.5"]
    targets = [str(asset_args[2])] if len(asset_args) > 1 else None
    asset = sparsemorph.load(str(asset_args[0]), targets)
    # Both with the default method: the first exact one the device (or its profile) takes.
    image = sparsemorph.Renderer(device, width=96, height=80).render(asset, camera=(30, 10), **kwargs).image
    assert image.shape == (80, 96, 4) and image.dtype == np.uint8
    expected = rendered_by_morphrender(tmp_path, asset_args, *args, "--size", "96x80", "--camera", "30,10")
    assert np.array_equal(image, expected), f"{np.count_nonzero(image != expected)} bytes differ"


def read_obj_vertices(path):
    v, vn = [], []
    for line in open(path):
        if line.startswith("v "):
            v.append([float(x) for x in line.split()[1:4]])
        elif line.startswith("vn "):
            vn.append([float(x) for x in line.split()[1:4]])
    return np.asarray(v, np.float32), np.asarray(vn, np.float32)


@pytest.mark.parametrize("case", ["head", "skinned"])
def test_pose_equals_export_obj(case, device, tmp_path):
    if case == "head":
        path, kwargs, args = HEAD, {"weights": {"jawOpen": 0.8}}, ["--weight", "jawOpen=0.8"]
    else:
        need_samples()
        path, kwargs, args = SAMPLES / "CesiumMan/glTF-Binary/CesiumMan.glb", {"time": 0.5}, ["--time", "0.5"]
    posed = sparsemorph.load(str(path)).pose(device=device, **kwargs)
    code, output = morphrender(path, *args, "--export-obj", tmp_path / "pose.obj")
    assert code == 0, output
    v, vn = read_obj_vertices(tmp_path / "pose.obj")
    positions = np.concatenate([p for p, _ in posed])
    normals = np.concatenate([n for _, n in posed])
    assert positions.dtype == np.float32 and positions.shape == v.shape
    assert np.array_equal(positions, v)  # %.9g: a float32 read back exactly
    assert np.array_equal(normals, vn)


def test_paths_may_be_pathlib_and_a_target_set_one_directory(device):
    head = sparsemorph.load(HEAD)  # a pathlib.Path
    assert head.path == str(HEAD) and head.vertex_count > 0
    by_dir = sparsemorph.load(ROOT / "assets/head/head.obj", ROOT / "assets/head/targets")
    by_list = sparsemorph.load(str(ROOT / "assets/head/head.obj"), [str(ROOT / "assets/head/targets")])
    assert by_dir.target_names == by_list.target_names and len(by_dir.target_names) > 0


def test_weights_by_array_equal_weights_by_name(device):
    head = sparsemorph.load(str(HEAD))
    assert len(head.target_names) == 52 and head.vertex_count == 25773 and head.animations == ["loop"]
    array = np.zeros(52, np.float32)
    array[head.target_names.index("jawOpen")] = 1.0
    renderer = sparsemorph.Renderer(device, width=64, height=64)
    assert np.array_equal(renderer.render(head, array).image, renderer.render(head, {"jawOpen": 1.0}).image)
    assert np.array_equal(renderer.render(head, time=1.0, animation=0).image, renderer.render(head, time=1.0, animation="loop").image)


def test_naming_conventions_map_onto_the_targets():
    head = sparsemorph.load(str(HEAD))
    names = head.target_names
    # ARKit by name, in the asset's own spelling or another.
    w = sparsemorph.weights_from({"jawOpen": 0.5, "EyeBlink_L": 1.0, "mouth_smile.R": 0.25}, head, "arkit")
    assert w[names.index("jawOpen")] == 0.5
    assert w[names.index("eyeBlinkLeft")] == 1.0
    assert w[names.index("mouthSmileRight")] == 0.25
    assert np.count_nonzero(w) == 3
    # MediaPipe: 52 scores by position, the first (_neutral) ignored, tongueOut absent.
    scores = np.zeros(52)
    scores[0] = 0.9
    scores[sparsemorph.MEDIAPIPE_NAMES.index("browInnerUp")] = 0.7
    scores[sparsemorph.MEDIAPIPE_NAMES.index("noseSneerRight")] = 0.3
    w = sparsemorph.weights_from(scores.tolist(), head, "mediapipe")
    assert sparsemorph.MEDIAPIPE_NAMES[1:4] == ["browDownLeft", "browDownRight", "browInnerUp"]
    assert "tongueOut" not in sparsemorph.MEDIAPIPE_NAMES and len(sparsemorph.MEDIAPIPE_NAMES) == 52
    assert w[names.index("browInnerUp")] == pytest.approx(0.7) and w[names.index("noseSneerRight")] == pytest.approx(0.3)
    assert np.count_nonzero(w) == 2
    # Audio2Face: PascalCase, from its CSV.
    assert sparsemorph.weights_from({"JawOpen": 1.0, "TongueOut": 0.5}, head, "audio2face")[names.index("tongueOut")] == 0.5


def test_audio2face_csv(tmp_path):
    csv = tmp_path / "a2f.csv"
    csv.write_text("timeCode,blendShapes.JawOpen,blendShapes.EyeBlinkLeft\n0.0,0.1,0\n0.033,0.4,1\n")
    times, frames = sparsemorph.read_audio2face_csv(str(csv))
    assert times.tolist() == [0.0, 0.033]
    assert frames[1] == {"JawOpen": 0.4, "EyeBlinkLeft": 1.0}
    head = sparsemorph.load(str(HEAD))
    assert sparsemorph.weights_from(frames[1], head, "audio2face")[head.target_names.index("eyeBlinkLeft")] == 1.0
    (tmp_path / "bad.csv").write_text("time,JawOpen\n0,1\n")
    with pytest.raises(ValueError, match="no timeCode column"):
        sparsemorph.read_audio2face_csv(str(tmp_path / "bad.csv"))
    # One reader for every CSV: the dataset's poses of the same file are these frames, and both
    # refuse what it refuses, naming the file and line.
    from sparsemorph import dataset
    assert dataset.read_poses(csv, "audio2face") == frames
    (tmp_path / "short.csv").write_text("timeCode,blendShapes.JawOpen\n0,1\n0.033\n")
    for read in (sparsemorph.read_audio2face_csv, dataset.read_poses):
        with pytest.raises(ValueError, match=r"short.csv:3: 1 values for 2 columns"):
            read(tmp_path / "short.csv")
        with pytest.raises(FileNotFoundError, match=r"absent.csv: cannot open the file \(no such file\)"):
            read(tmp_path / "absent.csv")


def test_bad_input_raises_with_the_librarys_message_and_the_renderer_goes_on(device, tmp_path):
    head = sparsemorph.load(str(HEAD))
    renderer = sparsemorph.Renderer(device, width=48, height=48)
    before = renderer.render(head).image
    with pytest.raises(ValueError, match=r"no target named 'jawOpn'; did you mean 'jawOpen'\?"):
        renderer.render(head, {"jawOpn": 1.0})
    with pytest.raises(ValueError, match="expected a dict of target names or 52 values"):
        renderer.render(head, np.zeros(51))
    with pytest.raises(ValueError, match="the value of 'jawOpen' is not finite"):
        renderer.render(head, {"jawOpen": float("nan")})
    with pytest.raises(ValueError, match=r"is not finite"):
        renderer.render(head, np.full(52, np.inf, np.float32))
    with pytest.raises(ValueError, match="no animation named 'walk'"):
        renderer.render(head, time=0.5, animation="walk")
    with pytest.raises(FileNotFoundError, match=r"absent.glb: cannot open the file \(no such file\)") as missing:
        sparsemorph.load(str(tmp_path / "absent.glb"))
    assert missing.value.filename == str(tmp_path / "absent.glb") and missing.value.errno == 2
    with pytest.raises(FileNotFoundError, match="gone.png"):
        sparsemorph.compare(before, tmp_path / "gone.png")
    broken = tmp_path / "broken.gltf"
    broken.write_text("{ nope")
    with pytest.raises(ValueError, match="broken.gltf: not a valid glTF file"):
        sparsemorph.load(str(broken))
    with pytest.raises(ValueError, match="no target for Smirk"):
        sparsemorph.weights_from({"Smirk": 1.0}, head)
    with pytest.raises(ValueError, match="unknown method 'magic'"):
        sparsemorph.Renderer(device, method="magic")
    with pytest.raises(ValueError, match="camera: expected"):
        renderer.render(head, camera=(1,))
    assert np.array_equal(renderer.render(head).image, before)


def test_compare_follows_morphrenders_rule(device, tmp_path):
    head = sparsemorph.load(str(HEAD))
    renderer = sparsemorph.Renderer(device, width=64, height=64)
    base, open_ = renderer.render(head).image, renderer.render(head, {"jawOpen": 1.0}).image
    same = sparsemorph.compare(base, base)
    assert same and same.passed and same.failing_pixels == 0 and same.pixels == 64 * 64
    result = sparsemorph.compare(open_, base)
    assert not result and not result.passed and result.failing_pixels > 0 and "fail" in result.summary.lower()
    assert repr(result).startswith("<sparsemorph.Comparison FAILED: ")
    assert result.as_dict() == {"passed": False, "mean_error": result.mean_error, "max_error": result.max_error,
                                "failing_pixels": result.failing_pixels, "pixels": 64 * 64,
                                "summary": result.summary, "warning": False, "warning_pixels": 0}
    # The threshold and the failing fraction are keyword-only: loose enough, the jaw passes.
    assert sparsemorph.compare(open_, base, threshold=1.0)
    warned = sparsemorph.compare(open_, base, threshold=1.0, warn_threshold=0.01)
    assert warned and warned.warning and warned.warning_pixels > 0 and "WARNING" in warned.summary
    assert repr(warned).startswith("<sparsemorph.Comparison passed with a warning: ")
    assert not sparsemorph.compare(open_, base, threshold=1.0).warning
    with pytest.raises(TypeError):
        sparsemorph.compare(open_, base, 1.0)
    code, output = morphrender(HEAD, "--size", "64x64", "--out", tmp_path / "golden.png")
    assert code == 0, output
    # One rule, one set of figures: Python's array against the file morphrender wrote, as the CLI
    # compares its own render with it.
    same_file = sparsemorph.compare(base, str(tmp_path / "golden.png"))
    assert same_file and same_file.max_error == 0 and same_file.mean_error == 0
    code, output = morphrender(HEAD, "--size", "64x64", "--compare", tmp_path / "golden.png")
    assert code == 0 and "max error 0.00000" in output, output
    with pytest.raises(ValueError, match="the threshold is per channel on the 0..1 scale"):
        sparsemorph.compare(base, base, threshold=2.5)
    # One difference image: Python's is the one morphrender --report writes for the same pair.
    code, output = morphrender(HEAD, "--size", "64x64", "--weight", "jawOpen=1", "--compare", tmp_path / "golden.png",
                               "--report", tmp_path / "report")
    assert code == 1, output
    written = read_png(next((tmp_path / "report").glob("*golden.diff.png")))
    assert np.array_equal(sparsemorph.difference(open_, read_png(tmp_path / "golden.png")), written)
    assert sparsemorph.difference(base, base)[..., :3].max() == 0 and (written[..., 3] == 255).all()
    with pytest.raises(ValueError, match="the fail fraction is the share of pixels"):
        sparsemorph.compare(base, base, fail_fraction=5)


def test_the_readme_example_runs_as_written(monkeypatch):
    """README.md's Python example (the indented block from `import sparsemorph`), run as is."""
    lines, inside = [], False
    for line in (ROOT / "README.md").read_text().splitlines():
        if line == "    import sparsemorph":
            inside = True
        if inside:
            if not line.startswith("    "):
                break
            lines.append(line[4:])
    assert lines, "README.md has no Python example"
    monkeypatch.chdir(ROOT)
    scope = {}
    exec(compile("\n".join(lines), "README.md", "exec"), scope)
    assert scope["image"].shape == (256, 256, 4)
    batch = scope["batch"]
    assert batch.image.shape == (2, 256, 256, 4) and np.array_equal(batch.image[0], scope["image"])
    assert batch.depth.shape == (2, 256, 256) and batch.mask is None
    assert scope["weights"][scope["head"].target_names.index("jawOpen")] == pytest.approx(0.8)


def test_the_validation_layer_watches_the_session_device_under_ctest(device):
    """ctest sets SPARSEMORPH_VALIDATION=1: every test on `device` then fails on a validation
    message (conftest.validation_is_clean)."""
    import os
    assert device.validation == (os.environ.get("SPARSEMORPH_VALIDATION") == "1")
    assert device.validation_messages == []


def test_threads_share_no_renderer_and_are_told_so(device):
    """A Device drawn on from two threads at once refuses the second call, saying why (its queue
    takes one thread at a time); a Device and Renderer per thread draw what one thread draws."""
    import threading
    head = sparsemorph.load(str(HEAD))
    shared = sparsemorph.Renderer(device, 48, 48)
    errors, images = [], []

    def draw(renderer, out):
        for _ in range(12):
            try:
                out.append(renderer.render(head, {"jawOpen": 0.5}).image)
            except RuntimeError as e:
                errors.append(str(e))

    threads = [threading.Thread(target=draw, args=(shared, images)) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors, "two threads on one Renderer were never told"
    assert all("give each thread its own Device and Renderer" in e for e in errors)
    expected = sparsemorph.Renderer(device, 48, 48).render(head, {"jawOpen": 0.5}).image
    assert all(np.array_equal(i, expected) for i in images)
    own = [[], []]
    threads = [threading.Thread(target=draw, args=(sparsemorph.Renderer(sparsemorph.Device(), 48, 48), own[k]))
               for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(own[0]) == len(own[1]) == 12 and all(np.array_equal(i, expected) for i in own[0] + own[1])


def test_device_and_renderer_close_with_with_and_say_so_after(tmp_path):
    """`with Device() as d, Renderer(d) as r:` releases the GPU objects at the block's end; a call
    on either afterwards is a RuntimeError saying it was closed; closing a device closes its
    renderers first; reprs say what each is."""
    head = sparsemorph.load(str(HEAD))
    assert repr(head).startswith("<sparsemorph.Asset '") and "52 targets" in repr(head)
    with sparsemorph.Device() as device, sparsemorph.Renderer(device, 32, 24) as renderer:
        assert renderer.render(head).image.shape == (24, 32, 4)
        assert "32x24 default" in repr(renderer) and repr(device).startswith("<sparsemorph.Device '")
    assert renderer.closed and device.closed and repr(renderer) == "<sparsemorph.Renderer (closed)>"
    with pytest.raises(RuntimeError, match="this Renderer was closed"):
        renderer.render(head)
    with pytest.raises(RuntimeError, match="this Device was closed"):
        sparsemorph.Renderer(device)
    with pytest.raises(RuntimeError, match="this Device was closed"):
        head.pose(device=device)
    other = sparsemorph.Device()
    kept = sparsemorph.Renderer(other, 16, 16)
    other.close()
    assert kept.closed
    kept.close()  # twice: harmless
