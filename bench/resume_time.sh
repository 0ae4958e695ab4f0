#!/usr/bin/env bash
# Benchmark (c): the time to resume a 1400-run campaign to full speed. Runs the 1400-run null
# campaign for a few seconds, kills the master with SIGKILL, then restarts it on the same database
# and reports how long it takes until it listens again (open, check, load every run's state) and
# until it has applied 1400 results again (every run moving).
# Usage: bench/resume_time.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
B="$BUILD/cli/chainlab"
tmp=$(mktemp -d)
master=""; worker=""
cleanup() {
  [ -n "$worker" ] && kill -TERM "$worker" 2>/dev/null && wait "$worker" 2>/dev/null
  [ -n "$master" ] && kill -KILL "$master" 2>/dev/null && wait "$master" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT

start_master() {
  rm -f "$tmp/ep"
  "$B" master --db "$tmp/n.db" ${1:+--create --config "$1"} --bind 'tcp://127.0.0.1:*' --endpoint-file "$tmp/ep" \
    --allow-null --prefetch 512 --heartbeat-ms 200 2> "$tmp/master.log" &
  master=$!
  for _ in $(seq 600); do [ -f "$tmp/ep" ] && break; sleep 0.01; done
}
start_master bench/null_capacity.toml
"$B" worker --connect "$(cat "$tmp/ep")" -j 1 --null --master-timeout-ms 1000 --heartbeat-ms 200 2> "$tmp/worker.log" &
worker=$!
sleep 4
kill -KILL "$master"; wait "$master" 2>/dev/null || true; master=""
kill -TERM "$worker"; wait "$worker" 2>/dev/null || true; worker=""
before=$(sqlite3 "$tmp/n.db" "SELECT sum(evaluations) FROM runs")
echo "killed the master after $before committed evaluations; database $(du -h "$tmp/n.db" | cut -f1)"

t0=$(date +%s.%N)
start_master ""
t1=$(date +%s.%N)
"$B" worker --connect "$(cat "$tmp/ep")" -j 1 --null --heartbeat-ms 200 2> "$tmp/worker.log" &
worker=$!
target=$((before + 1400))
while :; do
  now=$(sqlite3 "$tmp/n.db" "SELECT sum(evaluations) FROM runs" 2>/dev/null || echo 0)
  [ "${now:-0}" -ge "$target" ] && break
  sleep 0.05
  if (( $(echo "$(date +%s.%N) - $t0 > 120" | bc -l) )); then echo "timed out"; exit 1; fi
done
t2=$(date +%s.%N)
echo "resume: listening again after $(echo "$t1 - $t0" | bc -l | xargs printf '%.3f') s; 1400 results applied and committed after $(echo "$t2 - $t0" | bc -l | xargs printf '%.3f') s"
