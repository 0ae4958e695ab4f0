#!/usr/bin/env bash
# The cost of pinning glibc's libm choice (README, "Determinism"): evaluation_bench's quadruped and
# hexapod evaluations, alternately with glibc's own choice for this CPU (CHAINLAB_NATIVE_LIBM=1) and
# pinned (the default), ROUNDS rounds in one run, so that the machine's drift hits both alike. Prints
# each round's ms per evaluation and the median ratio pinned / native per benchmark.
# Usage: bench/numerics_cost.sh [BUILD_DIR] [ROUNDS]    (default build, 3)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
ROUNDS=${2:-3}
FILTER='BM_Evaluate/hexapod:[01]/steps:1000|BM_ScriptedWalk/hexapod:[01]'
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for round in $(seq "$ROUNDS"); do
  for kind in native pinned; do
    if [ "$kind" = native ]; then env CHAINLAB_NATIVE_LIBM=1 "$BUILD/bench/evaluation_bench" \
      --benchmark_filter="$FILTER" --benchmark_format=csv 2>/dev/null >"$tmp/$kind.$round.csv"
    else "$BUILD/bench/evaluation_bench" --benchmark_filter="$FILTER" --benchmark_format=csv \
      2>/dev/null >"$tmp/$kind.$round.csv"
    fi
  done
done
python3 bench/bench_rounds.py "$tmp" "$ROUNDS" native pinned
