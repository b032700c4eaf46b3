#!/usr/bin/env bash
# Two builds of the engine compared on the slope at the size sweep's sizes, in
# alternate runs. The development VM's speed drifts by 20-30 % within minutes,
# often within one sweep, so a factor read off one `talus bench slope_sweep`
# mixes the drift into the comparison of sizes (RESULTS, issue 8, session 22:
# two consecutive sweeps gave 1.37 and 1.53, the second build no slower than
# the first at any size when measured as here). Here each size runs
# on both builds back to back, the order turned round at every repeat, and
# what counts is each size's median ratio of the two builds, and each build's
# factor (dearest over cheapest size) from its median costs.
#
# Usage (from the repository root):
#   bench/ab_sizes.sh BASE_BENCH NEW_BENCH [THREADS] [REPEATS] [SIZES]
# BASE_BENCH and NEW_BENCH are talus_bench_run binaries (build/talus_bench_run,
# and a build of another commit, e.g. from `git worktree add`); THREADS
# defaults to 2, REPEATS to 3, SIZES (the slope's --scale) to "0.2 1 5 20",
# the sweep's 2,000 to 200,000 balls. Each run is 10,000 steps, as in the sweep.
# Prints one line per run (repeat, scale, build, ns per particle-step, the end
# state's sum of coordinates), then a summary that says whether the two builds
# end in the same state at each size. Nothing else should run meanwhile.
set -euo pipefail
if [[ $# -lt 2 ]]; then
  sed -n '2,20p' "$0" >&2
  exit 2
fi
base=$1 new=$2 threads=${3:-2} repeats=${4:-3} sizes=${5:-0.2 1 5 20}
for binary in "$base" "$new"; do
  [[ -x $binary ]] || { echo "ab_sizes.sh: $binary is not an executable talus_bench_run" >&2; exit 2; }
done
runs=$(mktemp)
trap 'rm -f "$runs"' EXIT
for ((repeat = 1; repeat <= repeats; ++repeat)); do
  order="base new"
  ((repeat % 2 == 0)) && order="new base"
  for scale in $sizes; do
    for build in $order; do
      binary=$base
      [[ $build == new ]] && binary=$new
      output=$("$binary" slope --threads "$threads" --scale "$scale" --steps 10000)
      cost=$(awk '/^cost:/ {print $2}' <<< "$output")
      checksum=$(sed -n 's/.*position checksum \([^ ]*\) m.*/\1/p' <<< "$output")
      [[ -n $cost && -n $checksum ]] || { echo "ab_sizes.sh: no cost or end state from $binary at scale $scale" >&2; exit 1; }
      echo "$repeat $scale $build $cost $checksum" | tee -a "$runs"
    done
  done
done
echo "threads $threads, $repeats repeats; ns per particle-step, medians:"
awk -v sizes="$sizes" '
  function median(list,   values, n, i, j, swap) {
    n = split(list, values, " ")
    for (i = 2; i <= n; ++i)
      for (j = i; j > 1 && values[j - 1] + 0 > values[j] + 0; --j) { swap = values[j]; values[j] = values[j - 1]; values[j - 1] = swap }
    return n % 2 ? values[(n + 1) / 2] : (values[n / 2] + values[n / 2 + 1]) / 2
  }
  { costs[$2 "," $3] = costs[$2 "," $3] " " $4 }
  $3 == "base" { base_cost[$1 "," $2] = $4 }
  $3 == "new" { new_cost[$1 "," $2] = $4 }
  { if (($2 "," $3) in state && state[$2 "," $3] != $5) varies[$2] = 1; state[$2 "," $3] = $5 }
  END {
    count = split(sizes, scale, " ")
    printf "%8s %10s %10s %22s %12s\n", "scale", "base", "new", "new / base (median)", "end states"
    for (s = 1; s <= count; ++s) {
      list = ""
      for (key in new_cost) { split(key, part, ","); if (part[2] == scale[s] && (key in base_cost)) list = list " " new_cost[key] / base_cost[key] }
      b = median(costs[scale[s] ",base"]); n = median(costs[scale[s] ",new"])
      same = varies[scale[s]] ? "vary" : (state[scale[s] ",base"] == state[scale[s] ",new"] ? "identical" : "differ")
      printf "%8s %10.1f %10.1f %22.3f %12s\n", scale[s], b, n, median(list), same
      if (s == 1 || b > base_high) base_high = b; if (s == 1 || b < base_low) base_low = b
      if (s == 1 || n > new_high) new_high = n; if (s == 1 || n < new_low) new_low = n
    }
    printf "largest / smallest of the medians: base %.2f, new %.2f\n", base_high / base_low, new_high / new_low
  }' "$runs"
