#!/usr/bin/env bash
# Times the comparison video's frames (84 frames at 1280x720 by default) from the outputs of
# bash scripts/paper_maneuver.sh. Prints wall time and the CPU time of all rendering processes
# (user + sys, which does not depend on the machine's load as wall time does) and the load
# average, so the number can be re-measured on a quiet machine.
# usage: scripts/bench_comparison.sh [RUNS_DIR (default out/paper_maneuver)] [sail_render args...]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-out/paper_maneuver}
shift || true
BIN="${BUILD_DIR:-build}/bin/sail_render"
[ -x "$BIN" ] || { echo "bench_comparison: $BIN not built (bash scripts/build.sh)" >&2; exit 1; }
[ -d "$RUNS" ] || { echo "bench_comparison: $RUNS missing (bash scripts/paper_maneuver.sh)" >&2; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
echo "bench_comparison: $(nproc) CPUs, load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
TIMEFORMAT='bench_comparison: wall %R s, CPU %U s user + %S s sys (all processes)'
time "$BIN" --comparison "$RUNS" --frames "$OUT" --no-mp4 "$@" 2>/dev/null
echo "bench_comparison: $(ls "$OUT"/frame_*.png | wc -l) frames; load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
