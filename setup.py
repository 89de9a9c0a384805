"""The build step of `pip install --no-build-isolation .` (pyproject.toml): the compiled part
sailsim._sailsim is built by the project's CMake build, not by setuptools' compiler.

SAILSIM_BUILD_DIR: the CMake build folder (default build-pip; `build` reuses the build of
scripts/build.sh, then only the module's missing parts are compiled). JOBS: parallel compile
jobs (default 1). Needs what scripts/install_deps.sh installs (cmake, a C++17 compiler,
Simbody, pybind11-dev, python3-dev, ...). docs/python.md, "Installing with pip".
"""
import os
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))
os.makedirs(os.path.join(ROOT, "build-pip"), exist_ok=True)  # setup.cfg: setuptools' files


def _cached_python(build_dir):
    """The interpreter an existing build folder was configured for ("" when its cache does not
    say), or None when the folder is not configured yet."""
    cache = os.path.join(build_dir, "CMakeCache.txt")
    if not os.path.isfile(cache):
        return None
    with open(cache, encoding="utf-8", errors="replace") as f:
        text = f.read()
    # python/CMakeLists.txt sets Python_EXECUTABLE as a plain variable; FindPython caches it
    # as _Python_EXECUTABLE.
    m = re.search(r"^_?Python_EXECUTABLE:[A-Z]+=(.*)$", text, re.M)
    return m.group(1).strip() if m else ""


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = os.path.abspath(os.environ.get("SAILSIM_BUILD_DIR") or
                                    os.path.join(ROOT, "build-pip"))
        jobs = os.environ.get("JOBS", "1")
        cmake = shutil.which("cmake")
        if not cmake:
            raise RuntimeError("sailsim: cmake not found (Debian: apt-get install cmake; or "
                               "bash scripts/install_deps.sh)")
        cached = _cached_python(build_dir)
        here = os.path.realpath(sys.executable)
        if cached is None:  # a new build folder: configure it for this interpreter
            subprocess.check_call([cmake, "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
                                   "-DSAIL_BUILD_TESTS=OFF", "-DSAIL_BUILD_BENCHMARKS=OFF",
                                   "-DPython_EXECUTABLE=" + here])
        elif cached and os.path.realpath(cached) != here:
            raise RuntimeError("sailsim: the build folder %s is configured for %s, not for this "
                               "interpreter %s; set SAILSIM_BUILD_DIR to another folder"
                               % (build_dir, cached, here))
        # An existing build folder (scripts/build.sh's build/) is used as configured: its
        # options are never changed from here.
        subprocess.check_call([cmake, "--build", build_dir, "--target", "_sailsim", "-j", jobs])
        built = os.path.join(build_dir, "python", "sailsim")
        names = [n for n in os.listdir(built) if n.startswith("_sailsim") and n.endswith(".so")]
        if not names:
            raise RuntimeError("sailsim: the CMake build made no _sailsim module in " + built)
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(os.path.join(built, names[0]), target)


setup(ext_modules=[Extension("sailsim._sailsim", sources=[])],
      cmdclass={"build_ext": CMakeBuild})
