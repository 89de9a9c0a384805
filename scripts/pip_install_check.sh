#!/usr/bin/env bash
# `pip install --no-build-isolation .` as a Python user does it, in a scratch virtual
# environment made with --system-site-packages (Debian's numpy, scipy, h5py are seen), then
# an import from another folder. docs/python.md, "Installing with pip".
#
# usage: bash scripts/pip_install_check.sh
# SAILSIM_BUILD_DIR: the CMake build folder setup.py builds the module in (default here: build/,
# the build of scripts/build.sh, so that only what is missing is compiled); JOBS: compile jobs.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
export SAILSIM_BUILD_DIR="${SAILSIM_BUILD_DIR:-$root/build}"
export JOBS="${JOBS:-1}"
/usr/bin/python3 -m venv --system-site-packages "$scratch/venv"
mkdir -p "$root/build-pip"
"$scratch/venv/bin/pip" install --no-build-isolation --no-deps -q "$root"
cd "$scratch"
"$scratch/venv/bin/python" - <<'PY'
import os
import sys

import sailsim

assert sailsim.__file__.startswith(sys.prefix), (sailsim.__file__, sys.prefix)
assert not hasattr(sailsim, "os")
print("pip_install_check: sailsim %s (git %s) in %s" % (sailsim.__version__, sailsim.git_revision,
                                                       os.path.dirname(sailsim.__file__)))
PY
