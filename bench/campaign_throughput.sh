#!/usr/bin/env bash
# Benchmark (a): `chainlab run -j 2` (master, 2 worker processes, ZeroMQ, SQLite) against the same
# evaluations done in-process on 2 threads (bench/inprocess_campaign, one run at a time per thread).
# With a steps budget both make exactly the same applied evaluations, so the ratio of wall times is
# the ratio of throughputs. The distributed run is timed with speculation off (--speculation 1:
# target >= 0.97) and on (the default, auto: it fills the slots that idle at the end of the
# campaign; target >= 1.0). Verification is off in both (--verify none): the in-process run verifies
# nothing either.
# The three are run one after the other, REPEATS times (alternating, so that the machine's noise,
# which here moves one run's CPU time by a quarter, falls on all alike); the ratios are of the
# medians. Each line also gives the CPU seconds the run used (user + system, all its processes).
# Usage: bench/campaign_throughput.sh [BUILD_DIR] [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
. bench/lib.sh
BUILD=${1:-build}
REPEATS=${2:-3}
CONFIG=bench/throughput.toml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Runs a command; prints "WALL CPU" (seconds) of it and its children.
timed() {
  /usr/bin/time -f '%e %U %S' -o "$tmp/time" "$@" > "$tmp/out" 2> "$tmp/log" || {
    cat "$tmp/log" >&2
    return 1
  }
  awk '{printf "%.3f %.2f\n", $1, $2 + $3}' "$tmp/time"
}

declare -A walls
for r in $(seq "$REPEATS"); do
  read -r wall cpu < <(timed "$BUILD/bench/inprocess_campaign" "$CONFIG" 2)
  read -r evals steps _ < "$tmp/out"
  walls[inprocess]="${walls[inprocess]:-} $wall"
  printf 'repeat %d, in-process: %d evaluations, %d steps in %s s (%s CPU s)\n' "$r" "$evals" "$steps" "$wall" "$cpu"
  for speculation in 1 auto; do
    rm -f "$tmp/c.db"*
    read -r wall cpu < <(timed "$BUILD/cli/chainlab" run --db "$tmp/c.db" --config "$CONFIG" -j 2 -q --verify none \
      --speculation "$speculation")
    run_evals=$(sqlite3 "$tmp/c.db" "SELECT sum(evaluations) FROM runs")
    walls[$speculation]="${walls[$speculation]:-} $wall"
    printf 'repeat %d, chainlab run -j 2, speculation %s: %d evaluations in %s s (%s CPU s)\n' "$r" "$speculation" \
      "$run_evals" "$wall" "$cpu"
  done
done
inproc=$(echo "${walls[inprocess]}" | median)
for speculation in 1 auto; do
  distributed=$(echo "${walls[$speculation]}" | median)
  echo "median: in-process ${inproc} s, chainlab run -j 2 with speculation $speculation ${distributed} s;" \
    "throughput ratio (distributed / in-process): $(echo "$inproc / $distributed" | bc -l | xargs printf '%.3f')"
done
