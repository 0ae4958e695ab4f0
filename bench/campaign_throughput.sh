#!/usr/bin/env bash
# Benchmark (a): `chainlab run -j 2` (master, 2 worker processes, ZeroMQ, SQLite) against the same
# evaluations done in-process on 2 threads (bench/inprocess_campaign, one run at a time per thread).
# With a steps budget both make exactly the same applied evaluations, so the ratio of wall times is
# the ratio of throughputs. The distributed run is timed with speculation off (--speculation 1:
# target >= 0.97) and on (the default, auto: it fills the slots that idle at the end of the
# campaign; target >= 1.0). Verification is off in both (--verify none): the in-process run verifies
# nothing either.
# Usage: bench/campaign_throughput.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
CONFIG=bench/throughput.toml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

read -r evals steps inproc < <("$BUILD/bench/inprocess_campaign" "$CONFIG" 2)
echo "in-process: $evals evaluations, $steps steps in ${inproc} s ($(echo "$evals / $inproc" | bc -l | xargs printf '%.1f') evaluations/s)"
for speculation in 1 auto; do
  start=$(date +%s.%N)
  "$BUILD/cli/chainlab" run --db "$tmp/c-$speculation.db" --config "$CONFIG" -j 2 -q --verify none \
    --speculation "$speculation" > /dev/null 2> "$tmp/log"
  end=$(date +%s.%N)
  distributed=$(echo "$end - $start" | bc -l)
  run_evals=$(sqlite3 "$tmp/c-$speculation.db" "SELECT sum(evaluations) FROM runs")
  echo "chainlab run -j 2, speculation $speculation: $run_evals evaluations in $(printf '%.3f' "$distributed") s" \
    "($(echo "$run_evals / $distributed" | bc -l | xargs printf '%.1f') evaluations/s);" \
    "throughput ratio (distributed / in-process): $(echo "$inproc / $distributed" | bc -l | xargs printf '%.3f')"
done
