#!/usr/bin/env bash
# The database's size per run-hour of CPU, measured on a campaign and projected to the `paper` preset
# (1400 runs x 18 CPU hours). Prints two rates: over the whole campaign, and over the second half of
# each run's CPU time (rows written then, at the measured bytes per row of each table), which is the
# rate that continues; a short campaign's whole-campaign rate is dominated by its first minutes.
# Usage: bench/db_size.sh [BUILD_DIR] [CONFIG]        (default CONFIG: trials, the many-trial campaign)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
CONFIG=${2:-trials}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$BUILD/cli/chainlab" run --db "$tmp/c.db" --config "$CONFIG" -q > /dev/null 2>&1
sqlite3 "$tmp/c.db" "PRAGMA wal_checkpoint(TRUNCATE); VACUUM;" > /dev/null
db=$tmp/c.db
bytes=$(stat -c %s "$db")
q() { sqlite3 "$db" "$1"; }
runs=$(q "SELECT count(*) FROM runs")
hours=$(q "SELECT sum(cpu_seconds_spent) / 3600.0 FROM runs")
echo "campaign $CONFIG: $runs runs, $(q "SELECT sum(evaluations) FROM runs") evaluations, $(printf '%.4f' "$hours") CPU hours, $bytes bytes"
late=0
for t in lineage scaffold_events successes; do
  rows=$(q "SELECT count(*) FROM $t")
  used=$(q "SELECT coalesce(sum(pgsize - unused), 0) FROM dbstat WHERE name = '$t'")
  per_row=$(echo "if ($rows > 0) $used / $rows else 0" | bc -l)
  late_rows=$(q "SELECT count(*) FROM $t x JOIN runs r USING (run_id) WHERE x.cpu_seconds_spent > r.cpu_seconds_spent / 2")
  echo "  $t: $rows rows, $(printf '%.0f' "$per_row") bytes per row; $late_rows rows in the second half of the runs"
  late=$(echo "$late + $late_rows * $per_row" | bc -l)
done
late_hours=$(echo "$hours / 2" | bc -l)
whole=$(echo "$bytes / $hours" | bc -l)
rate=$(echo "$late / $late_hours" | bc -l)
fixed=$(echo "$(q "SELECT coalesce(sum(pgsize), 0) FROM dbstat WHERE name = 'runs'") / $runs" | bc -l)
echo "bytes per run-hour, whole campaign: $(printf '%.0f' "$whole") -> paper preset $(echo "$whole * 1400 * 18 / 1000000000" | bc -l | xargs printf '%.1f') GB"
echo "bytes per run-hour, second halves:  $(printf '%.0f' "$rate") -> paper preset $(echo "($rate * 18 + $fixed) * 1400 / 1000000000" | bc -l | xargs printf '%.1f') GB (plus $(printf '%.0f' "$fixed") bytes per run of state)"
# Successes cannot keep their early rate: each moves the target 1 cm, and the paper's best run
# reached 3 m in 18 hours (300 successes). Bounded at 500 successes per run, the rest at the
# second-half rate:
success_bytes=$(q "SELECT coalesce(sum(pgsize - unused), 0) FROM dbstat WHERE name = 'successes'")
success_rows=$(q "SELECT count(*) FROM successes")
late_success_rows=$(q "SELECT count(*) FROM successes x JOIN runs r USING (run_id) WHERE x.cpu_seconds_spent > r.cpu_seconds_spent / 2")
per_success=$(echo "if ($success_rows > 0) $success_bytes / $success_rows else 0" | bc -l)
other_rate=$(echo "($late - $late_success_rows * $per_success) / $late_hours" | bc -l)
echo "bounded (<= 500 successes per run, other rows at the second-half rate): $(echo "(500 * $per_success + $other_rate * 18 + $fixed) * 1400 / 1000000000" | bc -l | xargs printf '%.1f') GB"
