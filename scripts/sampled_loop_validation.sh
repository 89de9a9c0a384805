#!/usr/bin/env bash
# The sampled-loop analysis against simulation, long version (the ctest scenarios.sampled_loop
# is the short one): on the 150 m paper sail with 20 modes, for each controller, the lowest
# stable rate by `spillover_analysis --min-rate`, then `sail_run` holds of the target attitude
# (every mode started at eta' = 1e-3) at 0.5, 0.7, 0.86 and 1.25 times that rate and at 1 Hz, DURATION
# simulated seconds each. Prints, per run, the analysis's largest |z| and amplitude growth rate
# and the measured ratios of the peak elastic_energy_J over the last tenth of the run, and of
# the largest over the whole run, to the peak over the first tenth (growth stops where the vanes
# saturate: then the energy oscillates, bounded). Usage: bash scripts/sampled_loop_validation.sh [BUILD_DIR] [DURATION]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
duration=${2:-20000}
for t in sail_run spillover_analysis; do
  [ -x "$build/bin/$t" ] || { echo "sampled_loop_validation: $build/bin/$t not built" >&2; exit 2; }
done
out=out/sampled_loop_validation
mkdir -p "$out"
sail=$PWD/fem_export/sails/paper_150m.yaml
model="model={sail: $sail, export_modes: 100, modes: 20}"
"$build/bin/spillover_analysis" --min-rate --set "$model" --json "$out/min_rate.json" \
  --out "$out/spill" > "$out/min_rate.txt"
for c in attitude av1 av2; do
  min=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['controllers'][sys.argv[2]]['min_stable_rate_hz'])" "$out/min_rate.json" "$c")
  for rate in $(python3 -c "print(0.5 * $min, 0.7 * $min, 0.86 * $min, 1.25 * $min, 1.0)"); do
    name="${c}_$rate"
    "$build/bin/spillover_analysis" --discrete --rate-hz "$rate" --set "$model" \
      --set "controllers=[$c]" --json "$out/$name.json" --out "$out/spill_$name" > /dev/null
    cat > "$out/$name.yaml" <<YAML
name: $name
model: {sail: $sail, export_modes: 100, modes: 20}
controllers: [$c]
control: {rate_hz: $rate}
attitude: {initial_euler_deg: [60, -60, -45], target_euler_deg: [60, -60, -45]}
dynamics: {initial_modal_rate: 1.0e-3}
simulation: {duration_s: $duration}
output: {interval_s: 10, states: false, plots: false}
YAML
    "$build/bin/sail_run" "$out/$name.yaml" --no-render --out "$out/$name" > "$out/$name.log" 2>&1
    python3 - "$out/$name.json" "$out/$name/$c/timeseries.csv" "$c" "$rate" "$min" <<'PY'
import csv, json, sys
r = json.load(open(sys.argv[1]))["results"][0]
rows = [l for l in open(sys.argv[2]) if not l.startswith("#")]
data = list(csv.DictReader(rows))
e = [float(d["elastic_energy_J"]) for d in data]
n = len(e) // 10
ratio = max(e[-n:]) / max(e[:n])
overall = max(e) / max(e[:n])
print(f"{sys.argv[3]:9s} rate {float(sys.argv[4]):.5f} Hz ({float(sys.argv[4]) / float(sys.argv[5]):.2f} x min "
      f"{float(sys.argv[5]):.5f}): max|z| {r['max_abs_z']:.6f} stable {r['stable']!s:5s} "
      f"growth {r['growth_rate_1_s']:+.3e} 1/s; simulated {data[-1]['time_s']} s: peak energy "
      f"last/first tenth {ratio:.3g}, largest/first tenth {overall:.3g}")
PY
  done
done
