#!/usr/bin/env bash
# Builds spt and runs the whole test suite (CTest, validation layer on). Exit code != 0 on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
SPT_CMAKE_ARGS="-DSPT_WERROR=ON ${SPT_CMAKE_ARGS:-}" bash scripts/build.sh
BUILD_DIR=${SPT_BUILD_DIR:-build}
export SPT_VALIDATION=1
# The PPTBF shader variants of the published files, compiled once per machine on both cores
# (each test process would otherwise compile the ones it meets on one core, at first use).
SPT_PIPELINE_CACHE_DIR="$PWD/$BUILD_DIR/pipeline-cache" "$BUILD_DIR/app/spt" -q presets warm
# One test per core: most tests keep one core busy (the device is the CPU, and a test waits on it).
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)" "$@"
