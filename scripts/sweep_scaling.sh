#!/usr/bin/env bash
# Scaling of sail_sweep's local executor (docs/monte_carlo.md, "Scaling"):
#  1. throughput of 20 short runs with --jobs N versus --jobs 1, measured back to back in
#     alternation (1, N, 1, N) so that a varying machine load hits both alike;
#  2. the study's own overhead per run (CPU of sail_sweep itself: planning, process management,
#     decimation, collection), compared with a 10 s run;
#  3. collection of 10 000 synthetic run summaries (bench_study_collect).
# Usage: bash scripts/sweep_scaling.sh [BUILD_DIR] [JOBS]   (defaults: build, nproc)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
JOBS=${2:-$(nproc)}
SCRATCH=$(pwd)/$BUILD/scratch/sweep_scaling
rm -rf "$SCRATCH"
mkdir -p "$SCRATCH/cache" "$SCRATCH/bin"
# A private copy of the tools, so that a rebuild during the measurement cannot mix binaries.
cp "$BUILD/bin/sail_sweep" "$BUILD/bin/sail_run" "$BUILD/bin/fem_export" "$BUILD/bin/bench_study_collect" "$SCRATCH/bin/"
BIN=$SCRATCH/bin

# 20 runs of the paper maneuver (20 modes, 10 Hz control, 1000 s: about 1 s of CPU each), the
# model exported once beforehand into a shared cache so that the runs measure simulation only.
cat > "$SCRATCH/study.yaml" <<EOF
name: scaling
scenario: $(pwd)/scenarios/configs/paper_maneuver.yaml
set: {model.export_modes: 20, model.modes: 20, simulation.duration_s: 1000, model.cache_dir: $SCRATCH/cache}
grid: {controllers: [av1]}
monte_carlo:
  runs: 20
  seed: 1
  dispersions:
    attitude.initial_euler_deg: {dist: rotation, angle_deg: 5}
EOF
"$BIN/sail_run" "$(pwd)/scenarios/configs/paper_maneuver.yaml" --set model.export_modes=20 \
  --set model.modes=20 --set simulation.duration_s=1 --set controllers=[av1] \
  --set model.cache_dir="$SCRATCH/cache" --set output.plots=false --set output.states=false \
  --out "$SCRATCH/warmup" > /dev/null 2>&1

run_study() {  # jobs tag -> prints wall seconds
  local out="$SCRATCH/$2"
  rm -rf "$out"
  local t0 t1
  t0=$(date +%s.%N)
  "$BIN/sail_sweep" "$SCRATCH/study.yaml" --jobs "$1" --no-plots --out "$out" > "$out.log" 2>&1
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}

declare -a W1 WN
for rep in 1 2; do
  W1+=("$(run_study 1 "j1_$rep")")
  WN+=("$(run_study "$JOBS" "jn_$rep")")
  echo "round $rep: --jobs 1 ${W1[-1]} s, --jobs $JOBS ${WN[-1]} s"
done
s1=$(echo "${W1[0]} + ${W1[1]}" | bc -l)
sn=$(echo "${WN[0]} + ${WN[1]}" | bc -l)
printf 'throughput (20 runs): --jobs %s / --jobs 1 = %.2fx (sum of 2 alternated rounds each)\n' \
  "$JOBS" "$(echo "$s1 / $sn" | bc -l)"

# Overhead: sail_sweep's own CPU (excluding its sail_run children) per run, from overhead.json.
python3 - "$SCRATCH" <<'EOF'
import json, sys, glob, os
for f in sorted(glob.glob(os.path.join(sys.argv[1], "j*_*/overhead.json"))):
    o = json.load(open(f))
    runs = o["runs_executed"]
    per = (o["sweep_cpu_s_running"] + o["sweep_cpu_s_collect"]) / runs
    walls = [json.load(open(r))["wall_time_s"] for r in glob.glob(os.path.dirname(f) + "/runs/*/result.json")]
    print(f"{os.path.basename(os.path.dirname(f))}: sail_sweep CPU {per*1e3:.1f} ms per run "
          f"= {per/10*100:.3f} % of a 10 s run; study wall {o['wall_s']:.1f} s for "
          f"{sum(walls):.1f} s of run wall time on {o['jobs']} job(s)")
EOF

"$BIN/bench_study_collect" "$SCRATCH/collect10k" 10000
