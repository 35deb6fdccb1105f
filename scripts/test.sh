#!/usr/bin/env bash
# Builds spt and runs the whole test suite (CTest, validation layer on). Exit code != 0 on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
SPT_CMAKE_ARGS="-DSPT_WERROR=ON ${SPT_CMAKE_ARGS:-}" bash scripts/build.sh
BUILD_DIR=${SPT_BUILD_DIR:-build}
export SPT_VALIDATION=1
ctest --test-dir "$BUILD_DIR" --output-on-failure -j 1 "$@"
