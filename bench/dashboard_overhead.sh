#!/usr/bin/env bash
# Benchmark: a master's throughput with `chainlab dashboard` polling the campaign's database every
# 0.5 s (the page's requests: /api/campaign, /api/fig4, /api/runs, /api/runs/0) against without it.
# The same steps-budget campaign (bench/throughput.toml) runs ROUNDS times each way, alternating;
# with a steps budget every run makes the same evaluations, so the ratio of wall times is the ratio
# of throughputs (target >= 0.98). Only 127.0.0.1 is contacted; every loop is bounded.
# Usage: bench/dashboard_overhead.sh [BUILD_DIR]        (environment: ROUNDS, default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
CHAINLAB=$BUILD/cli/chainlab
CONFIG=bench/throughput.toml
ROUNDS=${ROUNDS:-2}
POLL_SECONDS=0.5
MAX_POLLS=2400  # 20 minutes of polling at most
tmp=$(mktemp -d)
dash_pid=""
poll_pid=""
cleanup() {
  [ -n "$poll_pid" ] && kill "$poll_pid" 2>/dev/null || true
  [ -n "$dash_pid" ] && kill "$dash_pid" 2>/dev/null || true
  wait 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT

# One campaign; with "dashboard", a dashboard polled every 0.5 s while it runs. Prints the wall time.
campaign() {
  local mode=$1 db=$tmp/$1-$2.db
  local start end
  start=$(date +%s.%N)
  "$CHAINLAB" run --db "$db" --config "$CONFIG" -j 2 -q > /dev/null 2> "$tmp/run.log" &
  local run_pid=$!
  if [ "$mode" = dashboard ]; then
    for _ in $(seq 200); do  # the campaign row is committed within a second
      [ -f "$db" ] && [ "$(sqlite3 "file:$db?mode=ro" 'SELECT count(*) FROM campaign' 2>/dev/null)" = 1 ] && break
      sleep 0.05
    done
    "$CHAINLAB" dashboard --db "$db" --bind 127.0.0.1:0 > "$tmp/dash.out" 2> "$tmp/dash.err" &
    dash_pid=$!
    local port=""
    for _ in $(seq 200); do
      port=$(grep -o '127.0.0.1:[0-9]*' "$tmp/dash.out" 2>/dev/null | head -1 | cut -d: -f2) && [ -n "$port" ] && break
      sleep 0.05
    done
    [ -n "$port" ] || { echo "the dashboard did not start: $(cat "$tmp/dash.err")" >&2; exit 1; }
    # One client on one keep-alive connection, as a browser tab is (a curl per request would cost
    # more CPU than the dashboard itself).
    /usr/bin/python3 - "$port" "$POLL_SECONDS" "$MAX_POLLS" > "$tmp/poll.log" 2>&1 <<'PY' &
import http.client, sys, time
port, interval, polls = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
conn = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
answered = 0
for _ in range(polls):
    for path in ("/api/campaign", "/api/fig4", "/api/runs", "/api/runs/0"):
        try:
            conn.request("GET", path, headers={"Accept-Encoding": "gzip"})
            conn.getresponse().read()
            answered += 1
        except (OSError, http.client.HTTPException):
            conn.close()
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
    print(answered, flush=True)
    time.sleep(interval)
PY
    poll_pid=$!
  fi
  wait "$run_pid"
  end=$(date +%s.%N)
  if [ "$mode" = dashboard ]; then
    kill "$poll_pid" "$dash_pid"
    wait "$poll_pid" "$dash_pid" 2>/dev/null || true
    poll_pid="" dash_pid=""
  fi
  echo "$end - $start" | bc -l
}

evaluations=""
total_without=0 total_with=0
for round in $(seq "$ROUNDS"); do
  without=$(campaign plain "$round")
  with=$(campaign dashboard "$round")
  evaluations=$(sqlite3 "$tmp/plain-$round.db" "SELECT sum(evaluations) FROM runs")
  printf 'round %d: without a dashboard %.2f s, with one polled every %s s %.2f s (%s requests answered; ratio %.3f)\n' \
    "$round" "$without" "$POLL_SECONDS" "$with" "$(tail -1 "$tmp/poll.log")" "$(echo "$without / $with" | bc -l)"
  total_without=$(echo "$total_without + $without" | bc -l)
  total_with=$(echo "$total_with + $with" | bc -l)
done
printf 'evaluations per campaign: %d; throughput without %.1f/s, with %.1f/s\n' "$evaluations" \
  "$(echo "$evaluations * $ROUNDS / $total_without" | bc -l)" "$(echo "$evaluations * $ROUNDS / $total_with" | bc -l)"
printf 'throughput ratio (with dashboard / without): %.3f\n' "$(echo "$total_without / $total_with" | bc -l)"
