"""Paths the Python tests share, from the environment ctest gives them (tests/CMakeLists.txt)."""
import os
import pathlib
import subprocess

import pytest

from sparsemorph.png import read_png  # noqa: F401 (the tests' PNG reader)

ROOT = pathlib.Path(os.environ.get("SPARSEMORPH_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
MORPHRENDER = os.environ.get("SPARSEMORPH_MORPHRENDER", "")
SAMPLES = pathlib.Path(os.environ.get("SPARSEMORPH_GLTF_SAMPLES", ROOT.parent / "shared" / "gltf-samples"))
HEAD = ROOT / "assets" / "head" / "head.glb"


def morphrender(*args):
    """Runs morphrender; its exit code and output."""
    if not MORPHRENDER:
        pytest.skip("morphrender is not built")
    r = subprocess.run([MORPHRENDER, *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr


@pytest.fixture(scope="session")
def device():
    import sparsemorph
    return sparsemorph.Device()


@pytest.fixture(autouse=True)
def validation_is_clean(request):
    """With SPARSEMORPH_VALIDATION=1 (as ctest runs them) the session's device has the Khronos
    validation layer on, synchronization validation included: a test that made it report an error
    or a warning fails."""
    yield
    if "device" in request.fixturenames:
        d = request.getfixturevalue("device")
        messages = d.validation_messages
        d.clear_validation_messages()
        assert not messages, "the validation layer reported:\n" + "\n".join(messages)


def need_samples():
    if not SAMPLES.is_dir():
        pytest.skip(f"{SAMPLES} is absent")
