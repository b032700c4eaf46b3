#!/usr/bin/env bash
# The Åknes-scale benchmark of issue 8: configs/examples/aknes_scale.toml
# (2,600 balls of r = 5 to 7.5 m, 400 s simulated, balls deposit in the
# fjord) on THREADS threads (default 2), with sleeping balls (the scene's
# setting) and without, one after the other on the same machine. Prints the
# wall time of each run-out (summary.json's wall_time_s: stepping only, the
# packing is cached in RUNS/.talus-cache after the first run and not timed),
# their ratio, and the outcome figures side by side: what sleeping costs in
# accuracy and what it saves in time.
# Usage (from the repository root, after building talus):
#   bench/aknes_scale.sh [BUILD_DIR] [THREADS] [RUNS_DIR]
set -euo pipefail
build=${1:-build}
threads=${2:-2}
runs=${3:-runs/bench-aknes}
config=configs/examples/aknes_scale.toml

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "date: $(date -u +%Y-%m-%dT%H:%MZ); commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)"

# Packs the release once (cached), so that neither timed run pays for it.
mkdir -p "$runs"
"$build/talus" run "$config" -o "$runs/warm-up" --threads "$threads" --set time.duration=0.01 > "$runs/warm-up.log" 2>&1

# figure RUN KEY: the value of KEY in RUN/summary.json (one key per line there)
figure() { sed -n "s/^ *\"$2\": *\([^,]*\),*$/\1/p" "$1/summary.json"; }

"$build/talus" run "$config" -o "$runs/sleeping" --threads "$threads" > "$runs/sleeping.log" 2>&1
"$build/talus" run "$config" -o "$runs/awake" --threads "$threads" --set sleep.enabled=false > "$runs/awake.log" 2>&1

printf '%-34s %16s %16s\n' "figure" "sleeping" "no sleeping"
for key in wall_time_s steps neighbour_rebuilds particle_steps_per_s balls_asleep_end sleep_events wake_events \
           first_entry_time_s runout_duration_95_s travel_angle_mass_centre_deg travel_angle_farthest_5pct_deg \
           entered_mass_kg peak_entry_rate_kg_s energy_final_J; do
  printf '%-34s %16s %16s\n' "$key" "$(figure "$runs/sleeping" "$key")" "$(figure "$runs/awake" "$key")"
done
awk -v a="$(figure "$runs/sleeping" wall_time_s)" -v b="$(figure "$runs/awake" wall_time_s)" \
  'BEGIN {printf "run-out wall time without / with sleeping: %.2f\n", b / a}'
