#!/usr/bin/env bash
# Runs every figure of bench/RESULTS.md: slope and pile on 1 and 2 threads,
# each effect switched off, the rolling-spring variant, the minimal engine
# build against the full engine with those effects off, and the size sweep.
# Each run is repeated REPEATS times (default 3); prints best and median of
# particle-steps/s. Usage (from the repository root, after building):
#   bench/run_all.sh [BUILD_DIR] [REPEATS]
# BUILD_DIR holds talus (or talus_bench_run) and talus_bench_minimal
# (cmake --build BUILD_DIR --target talus talus_bench_minimal).
set -euo pipefail
build=${1:-build}
repeats=${2:-3}
if [[ -x "$build/talus" ]]; then run=("$build/talus" bench); else run=("$build/talus_bench_run"); fi
minimal="$build/talus_bench_minimal"

# measure LABEL ARGS...: REPEATS runs, best and median particle-steps/s
measure() {
  local label=$1; shift
  local values=()
  for ((r = 0; r < repeats; ++r)); do
    values+=("$("$@" | awk '/^particle-steps\/s:/ {print $2}')")
  done
  printf '%s\n' "${values[@]}" | sort -g | awk -v label="$label" '
    {v[NR] = $1} END {printf "%-58s best %.3g  median %.3g  (%s)\n", label, v[NR], v[int((NR + 1) / 2)], NR " runs"}'
}

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "date: $(date -u +%Y-%m-%dT%H:%MZ)"
for scene in slope pile pile_jittered; do
  for threads in 1 2; do
    measure "$scene, $threads thread(s)" "${run[@]}" "$scene" --threads "$threads"
  done
  for effect in rolling_resistance shear_spring viscous_damping; do
    measure "$scene, 1 thread, $effect off" "${run[@]}" "$scene" --threads 1 --disable "$effect"
  done
  measure "$scene, 1 thread, all three off" "${run[@]}" "$scene" --threads 1 \
    --disable rolling_resistance --disable shear_spring --disable viscous_damping
  if [[ -x "$minimal" ]]; then
    measure "$scene, 1 thread, minimal engine build" "$minimal" "$scene" --threads 1
  fi
  if [[ $scene != pile_jittered ]]; then
    measure "${scene}_rolling_spring, 1 thread" "${run[@]}" "${scene}_rolling_spring" --threads 1
  fi
done
for threads in 1 2; do
  echo "size sweep, $threads thread(s):"
  "${run[@]}" slope_sweep --threads "$threads" | tail -n +2
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
