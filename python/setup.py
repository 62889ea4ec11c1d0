"""The sparsemorph Python package, built by the repository's own CMake and installed by pip:

    python3 -m venv --system-site-packages v && v/bin/pip install --no-build-isolation ./python

Offline: Debian's pip and setuptools drive CMake over the repository (the core, assets and tools
parts and the module, nothing else) for the Python running pip; the system's Vulkan, glslang,
GLM, tinygltf, Draco, meshoptimizer, OpenImageIO, pybind11 and numpy (scripts/setup.sh installs
them). SPARSEMORPH_CMAKE_ARGS adds configure arguments (say, -DCMAKE_BUILD_TYPE=Debug);
SPARSEMORPH_PIP_BUILD_DIR puts CMake's build there (else under python/build/, beside setuptools').
"""
import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
VERSION = re.search(r"project\(sparsemorph VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text()).group(1)


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    """Configures and builds the module's target, then puts the module where setuptools packs it."""

    def build_extension(self, ext):
        target = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve()
        build = pathlib.Path(os.environ.get("SPARSEMORPH_PIP_BUILD_DIR") or pathlib.Path(self.build_temp) / "cmake").resolve()
        configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     f"-DPython3_EXECUTABLE={sys.executable}", "-DSPARSEMORPH_BUILD_ASSETS=ON",
                     "-DSPARSEMORPH_BUILD_TOOLS=ON", "-DSPARSEMORPH_BUILD_PYTHON=ON", "-DSPARSEMORPH_BUILD_APPS=OFF",
                     "-DSPARSEMORPH_BUILD_BENCHMARKS=OFF", "-DSPARSEMORPH_BUILD_TESTS=OFF", "-DSPARSEMORPH_INSTALL=OFF"]
        if shutil.which("ninja"):
            configure += ["-G", "Ninja"]
        configure += shlex.split(os.environ.get("SPARSEMORPH_CMAKE_ARGS", ""))
        subprocess.run(configure, check=True)
        subprocess.run(["cmake", "--build", str(build), "--target", "sparsemorph_python", "-j", str(os.cpu_count() or 2)],
                       check=True)
        built = build / "python" / "sparsemorph" / target.name
        if not built.is_file():
            raise RuntimeError(f"{built}: the build made no module of that name (Python {sys.version.split()[0]})")
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, target)


setup(
    name="sparsemorph",
    version=VERSION,
    description="Blend shapes (morph targets) evaluated on the GPU from sparse deltas",
    long_description=(HERE.parent / "README.md").read_text(encoding="utf-8").split("\n## ")[0],
    long_description_content_type="text/markdown",
    python_requires=">=3.9",
    packages=["sparsemorph"],
    package_data={"sparsemorph": ["_sparsemorph.pyi", "py.typed"]},
    install_requires=["numpy"],
    extras_require={"datasets": ["distributed"]},
    ext_modules=[CMakeExtension("sparsemorph._sparsemorph")],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
