#!/usr/bin/env bash
# Installs the Debian 12 packages sailsim needs. Idempotent: when everything is present it only
# checks (a second or so) and touches nothing. Needs root (or sudo) only when something is missing.
# --paraview also installs ParaView for scripts/check_paraview.sh (not needed by CI: 93 packages,
# 438 MB installed, about 1 min; docs/render.md "ParaView").
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config
  libsimbody-dev libeigen3-dev libnlopt-cxx-dev libspectra-dev
  libhdf5-dev libyaml-cpp-dev libpng-dev libosmesa6-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev                 # JSON output (summary.json, sail_analyze --json)
  libcli11-dev                       # the command line of every executable (docs/command_line.md)
  gnuplot-nox                        # plots of scenario outputs
  python3-scipy python3-h5py         # benchmark references (SciPy eigsh, the SciPy peer) and file-format checks
  ffmpeg                             # optional: MP4 from rendered frames
  libjs-three                        # three.js r111 (+ GLTFLoader, OrbitControls) inlined by sail_render --html
  chromium python3-pil               # browser test of the glTF viewer page (headless, software WebGL)
  python3-meshio                     # reads sail_render --vtk files back in the tests (docs/render.md)
  slurm-wlm munge                    # optional: sail_sweep --executor slurm, scripts/local_slurm.sh, studies.slurm test
  bc                                 # scripts/sweep_scaling.sh arithmetic
  calculix-ccx                       # fem_import / fem_export --solver calculix and their tests
  libgmsh-dev                        # gmsh C++ API: meshes of the scalloped sail family (docs/fem_model.md)
  pybind11-dev python3-pybind11 python3-dev  # the Python module sailsim (python/, docs/python.md)
  python3-numpy python3-pytest python3-yaml  # its arrays and its tests (pytest under ctest)
  python3-matplotlib python3-pandas  # docs/python.md example plots; RunResult.to_pandas()
  octave                             # py.interop: timeseries.csv, model.h5, states.h5 read from Octave (csvread, load -hdf5)
  python3-venv python3-setuptools python3-wheel  # pip install --no-build-isolation . (pyproject.toml, scripts/pip_install_check.sh)
  clang-14 libfuzzer-14-dev          # fuzz/: libFuzzer harnesses under ASan+UBSan (.ci/run)
  clang-format                       # the code's layout (.clang-format), checked by .ci/run
  valgrind                           # scripts/bench_instructions.py: instruction counts (callgrind; .ci/run)
)
if [ "${1:-}" = "--paraview" ]; then
  PACKAGES+=(paraview python3-paraview xvfb xauth)  # pvbatch; Debian's ParaView renders through X
fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
