#!/usr/bin/env bash
# Loads sail_render's VTK files in Debian's ParaView (pvbatch under xvfb-run, off-screen): the
# .pvd of a run of the 150 m paper sail and a mode .vtu, their data values against numpy and
# meshio, and a rendered picture of each (tests/render/vtk_test.py --paraview). Not part of
# ctest/CI: ParaView's install (93 Debian packages, 438 MB, about 1 min) would cost more than
# the whole check; CI reads the same files with meshio (ctest render.vtk_meshio).
# Usage: bash scripts/check_paraview.sh [MODEL.h5]   (default: the test fixture's 100-mode model,
# exported with fem_export when it is not there)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh --paraview
BUILD_TARGETS="sail_render_cli fem_export" bash scripts/build.sh
model=${1:-build/tests/simbody_sail/paper_150m_100modes.h5}
if [ ! -f "$model" ]; then
  build/bin/fem_export --sail fem_export/sails/paper_150m.yaml --modes 100 --out "$model" --table 0
fi
/usr/bin/python3 tests/render/vtk_test.py --sail-render build/bin/sail_render --model "$model" \
  --scratch build/tests/scratch/check_paraview --paraview tests/render/paraview_check.py
