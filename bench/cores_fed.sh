#!/usr/bin/env bash
# Master capacity with speculation, as cores fed: the evaluations per second the master applies
# (bench/master_capacity.sh, null evaluators) divided by what one real evaluator core does at
# 100-step quadruped evaluations (evaluation_bench, measured in the same run). Three scenarios:
#   1400 runs, 2 null processes (no speculation needed: more runs than slots)
#   1 run, 64 null slots (one process announcing 64), speculation 64
#   1400 runs, 5600 null slots (2 processes x 2800), speculation 4
# Usage: bench/cores_fed.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
core=$("$BUILD/bench/evaluation_bench" --benchmark_filter='BM_Evaluate/hexapod:0/steps:100/' --benchmark_format=csv 2>/dev/null |
  python3 -c 'import csv, sys
rows = [r for r in csv.reader(l for l in sys.stdin if "," in l)]
head = rows[0]; row = rows[1]
print(row[head.index("evals/s")])')
echo "one evaluator core: $(printf '%.1f' "$core") evaluations/s (quadruped, 100 steps)"
report() {  # report LABEL ARGS...
  local label=$1; shift
  local line
  line=$(bench/master_capacity.sh "$BUILD" "$@")
  local rate
  rate=$(echo "$line" | sed -E 's/master capacity: ([0-9]+) evaluations.*/\1/')
  echo "$label: $line"
  echo "  = $(echo "$rate / $core" | bc -l | xargs printf '%.0f') cores fed"
}
report "1400 runs, 2 null processes" 2 bench/null_capacity.toml auto 1
report "1 run, 64 null slots" 1 bench/one_run_null.toml 64 64
report "1400 runs, 5600 null slots, K = 4" 2 bench/null_capacity.toml 4 2800
