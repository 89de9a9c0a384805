#!/usr/bin/env bash
# Speed of the sampled-loop analysis (issue 25 item 1) on the 150 m paper sail with 100 modes:
# `spillover_analysis --discrete` at one rate (target <= 2 s per controller, margins and
# frequency responses included) and `spillover_analysis --min-rate` (target <= 30 s for the
# search of the three controllers at 100 modes). Prints the times the tool measures (its JSON:
# per controller and mode count) and the whole process's wall time, with the ratios to the
# targets. Usage: bash scripts/bench_sampled_loop.sh [BUILD_DIR] [RATE_HZ]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
rate=${2:-1}
exe="$build/bin/spillover_analysis"
[ -x "$exe" ] || { echo "bench_sampled_loop: $exe not built (bash scripts/build.sh)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
"$exe" --out "$tmp/warm" --json "$tmp/warm.json" --discrete --rate-hz "$rate" > /dev/null  # model cache
t0=$(date +%s.%N)
"$exe" --out "$tmp/d" --discrete --rate-hz "$rate" --json "$tmp/discrete.json" > "$tmp/d.txt"
t1=$(date +%s.%N)
"$exe" --out "$tmp/m" --min-rate --json "$tmp/min_rate.json" > "$tmp/m.txt"
t2=$(date +%s.%N)
python3 - "$tmp/discrete.json" "$tmp/min_rate.json" "$t0" "$t1" "$t2" <<'PY'
import json, sys
d, m = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
t0, t1, t2 = map(float, sys.argv[3:6])
print(f"--discrete at {d['rate_hz']} Hz (eigenvalues, margins, responses):")
for r in d["results"]:
    print(f"  {r['controller']:9s} {r['modes']:4d} modes  {r['seconds']:7.3f} s"
          + (f"  ({r['seconds'] / 2:.3f} of 2 s)" if r["modes"] == 100 else ""))
print(f"  whole process (model read, 6 analyses, CSV, figures): {t1 - t0:.2f} s")
print("--min-rate:")
total100 = 0.0
for r in m["results"]:
    print(f"  {r['controller']:9s} {r['modes']:4d} modes  {r['seconds']:7.3f} s"
          f"  {r['evaluations']:3d} evaluations  min stable {r['min_stable_rate_hz']} Hz")
    if r["modes"] == 100:
        total100 += r["seconds"]
print(f"  the three controllers at 100 modes: {total100:.2f} s ({total100 / 30:.3f} of 30 s)")
print(f"  whole process (5 mode counts x 3 controllers): {t2 - t1:.2f} s")
PY
