"""render_batch against render, row by row (one evaluation for the batch, several submissions
when it is longer than batch_frames), and the depth and mask outputs."""
import numpy as np
import pytest

import sparsemorph
from conftest import HEAD, SAMPLES, need_samples


def head_rows(asset, count):
    """`count` poses of the head: a few targets each, at weights from -0.5 to 1."""
    rng = np.random.default_rng(7)
    weights = np.zeros((count, len(asset.target_names)), np.float32)
    for row in weights:
        picked = rng.choice(len(row), size=3, replace=False)
        row[picked] = rng.uniform(-0.5, 1.0, size=3)
    return weights


def test_render_batch_equals_render_row_by_row(device):
    asset = sparsemorph.load(str(HEAD))
    renderer = sparsemorph.Renderer(device, width=64, height=48)
    count = renderer.batch_frames + 3  # two submissions: the second draws from a second evaluation
    weights = head_rows(asset, count)
    cameras = [(20 + 25 * i, 8 - 3 * i) for i in range(count)]
    images = renderer.render_batch(asset, weights, cameras=cameras).image
    assert images.shape == (count, 48, 64, 4) and images.dtype == np.uint8
    for i in range(count):
        alone = renderer.render(asset, weights[i], camera=cameras[i]).image
        assert np.array_equal(images[i], alone), f"row {i}: {np.count_nonzero(images[i] != alone)} bytes differ"
    assert not np.array_equal(images[0], images[1])
    # A shorter batch on the same renderer: the poses it leaves out of its scene are idle.
    again = renderer.render_batch(asset, weights[:2], cameras=cameras[:2]).image
    assert np.array_equal(again, images[:2])


def test_one_pose_is_drawn_from_every_camera(device):
    """A dict or a 1-D array of weights with a list of cameras: that pose once per camera (a
    turntable), each image render's for that camera."""
    asset = sparsemorph.load(str(HEAD))
    renderer = sparsemorph.Renderer(device, width=32, height=32)
    cameras = [(0, 0), (40, 10), (80, -5)]
    images = renderer.render_batch(asset, {"jawOpen": 1.0}, cameras=cameras).image
    assert images.shape == (3, 32, 32, 4)
    for i, camera in enumerate(cameras):
        assert np.array_equal(images[i], renderer.render(asset, {"jawOpen": 1.0}, camera=camera).image), f"camera {i}"
    vector = sparsemorph.weights_from({"jawOpen": 1.0}, asset)
    assert np.array_equal(renderer.render_batch(asset, vector, cameras=cameras).image, images)


def test_render_batch_takes_a_list_of_dicts_and_one_camera_for_all(device):
    asset = sparsemorph.load(str(HEAD))
    renderer = sparsemorph.Renderer(device, width=40, height=40)
    poses = [{"jawOpen": 1.0}, {"eyeBlinkLeft": 1.0, "browDownLeft": -0.5}, {}]
    images = renderer.render_batch(asset, poses, cameras=(45, 0)).image
    for i, pose in enumerate(poses):
        assert np.array_equal(images[i], renderer.render(asset, pose, camera=(45, 0)).image), f"row {i}"
    # Cameras as numpy: one float32 camera for all, or a (B, 2) array, a row each.
    assert np.array_equal(renderer.render_batch(asset, poses, cameras=np.float32([45, 0])).image, images)
    per_row = renderer.render_batch(asset, poses, cameras=np.array([[45, 0], [0, 0], [45, 0]])).image
    assert np.array_equal(per_row[0], images[0]) and np.array_equal(per_row[2], images[2])
    assert np.array_equal(per_row[1], renderer.render(asset, poses[1], camera=(0, 0)).image)


def test_a_skinned_character_at_a_time_batches_like_it_renders(device):
    need_samples()
    asset = sparsemorph.load(str(SAMPLES / "Godette_VRM/Godette_vrm_v4.vrm"))
    renderer = sparsemorph.Renderer(device, width=48, height=48, samples=4)
    poses = [{"blink_left": 1.0}, {"ah": 0.8, "look_up": 0.5}]
    batch = renderer.render_batch(asset, poses, depth=True)
    for i, pose in enumerate(poses):
        alone = renderer.render(asset, pose, depth=True)
        assert np.array_equal(batch.image[i], alone.image), f"row {i}"
        assert np.array_equal(batch.depth[i], alone.depth), f"row {i}"


def test_depth_and_mask_say_where_the_head_is_and_how_far(device):
    asset = sparsemorph.load(str(HEAD))
    positions = asset.pose({"jawOpen": 1.0}, device=device)[0][0]
    radius = float(np.linalg.norm(positions.max(0) - positions.min(0))) / 2
    camera = (0, 0, 3 * radius)  # three radii from the pose's centre, looking along -z
    renderer = sparsemorph.Renderer(device, width=64, height=64)
    image = renderer.render(asset, {"jawOpen": 1.0}, camera=camera).image
    both = renderer.render(asset, {"jawOpen": 1.0}, camera=camera, depth=True, mask=True)
    same, depth, mask = both.image, both.depth, both.mask
    assert np.array_equal(image, same), "asking for depth changes no pixel"
    assert depth.shape == (64, 64) and depth.dtype == np.float32
    assert mask.shape == (64, 64) and mask.dtype == np.bool_
    assert np.array_equal(mask, depth > 0)
    background = np.all(image == image[0, 0], axis=-1)  # the corner shows the background
    assert np.array_equal(mask, ~background)
    near = depth[mask]  # within the head's size of the three radii (the framing centre is near the pose's)
    assert 3 * radius - 1.2 * radius < near.min() < 3 * radius < near.max() < 3 * radius + 1.2 * radius
    assert 0.15 < mask.mean() < 0.95
    # One result type whatever is asked: what was not asked for is None.
    only_mask = renderer.render(asset, {"jawOpen": 1.0}, camera=camera, mask=True)
    assert isinstance(only_mask, sparsemorph.Rendered) and only_mask.depth is None
    assert np.array_equal(only_mask.mask, mask) and np.array_equal(only_mask.image, image)
    plain = renderer.render(asset, {"jawOpen": 1.0}, camera=camera)
    assert type(plain) is type(only_mask) and plain.depth is None and plain.mask is None
    assert repr(plain) == "<sparsemorph.Rendered image (64, 64, 4) uint8, depth None, mask None>"
    batch = renderer.render_batch(asset, [{"jawOpen": 1.0}] * 2, cameras=camera, depth=True, mask=True)
    assert batch.image.shape == (2, 64, 64, 4) and batch.depth.shape == (2, 64, 64)
    assert np.array_equal(batch.depth[1], depth) and np.array_equal(batch.mask[0], mask)
    assert renderer.render_batch(asset, [{"jawOpen": 1.0}] * 2, cameras=camera).mask is None
    # Past the asset and its weights every option is keyword-only (time=, camera=, ...).
    for call in (lambda: renderer.render(asset, {"jawOpen": 1.0}, 0.5),
                 lambda: renderer.render_batch(asset, [{}], camera),
                 lambda: sparsemorph.Renderer(device, 8, 8, "cpu")):
        with pytest.raises(TypeError, match="incompatible (function|constructor) arguments"):
            call()


def test_bad_batches_raise_and_the_renderer_goes_on(device):
    asset = sparsemorph.load(str(HEAD))
    renderer = sparsemorph.Renderer(device, width=32, height=32)
    k = len(asset.target_names)
    with pytest.raises(ValueError, match=rf"expected a \(B, {k}\) array"):
        renderer.render_batch(asset, np.zeros((2, k + 1), np.float32))
    assert renderer.render_batch(asset, np.zeros(k, np.float32)).image.shape == (1, 32, 32, 4)  # one pose, one row
    with pytest.raises(ValueError, match="expected a dict of target names or 52 values"):
        renderer.render_batch(asset, np.zeros(k - 1, np.float32))
    bad = np.zeros((2, k), np.float32)
    bad[1, 3] = np.nan
    with pytest.raises(ValueError, match="finite"):
        renderer.render_batch(asset, bad)
    with pytest.raises(ValueError, match="no target named 'jawOpn'.*jawOpen"):
        renderer.render_batch(asset, [{"jawOpen": 1.0}, {"jawOpn": 1.0}])
    with pytest.raises(ValueError, match="3 cameras for 2 rows"):
        renderer.render_batch(asset, np.zeros((2, k), np.float32), cameras=[(0, 0)] * 3)
    assert renderer.render_batch(asset, np.zeros((0, k), np.float32)).image.shape == (0, 32, 32, 4)
    good = renderer.render_batch(asset, np.zeros((2, k), np.float32)).image
    assert np.array_equal(good[0], renderer.render(asset).image)


@pytest.mark.parametrize("sample", ["CesiumMan/glTF-Binary/CesiumMan.glb", "AnimatedMorphCube/glTF/AnimatedMorphCube.gltf"])
def test_a_row_per_time_renders_the_animation_as_render_does(sample, device):
    need_samples()
    asset = sparsemorph.load(str(SAMPLES / sample))
    renderer = sparsemorph.Renderer(device, width=40, height=40)
    times = [0.0, 0.4, 0.9]
    images = renderer.render_batch(asset, time=times, cameras=(30, 10)).image
    assert images.shape == (3, 40, 40, 4)
    for i, t in enumerate(times):
        assert np.array_equal(images[i], renderer.render(asset, time=t, camera=(30, 10)).image), f"time {t}"
    assert not np.array_equal(images[0], images[2]), "the animation moves"
    with pytest.raises(ValueError, match="2 times for 3 rows"):
        renderer.render_batch(asset, [{}, {}, {}], time=[0.0, 0.5])


def test_camera_matrices_project_the_pose_onto_its_pixels_and_depth(device):
    asset = sparsemorph.load(str(HEAD))
    renderer = sparsemorph.Renderer(device, width=96, height=64)
    pose, camera = {"jawOpen": 1.0}, (25, 5)
    view, projection = renderer.camera_matrices(asset, pose, camera=camera)
    assert view.shape == (4, 4) and projection.shape == (4, 4) and view.dtype == np.float32
    rendered = renderer.render(asset, pose, camera=camera, depth=True)
    image, depth = rendered.image, rendered.depth
    positions = asset.pose(pose, device=device)[0][0].astype(np.float64)
    eye = (view.astype(np.float64) @ np.c_[positions, np.ones(len(positions))].T).T
    clip = (projection.astype(np.float64) @ eye.T).T
    ndc = clip[:, :3] / clip[:, 3:]
    assert np.all(np.abs(ndc[:, :2]) <= 1.0) and np.all((ndc[:, 2] >= 0) & (ndc[:, 2] <= 1)), "the pose is framed"
    nearest = np.argmin(-eye[:, 2])  # the vertex nearest the camera is seen, at its own depth
    x = int((ndc[nearest, 0] + 1) / 2 * 96)
    y = int((ndc[nearest, 1] + 1) / 2 * 64)
    radius = np.linalg.norm(positions.max(0) - positions.min(0)) / 2
    assert depth[y, x] > 0
    assert abs(depth[y, x] - (-eye[nearest, 2])) < 0.03 * radius
    assert np.all(depth[depth > 0] >= -eye[nearest, 2] - 0.03 * radius), "nothing nearer than the nearest vertex"
