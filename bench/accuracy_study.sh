#!/usr/bin/env bash
# The accuracy–cost study of bench/RESULTS.md ("Accuracy and cost") in one
# command: runs `talus bench accuracy` on the plan bench/accuracy_study.toml
# (the demo scene, every knob; one thread per run, one run at a time) into
# OUT_DIR (default runs/accuracy), then copies its tables and figures
# (accuracy_study.md, .json, accuracy_*.csv, accuracy_*.png) into
# bench/results/accuracy/, where RESULTS.md shows them. About an hour and a
# half of one core on the 2-core development machine (sessions 5 and 6: the
# 50,000-ball run alone an hour, the 20,000-ball run 13 minutes).
# Usage (from the repository root, after building talus):
#   bench/accuracy_study.sh [BUILD_DIR] [OUT_DIR] [-- extra talus bench arguments, e.g. --knob safety_factor]
set -euo pipefail
build=${1:-build}
out=${2:-runs/accuracy}
shift $(( $# < 2 ? $# : 2 ))
[[ "${1:-}" == "--" ]] && shift
OMP_NUM_THREADS=1 "$build/talus" bench accuracy --plan bench/accuracy_study.toml -o "$out" --threads 1 "$@"
mkdir -p bench/results/accuracy
cp "$out"/accuracy_study.md "$out"/accuracy_study.json "$out"/accuracy_*.csv "$out"/accuracy_*.png bench/results/accuracy/
echo "copied the study's tables and figures to bench/results/accuracy/"
