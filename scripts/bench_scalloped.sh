#!/usr/bin/env bash
# The scalloped sail's speed and memory targets (issue 22), measured with /usr/bin/time (GNU
# time, Debian package `time`): meshing plus export at the h/2 level of
# fem_export/sails/scalloped_150m.yaml (target <= 10 s and <= 1 GB) and the three-level
# convergence study h, h/2, h/4 (target <= 3 min). Prints each measurement and its ratio to
# the target. Usage: bash scripts/bench_scalloped.sh [BUILD_DIR] [MODES]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
modes=${2:-30}
exe="$build/bin/fem_export"
[ -x "$exe" ] || { echo "bench_scalloped: $exe not built (bash scripts/build.sh)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "bench_scalloped: needs /usr/bin/time (apt-get install time)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sail=fem_export/sails/scalloped_150m.yaml
h=$(sed -n 's/^ *element_size: *\([0-9.eE+-]*\).*/\1/p' "$sail" | head -1)
half=$(awk -v h="$h" 'BEGIN { printf "%.17g", h / 2 }')
sed "s/^\( *element_size: *\)[0-9.eE+-]*/\1$half/" "$sail" > "$tmp/half.yaml"
measure() {  # label target_s target_mb command...
  local label=$1 ts=$2 tm=$3; shift 3
  /usr/bin/time -f "%e %M" -o "$tmp/time" "$@" > "$tmp/out" 2>&1 || { cat "$tmp/out"; exit 1; }
  read -r wall kb < "$tmp/time"
  awk -v l="$label" -v w="$wall" -v kb="$kb" -v ts="$ts" -v tm="$tm" 'BEGIN {
    mb = kb / 1024; printf "%-44s %8.2f s (%.3f of %g s)  %7.0f MB", l, w, w / ts, ts, mb
    if (tm > 0) printf " (%.3f of %g MB)", mb / tm, tm; printf "\n" }'
}
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); h = $h m, $modes modes"
measure "export at h/2 = $half m (mesh, pre-stress, modes)" 10 1024 \
  "$exe" --sail "$tmp/half.yaml" --modes "$modes" --out "$tmp/half.h5" --table 0
grep -E "assembling K and M" "$tmp/out" | sed 's/^/  /'
measure "convergence study h, h/2, h/4" 180 0 \
  "$exe" --sail "$sail" --modes "$modes" --convergence --levels 3
grep -E "converged|not converged" "$tmp/out" | tail -1 | sed 's/^/  /'
