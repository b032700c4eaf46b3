#!/usr/bin/env bash
# Talus and LIGGGHTS-PUBLIC 3.8 on the same scenes, on this machine, in one
# window: the issue's throughput targets are ratios to LIGGGHTS, and this
# VM's speed drifts by 20-30 % from one half hour to the next, so the two
# codes run alternately and each pair's ratio is what counts.
#
# For each scene (slope, pile) and each thread count (1, 2), REPEATS times:
# `talus bench SCENE --threads N`, then LIGGGHTS on the deck that
# `talus bench SCENE --liggghts-deck DIR` writes (the same balls, walls,
# stiffnesses, friction, damping, rolling resistance, time step and skin;
# bench/liggghts_deck.cpp says how each is translated), on N MPI ranks.
# LIGGGHTS' particle-steps/s is atoms x steps / "Loop time" of its timed run.
# Both codes' end states (kinetic energy, sum of coordinates) are printed:
# the same scene, so they should be alike, not equal.
#
# Usage (from the repository root, after building talus):
#   bench/liggghts_side_by_side.sh [BUILD_DIR] [REPEATS] [SCENES]
# BUILD_DIR defaults to build, REPEATS to 2, SCENES to "slope pile".
# LIGGGHTS=/path/to/liggghts picks another LIGGGHTS binary (a build of your
# own: bench/tools/build-liggghts.sh); without it the Debian package is
# installed if missing (scripts/install-deps.sh --with-liggghts).
# TALUS_SKIN=M and LIGGGHTS_SKIN=M run each code at another neighbour skin (m)
# than the scene's 0.1 m: the skin is a numerical setting, and each code has
# its own best (RESULTS, sessions 15 and 21: 0.2 m for Talus, 0.3 m for
# LIGGGHTS on the slope).
set -euo pipefail
build=${1:-build}
repeats=${2:-2}
scenes=${3:-slope pile}
talus="$build/talus"
talus_skin=(${TALUS_SKIN:+--skin "$TALUS_SKIN"})
liggghts_skin=(${LIGGGHTS_SKIN:+--skin "$LIGGGHTS_SKIN"})
[[ -x "$talus" ]] || { echo "liggghts_side_by_side: no $talus; build first (cmake --build $build --target talus)" >&2; exit 2; }
if [[ -z "${LIGGGHTS:-}" ]]; then
  command -v liggghts > /dev/null || bash "$(dirname "$0")/../scripts/install-deps.sh" --with-liggghts
  LIGGGHTS=$(command -v liggghts)
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # CI and the VMs run as root
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# liggghts_rate DECK RANKS: runs the deck, prints "particle-steps/s kinetic-energy checksum"
liggghts_rate() {
  local deck=$1 ranks=$2 log
  log="$work/log.$(basename "$deck").$ranks"
  (cd "$deck" && mpirun --bind-to core -np "$ranks" "$LIGGGHTS" -in in.talus -log none > "$log" 2>&1) ||
    { echo "liggghts_side_by_side: LIGGGHTS failed on $deck; its output:" >&2; tail -20 "$log" >&2; exit 1; }
  # The last "Loop time of T on P procs for S steps with A atoms" is the timed run.
  awk '/^Loop time of/ {rate = $12 * $9 / $4}
       /^end state:/ {energy = $5; checksum = $9}
       END {printf "%.4g %.6g %.10g\n", rate, energy, checksum}' "$log"
}

# talus_rate SCENE THREADS: prints "particle-steps/s kinetic-energy checksum"
talus_rate() {
  "$talus" bench "$1" --threads "$2" "${talus_skin[@]}" | awk '/^end state:/ {energy = $5; checksum = $9}
    /^particle-steps\/s:/ {rate = $2} END {printf "%.4g %.6g %.10g\n", rate, energy, checksum}'
}

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "date: $(date -u +%Y-%m-%dT%H:%MZ); talus: $(git -C "$(dirname "$0")/.." rev-parse --short HEAD 2> /dev/null || echo unknown); LIGGGHTS: $LIGGGHTS"
echo "neighbour skins (m): talus ${TALUS_SKIN:-as the scene}, LIGGGHTS ${LIGGGHTS_SKIN:-as the scene}"
printf '%-6s %7s %4s %12s %12s %7s   %-30s %-30s\n' scene threads run talus liggghts ratio "talus end (J, m)" "liggghts end (J, m)"
for scene in $scenes; do
  "$talus" bench "$scene" "${liggghts_skin[@]}" --liggghts-deck "$work/$scene" > /dev/null
  for threads in 1 2; do
    for ((r = 1; r <= repeats; ++r)); do
      read -r t_rate t_energy t_checksum < <(talus_rate "$scene" "$threads")
      read -r l_rate l_energy l_checksum < <(liggghts_rate "$work/$scene" "$threads")
      printf '%-6s %7d %4d %12.4g %12.4g %7.2f   %-30s %-30s\n' "$scene" "$threads" "$r" "$t_rate" "$l_rate" \
        "$(awk -v a="$t_rate" -v b="$l_rate" 'BEGIN {print a / b}')" "$t_energy $t_checksum" "$l_energy $l_checksum"
    done
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
