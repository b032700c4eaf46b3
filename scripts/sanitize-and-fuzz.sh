#!/usr/bin/env bash
# The reliability part of CI, run by .ci/run after the README's test command:
#  1. a clang build under AddressSanitizer and UndefinedBehaviorSanitizer
#     (any report aborts the process and fails its test) in build-sanitize/,
#     with Ninja at -O1 -g0 (-O1 keeps ASan's run time reasonable; -g0 leaves
#     out debug information, less to compile and link, and reports still name
#     the functions, without line numbers): the test executables, `talus` (the
#     pipeline tests run it) and the fuzz harnesses, not the benchmark runner.
#     Built batched, as the Release build (TALUS_BATCHED_BUILD, on by
#     default: unity builds of the libraries but talus_dem, precompiled
#     headers for the tests): about two thirds of the CPU time of a plain
#     build (the README, "What CI runs"). The tests' own files stay at -O1:
#     at -O0 their loops over the engine's inline code made a bonded-cluster
#     test 37 times slower under ASan (2026-12-13);
#  2. the `fast` tests there, as in the Release build, but for those listed
#     in slow_under_sanitizers below (each with its reason);
#  3. the libFuzzer harnesses of fuzz/, all three side by side, from their
#     corpora in fuzz/corpus/<harness>/ (new inputs go to a scratch corpus
#     under build-sanitize/, emptied first; the repository's corpus is not
#     changed); a crash leaves its input in build-sanitize/fuzz-findings/ and
#     fails the run.
# The fuzzing of CI is deterministic: each harness runs a fixed number of
# inputs (-runs) from a fixed seed (-seed) in one process, so the same commit
# gives the same result on every run, and CI passes or fails on the code, not
# on chance. (Fuzzing by time, as before, found a new crash on some CI runs
# and not on others.) The run counts are sized to about 40-60 s per harness
# side by side on the 2-core machine; -max_total_time is only a safety cap.
# Random exploration belongs in longer runs by time, outside CI: give SECONDS
# (and optionally FUZZ_SEED) to fuzz each harness for that long from a random
# (or that) seed; what such a run finds becomes a regression test and a
# corpus entry (fuzz/corpus/<harness>/regression_*), which every later CI run
# then replays. FUZZ_ONLY=1 skips the sanitized tests (part 2).
# Times on the 2-core development machine: the README, "What CI runs".
# Usage: bash scripts/sanitize-and-fuzz.sh            (CI: deterministic)
#        [FUZZ_SEED=N] [FUZZ_ONLY=1] bash scripts/sanitize-and-fuzz.sh SECONDS   (exploratory)
set -euo pipefail
cd "$(dirname "$0")/.."
explore_seconds=${1:-}
build=build-sanitize
jobs=${TALUS_CI_JOBS:-2}

# libFuzzer orders its starting corpus by size and leaves files of equal size
# in directory order, which differs between file systems: for the run to be
# the same on every machine, every corpus file must have a size of its own.
for harness in scene_config raster_probe mesh_read; do
  same_size=$(stat -c %s "fuzz/corpus/$harness"/* | sort -n | uniq -d | tr '\n' ' ')
  if [ -n "$same_size" ]; then
    echo "fuzz/corpus/$harness has several files of $same_size bytes: give each its own size (add a byte)" >&2
    exit 1
  fi
done

# Fast tests left out under the sanitizers, because each takes minutes there
# (CPU time under ASan+UBSan, 2026-12-12) and exercises no code path that the
# sanitized tests leave out. They run in the Release build of the README's
# test command all the same (15 s, 9 s and 2 s there, on a loaded machine).
#  - the box-shaped pit: about 280 s; packs a pit and settles the packing
#    twice (with and without the overfilled heap);
#  - the wedge: about 150 s; the same packer and settling between two planes;
#  - the 300-ball pile on a mesh floor: 118 s (2026-12-13, the longest left);
#    2.5e4 steps of the ball-ball and ball-mesh loops, neighbour rebuilds and
#    the ledger, which the sanitized Hertz heap, the mesh pits, the bonded
#    block and the sleeping piles run too, in fewer steps.
# The packer stays covered under the sanitizers by the smaller packing tests
# ("deterministic for a seed", "explicit radii", "bad options"), the terrain
# runs of test_pipeline and the bad input more_balls_than_fit.
# Three more, left out on 2026-12-14, when the sanitized fast tests had grown
# to 836 s of CPU (7.1 min of CI, which then took 28.5 min on a fresh
# machine); each compares two long runs whose code paths other sanitized
# tests run:
#  - SIGKILL and resume, 72 s: two 20 s runs of the terrain scene; the
#    periodic checkpoint and the resume stay covered by the SIGTERM test
#    ("interrupted by SIGTERM and resumed", 10 s) and the resume tests;
#  - sleepers and bonds through the spatial sort, 53 s: sorted against
#    unsorted runs of 10^4 steps; the sort's remap of the sleep and bond
#    columns stays covered by the allocation tests that sort a sleeping heap
#    and every contact law with bonds;
#  - gravity folded into the force reset, 43 s: two 300-ball heaps side by
#    side for 3,000 steps, sleeping and not; every dynamic test folds gravity.
# One more, left out on 2026-12-25: the pair blocks against one pass, 33 s there (0.8 s in the
# Release build): three runs of two heaps each to compare their bits, an arithmetic invariant;
# the blocks' loop itself runs in every sanitized dynamic test on one thread with more than
# 4,096 listed pairs (the two-to-four-thread comparison's one-thread runs, the prefetch test).
# The [slow] tests (10^5-step piles, the demo) are left out by the label.
slow_under_sanitizers=(
  "mesh: packing a box-shaped pit: dense, no overlap, mass conserved"
  "mesh: packing a wedge between two tilted planes"
  "dem: a pile of 300 balls on a mesh floor settles and stays put (2.5e4 steps)"
  "pipeline: a run killed with SIGKILL resumes from its last periodic checkpoint to the uninterrupted result"
  "dem: sleepers and bonds follow their balls through the spatial sort"
  "dem: gravity folded into the force reset moves the balls as gravity added after the contacts"
  "dem: one thread's ball-ball pairs taken a block at a time give one pass's state bit for bit"
)

cmake -S . -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_CXX_FLAGS="-O1 -g0" -DCMAKE_C_FLAGS="-O1 -g0" -DTALUS_SANITIZE=ON -DTALUS_FUZZ=ON
harnesses=(scene_config raster_probe mesh_read)
targets=("${harnesses[@]/#/fuzz_}")
[ "${FUZZ_ONLY:-0}" = 1 ] || targets+=(talus test_bench test_dem test_dem_allocations test_ingest test_mesh test_coupling test_coupling_allocations test_pipeline)
cmake --build "$build" -j"$jobs" --target "${targets[@]}"

export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
excluded='^$'
for name in "${slow_under_sanitizers[@]}"; do
  excluded+="|^$(printf '%s' "$name" | sed 's/[][\\.*^$(){}+?|]/\\&/g')\$"
done
if [ "${FUZZ_ONLY:-0}" != 1 ]; then
  ctest --test-dir "$build" --output-on-failure -j"$jobs" -L fast -E "$excluded"
fi

# CI's fuzzing budget: a fixed seed and number of inputs per harness, about
# 1 min each side by side under the sanitizers on the free 2-core machine
# (56 to 58 s, 2026-12-12; the README, "What CI runs"). The cap of 600 s only
# stops a run gone wrong (a loaded machine takes up to twice as long).
declare -A ci_seed=([scene_config]=1 [raster_probe]=2 [mesh_read]=3)
declare -A ci_runs=([scene_config]=140000 [raster_probe]=8000 [mesh_read]=240000)

# What else makes a run differ from the last with the same seed (each found by
# running a harness twice and comparing its logs): addresses (ASLR; pointer
# values reach comparisons and hashes in the instrumented code), memory that a
# reader uses without writing it (GDAL on damaged rasters: ASan fills every
# allocation with the same byte here, not only its first 4 KiB), network
# access (a raster may name /vsicurl/ or cloud files: GDAL is kept off the
# network) and the size of the environment (it shifts every stack address
# even with ASLR off: a harness gets only the variables below, so its run
# does not depend on who starts it). scene_config and mesh_read then repeat
# their run exactly (also with a different caller environment); raster_probe follows the same inputs for the first few hundred runs and
# then can part ways (a comparison operand in the ingest code still varies,
# not traced yet).
fuzz_environment=(env -i PATH=/usr/local/bin:/usr/bin:/bin "ASAN_OPTIONS=$ASAN_OPTIONS:max_malloc_fill_size=2147483647"
  "UBSAN_OPTIONS=$UBSAN_OPTIONS" CPL_VSIL_CURL_ALLOWED_EXTENSIONS=.talus-none GDAL_HTTP_PROXY=127.0.0.1:9
  GDAL_HTTP_MAX_RETRY=0 AWS_NO_SIGN_REQUEST=YES)
fixed_addresses=(setarch "$(uname -m)" -R)
if ! "${fixed_addresses[@]}" true 2>/dev/null; then
  echo "setarch -R is refused here (seccomp?): fuzzing with random addresses, runs may differ" >&2
  fixed_addresses=()
fi

# The harnesses side by side: on 2 cores each gets two thirds of one.
mkdir -p "$build/fuzz-findings"
pids=()
for harness in "${harnesses[@]}"; do
  scratch="$build/fuzz-corpus/$harness"
  rm -rf "$scratch"
  mkdir -p "$scratch"
  if [ -n "$explore_seconds" ]; then
    budget=(-max_total_time="$explore_seconds")
    [ -n "${FUZZ_SEED:-}" ] && budget+=(-seed="$FUZZ_SEED")
    echo "fuzzing $harness for $explore_seconds s (exploratory)"
  else
    budget=(-seed="${ci_seed[$harness]}" -runs="${ci_runs[$harness]}" -max_total_time=600)
    echo "fuzzing $harness: ${ci_runs[$harness]} inputs from seed ${ci_seed[$harness]}"
  fi
  "${fixed_addresses[@]}" "${fuzz_environment[@]}" "$build/fuzz_$harness" "${budget[@]}" -reload=0 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$build/fuzz-findings/${harness}-" "$scratch" "fuzz/corpus/$harness" > "$build/fuzz-$harness.log" 2>&1 &
  pids+=($!)
done
failed=0
for index in "${!harnesses[@]}"; do
  status=0
  wait "${pids[$index]}" || status=$?
  harness=${harnesses[$index]}
  echo "== fuzz_$harness: exit $status"
  tail -n 12 "$build/fuzz-$harness.log"
  [ "$status" -eq 0 ] || failed=1
  # A deterministic run must have run its whole budget, not stopped at the cap.
  executed=$(awk '/^stat::number_of_executed_units:/ {print $2}' "$build/fuzz-$harness.log")
  if [ -z "$explore_seconds" ] && [ "$status" -eq 0 ] && [ "${executed:-0}" -lt "${ci_runs[$harness]}" ]; then
    echo "fuzz_$harness ran ${executed:-0} of its ${ci_runs[$harness]} inputs (stopped by the 600 s cap?)" >&2
    failed=1
  fi
done
if [ "$failed" -ne 0 ]; then
  echo "a fuzz harness failed; its input is in $build/fuzz-findings/" >&2
  exit 1
fi
