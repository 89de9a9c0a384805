#!/usr/bin/env bash
# Quick-start command 1 (the main job): install what is missing, build, then run the paper's
# maneuver end to end (export the 150 m sail's modal model, run the three controllers, write
# time series, summaries, plots and rendered frames). Arguments go to build/bin/paper_maneuver
# (e.g. --modes 50 --duration 3000 --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
# Only the executables the main job runs (the tests and benchmarks are built by scripts/test.sh):
# the scenario runner, the exporter it calls for the model cache, and the frame renderer.
# A tool that paper_maneuver calls after its runs (e.g. the comparison video) belongs here too.
BUILD_TARGETS="${BUILD_TARGETS:-paper_maneuver fem_export sail_render_cli}" bash scripts/build.sh
BIN="${BUILD_DIR:-build}/bin"
if [ -x "$BIN/paper_maneuver" ]; then
  exec "$BIN/paper_maneuver" "$@"
fi
# Until the scenario executables are built, run the furthest stage that exists, and say so.
echo "paper_maneuver.sh: the scenario executable is not built yet; running the furthest stage that exists" >&2
if [ -x "$BIN/fem_export" ]; then
  mkdir -p out
  "$BIN/fem_export" --sail fem_export/sails/paper_150m.yaml --modes 100 --out out/paper_150m.h5
  echo "paper_maneuver.sh: exported the modal model to out/paper_150m.h5 (the maneuver itself is not available yet)"
  exit 0
fi
echo "paper_maneuver.sh: only the foundation is built; run scripts/test.sh for its tests" >&2
exit 1
