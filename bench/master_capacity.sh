#!/usr/bin/env bash
# Benchmark (b): the master's own capacity. Null evaluators (`chainlab worker --null`) answer
# instantly with synthetic results, so evaluations per second measure the master alone: dispatch,
# hill climbers, mutation, encoding, ZeroMQ and SQLite commits. Target: >= 100,000 per second.
# Usage: bench/master_capacity.sh [BUILD_DIR] [NULL_PROCESSES]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
PROCESSES=${2:-1}
B="$BUILD/cli/chainlab"
tmp=$(mktemp -d)
master=""; worker=""
cleanup() {
  [ -n "$worker" ] && kill -TERM "$worker" 2>/dev/null && wait "$worker" 2>/dev/null
  [ -n "$master" ] && kill -TERM "$master" 2>/dev/null && wait "$master" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT

"$B" master --db "$tmp/n.db" --config bench/null_capacity.toml --bind 'tcp://127.0.0.1:*' \
  --endpoint-file "$tmp/ep" --allow-null --prefetch 512 -q 2> "$tmp/master.log" &
master=$!
for _ in $(seq 100); do [ -f "$tmp/ep" ] && break; sleep 0.1; done
"$B" worker --connect "$(cat "$tmp/ep")" -j "$PROCESSES" --null 2> "$tmp/worker.log" &
worker=$!
wait "$master"; master=""
grep "campaign complete" "$tmp/master.log" | sed 's/.*campaign complete: //'
line=$(grep "campaign complete" "$tmp/master.log")
evals=$(echo "$line" | sed -E 's/.*complete: ([0-9]+) evaluations in ([0-9.]+) s.*/\1/')
secs=$(echo "$line" | sed -E 's/.*complete: ([0-9]+) evaluations in ([0-9.]+) s.*/\2/')
echo "master capacity: $(echo "$evals / $secs" | bc -l | xargs printf '%.0f') evaluations/s with $PROCESSES null evaluator process(es)"
