#!/usr/bin/env bash
# Benchmark (b): the master's own capacity. Null evaluators (`chainlab worker --null`) answer
# instantly with synthetic results, so evaluations per second measure the master alone: dispatch,
# hill climbers, mutation, encoding, ZeroMQ and SQLite commits.
# Usage: bench/master_capacity.sh [BUILD_DIR] [NULL_PROCESSES] [CONFIG] [SPECULATION] [NULL_CAPACITY]
#   CONFIG       default bench/null_capacity.toml (the paper's 1400 runs, small steps budget)
#   SPECULATION  --speculation of the master: auto (default), 1 (none), or K
#   NULL_CAPACITY slots each null evaluator process announces (default 1): one process stands in
#                for that many cores
# Prints the evaluations applied per second, and with speculation the ones dispatched (applied plus
# wasted) per second.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
PROCESSES=${2:-1}
CONFIG=${3:-bench/null_capacity.toml}
SPECULATION=${4:-auto}
CAPACITY=${5:-1}
B="$BUILD/cli/chainlab"
tmp=$(mktemp -d)
master=""; worker=""
cleanup() {
  [ -n "$worker" ] && kill -TERM "$worker" 2>/dev/null && wait "$worker" 2>/dev/null
  [ -n "$master" ] && kill -TERM "$master" 2>/dev/null && wait "$master" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT

# Verification off (--verify none): confirming null results would measure verification, not dispatch
# (bench/verify_cost.sh measures verification).
"$B" master --db "$tmp/n.db" --create --config "$CONFIG" --bind 'tcp://127.0.0.1:*' --endpoint-file "$tmp/ep" --allow-null \
  --prefetch 512 -q --speculation "$SPECULATION" --verify none > "$tmp/master.out" 2> "$tmp/master.log" &
master=$!
for _ in $(seq 100); do [ -f "$tmp/ep" ] && break; sleep 0.1; done
"$B" worker --connect "$(cat "$tmp/ep")" -j "$PROCESSES" --null --null-capacity "$CAPACITY" 2> "$tmp/worker.log" &
worker=$!
wait "$master"; master=""
line=$(grep "campaign complete" "$tmp/master.log")
evals=$(echo "$line" | sed -E 's/.*complete: ([0-9]+) evaluations in ([0-9.]+) s.*/\1/')
secs=$(echo "$line" | sed -E 's/.*complete: ([0-9]+) evaluations in ([0-9.]+) s.*/\2/')
wasted=$(sqlite3 "$tmp/n.db" "SELECT total(speculative_wasted) FROM runs" | cut -d. -f1)
runs=$(sqlite3 "$tmp/n.db" "SELECT count(*) FROM runs")
echo "master capacity: $(echo "$evals / $secs" | bc -l | xargs printf '%.0f') evaluations/s applied," \
  "$(echo "($evals + $wasted) / $secs" | bc -l | xargs printf '%.0f') dispatched ($runs runs, $PROCESSES null process(es)" \
  "x $CAPACITY slot(s), speculation $SPECULATION; $evals applied, $wasted wasted in $secs s)"
