#!/usr/bin/env bash
# Configures and builds sailsim in build/ (Release). Extra arguments go to cmake's configure step.
# BUILD_TARGETS="a b" builds only those targets (and what they need) instead of everything.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
# Configure, unless this build folder is already configured with the same build type and no
# options are given (the build step below re-runs CMake by itself when a CMakeLists.txt changed).
if [ $# -gt 0 ] || ! grep -qx "CMAKE_BUILD_TYPE:STRING=${BUILD_TYPE:-Release}" "$BUILD_DIR/CMakeCache.txt" 2>/dev/null; then
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} "$@" > "$BUILD_DIR.configure.log" 2>&1 \
    || { cat "$BUILD_DIR.configure.log"; exit 1; }
fi
# shellcheck disable=SC2086  # BUILD_TARGETS is a space-separated list
cmake --build "$BUILD_DIR" -j "$JOBS" ${BUILD_TARGETS:+--target $BUILD_TARGETS}
