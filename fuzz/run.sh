#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang-14 under ASan+UBSan (build-fuzz/) and runs each for
# SECONDS (default 60) from the committed seed corpus (fuzz/corpus/<name>; the model files are
# generated, see make_model_seeds.cpp). Prints the executions each reached. Findings are written
# to build-fuzz/findings/<name>/ and make this script fail. Usage: bash fuzz/run.sh [SECONDS]
# [RUNS]; with RUNS > 0 each fuzzer stops after RUNS executions instead of after SECONDS.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-60}
RUNS=${2:-0}
BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
# -O1 with line tables only: libFuzzer's recommended optimisation, and a quick build in CI.
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 \
  -DCMAKE_CXX_COMPILER=clang++-14 -DSAIL_FUZZ=ON -DSAIL_BUILD_TESTS=OFF \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
  -DSAIL_BUILD_BENCHMARKS=OFF > "$BUILD_DIR.configure.log" 2>&1 || { cat "$BUILD_DIR.configure.log"; exit 1; }
cmake --build "$BUILD_DIR" -j "${JOBS:-$(nproc)}" --target sail_fuzzers
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1   # HDF5 1.10 leaks on corrupt input
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# One fuzzer per core at a time (each still gets its SECONDS of one core to itself); results are
# printed in a fixed order once all have finished.
fuzz_one() {
  local name=$1 exe work findings log
  case $name in
    scenario) exe=fuzz_scenario_config ;;
    sail) exe=fuzz_sail_description ;;
    model) exe=fuzz_model_reader ;;
  esac
  work="$BUILD_DIR/work/$name"; findings="$BUILD_DIR/findings/$name"
  mkdir -p "$work" "$findings"
  if [ "$name" = model ]; then
    "$BUILD_DIR/bin/fuzz_make_model_seeds" "$work"
  else
    cp fuzz/corpus/$name/* "$work/"
  fi
  local limit=(-max_total_time="$SECONDS_EACH")
  [ "$RUNS" -gt 0 ] && limit=(-runs="$RUNS")
  log="$BUILD_DIR/fuzz_$name.log"
  "$BUILD_DIR/bin/$exe" "${limit[@]}" -print_final_stats=1 -rss_limit_mb=2048 \
    -artifact_prefix="$findings/" "$work" > "$log" 2>&1
}
report() {
  local name=$1 rc=$2 exe log runs result=ok
  case $name in
    scenario) exe=fuzz_scenario_config ;;
    sail) exe=fuzz_sail_description ;;
    model) exe=fuzz_model_reader ;;
  esac
  log="$BUILD_DIR/fuzz_$name.log"
  if [ "$rc" -ne 0 ]; then result=FAILED; status=1; tail -40 "$log"; fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
  echo "fuzz: $exe: $result, $runs executions in ${SECONDS_EACH} s limit ($log)"
}
status=0
names=(scenario sail model)
declare -A pids rcs
slots=${JOBS:-$(nproc)}
for name in "${names[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$slots" ]; do wait -n || true; done
  fuzz_one "$name" & pids[$name]=$!
done
for name in "${names[@]}"; do
  if wait "${pids[$name]}"; then rcs[$name]=0; else rcs[$name]=$?; fi
done
for name in "${names[@]}"; do report "$name" "${rcs[$name]}"; done
exit $status
