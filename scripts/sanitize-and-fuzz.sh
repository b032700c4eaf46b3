#!/usr/bin/env bash
# The reliability part of CI, run by .ci/run after the README's test command:
#  1. a clang build under AddressSanitizer and UndefinedBehaviorSanitizer
#     (any report aborts the process and fails its test) in build-sanitize/,
#     with Ninja at -O1 -g0 (-O1 keeps ASan's run time reasonable; -g0 leaves
#     out debug information, less to compile and link, and reports still name
#     the functions, without line numbers): the test executables, `talus` (the
#     pipeline tests run it) and the fuzz harnesses, not the benchmark runner;
#  2. the `fast` tests there, as in the Release build, but for those listed
#     in slow_under_sanitizers below (each with its reason);
#  3. the libFuzzer harnesses of fuzz/, all three side by side, each for
#     FUZZ_SECONDS (default 60) from its corpus in fuzz/corpus/<harness>/ (new
#     inputs go to a scratch corpus under build-sanitize/, the repository's
#     corpus is not changed); a crash leaves its input in
#     build-sanitize/fuzz-findings/ and fails the run.
# Times on the 2-core development machine: the README, "What CI runs".
# Usage: bash scripts/sanitize-and-fuzz.sh [FUZZ_SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=build-sanitize
jobs=${TALUS_CI_JOBS:-2}

# Fast tests left out under the sanitizers, because each takes minutes there
# (CPU time under ASan+UBSan, 2026-12-12) and exercises no code path that the
# sanitized tests leave out. They run in the Release build of the README's
# test command all the same (15 s and 9 s there, on a loaded machine).
#  - the box-shaped pit: about 280 s; packs a pit and settles the packing
#    twice (with and without the overfilled heap);
#  - the wedge: about 150 s; the same packer and settling between two planes.
# The packer stays covered under the sanitizers by the smaller packing tests
# ("deterministic for a seed", "explicit radii", "bad options"), the terrain
# runs of test_pipeline and the bad input more_balls_than_fit.
# The [slow] tests (10^5-step piles, the demo) are left out by the label.
slow_under_sanitizers=(
  "mesh: packing a box-shaped pit: dense, no overlap, mass conserved"
  "mesh: packing a wedge between two tilted planes"
)

cmake -S . -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_CXX_FLAGS="-O1 -g0" -DCMAKE_C_FLAGS="-O1 -g0" -DTALUS_SANITIZE=ON -DTALUS_FUZZ=ON
harnesses=(scene_config raster_probe mesh_read)
cmake --build "$build" -j"$jobs" --target talus test_dem test_ingest test_mesh test_coupling test_pipeline \
  "${harnesses[@]/#/fuzz_}"

export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
excluded='^$'
for name in "${slow_under_sanitizers[@]}"; do
  excluded+="|^$(printf '%s' "$name" | sed 's/[][\\.*^$(){}+?|]/\\&/g')\$"
done
ctest --test-dir "$build" --output-on-failure -j"$jobs" -L fast -E "$excluded"

# The harnesses side by side: on 2 cores each gets two thirds of one for FUZZ_SECONDS.
mkdir -p "$build/fuzz-findings"
pids=()
for harness in "${harnesses[@]}"; do
  scratch="$build/fuzz-corpus/$harness"
  mkdir -p "$scratch"
  echo "fuzzing $harness for ${seconds} s"
  "$build/fuzz_$harness" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/fuzz-findings/${harness}-" "$scratch" "fuzz/corpus/$harness" > "$build/fuzz-$harness.log" 2>&1 &
  pids+=($!)
done
failed=0
for index in "${!harnesses[@]}"; do
  status=0
  wait "${pids[$index]}" || status=$?
  echo "== fuzz_${harnesses[$index]}: exit $status"
  tail -n 12 "$build/fuzz-${harnesses[$index]}.log"
  [ "$status" -eq 0 ] || failed=1
done
if [ "$failed" -ne 0 ]; then
  echo "a fuzz harness failed; its input is in $build/fuzz-findings/" >&2
  exit 1
fi
