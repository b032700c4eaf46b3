#!/usr/bin/env bash
# The long run of the reliability issue (tests/pipeline/long_run_tests.cpp):
# the demo scene for FACTOR (default 10) times its duration, balls kept in
# the water and no stop when settled; checks exit 0, no NaN, the energy
# ledger bounded and memory flat, and prints its figures, wall and CPU time.
# The last part of .ci/run (FACTOR 10): about 5 min of one core on the
# 2-core development machine (89 s at FACTOR 1); see the README, "What CI runs". FACTOR must be at least 1 (the ledger's tail
# is checked from the demo's own duration on).
# Builds what it needs in the README's Release build directory (or BUILD_DIR).
# Usage: bash scripts/long-run.sh [FACTOR]
set -euo pipefail
cd "$(dirname "$0")/.."
factor=${1:-10}
build=${BUILD_DIR:-build}
[ -f "$build/CMakeCache.txt" ] || cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j2 --target talus test_pipeline
TALUS_LONG_RUN_FACTOR="$factor" OMP_NUM_THREADS=1 "$build/test_pipeline" "[long]"
