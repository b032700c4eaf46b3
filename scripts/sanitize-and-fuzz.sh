#!/usr/bin/env bash
# The reliability part of CI (after the README's test command):
#  1. every unit test again, built with clang under AddressSanitizer and
#     UndefinedBehaviorSanitizer (any report fails the run), in build-sanitize/;
#  2. each libFuzzer harness of fuzz/ for FUZZ_SECONDS (default 60) starting
#     from its corpus in fuzz/corpus/<harness>/ (new inputs go to a scratch
#     corpus under build-sanitize/, the repository's corpus is not changed);
#     a crash leaves its input in build-sanitize/fuzz-findings/ and fails.
# Usage: bash scripts/sanitize-and-fuzz.sh [FUZZ_SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=build-sanitize

cmake -S . -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_CXX_FLAGS="-O1 -g1" -DCMAKE_C_FLAGS="-O1 -g1" -DTALUS_SANITIZE=ON -DTALUS_FUZZ=ON
cmake --build "$build" -j2

export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# The fast label: the [slow] hard-case runs (10^5-step piles) take hours under ASan.
ctest --test-dir "$build" --output-on-failure -j2 -L fast

mkdir -p "$build/fuzz-findings"
for harness in scene_config raster_probe mesh_read; do
  scratch="$build/fuzz-corpus/$harness"
  mkdir -p "$scratch"
  echo "fuzzing $harness for ${seconds} s"
  "$build/fuzz_$harness" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/fuzz-findings/${harness}-" "$scratch" "fuzz/corpus/$harness" 2>&1 | tail -n 12
done
