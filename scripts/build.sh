#!/usr/bin/env bash
# Configures and builds sailsim in build/ (Release). Extra arguments go to cmake's configure step.
# BUILD_DIR, BUILD_TYPE, JOBS and TARGETS (default: everything) can be set in the environment.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} "$@" > "$BUILD_DIR.configure.log" 2>&1 \
  || { cat "$BUILD_DIR.configure.log"; exit 1; }
# TARGETS (space-separated) builds only those, e.g. TARGETS=sail_unit_tests.
cmake --build "$BUILD_DIR" -j "$JOBS" ${TARGETS:+--target $TARGETS}
