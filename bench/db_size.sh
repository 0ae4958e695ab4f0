#!/usr/bin/env bash
# The database's size per run-hour of CPU, measured on a campaign, and projected to the `paper`
# preset (1400 runs x 18 CPU hours). Default: the demo preset.
# Usage: bench/db_size.sh [BUILD_DIR] [CONFIG]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
CONFIG=${2:-demo}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$BUILD/master/chainlab" run --db "$tmp/c.db" --config "$CONFIG" -q > /dev/null 2>&1
sqlite3 "$tmp/c.db" "PRAGMA wal_checkpoint(TRUNCATE); VACUUM;" > /dev/null
bytes=$(stat -c %s "$tmp/c.db")
sqlite3 -separator ' ' "$tmp/c.db" "SELECT count(*), sum(cpu_seconds_spent) / 3600.0, sum(evaluations) FROM runs" > "$tmp/q"
read -r runs hours evals < "$tmp/q"
echo "campaign $CONFIG: $runs runs, $evals evaluations, $(printf '%.4f' "$hours") CPU hours, $bytes bytes"
for t in lineage scaffold_events successes runs; do
  echo "  $t: $(sqlite3 "$tmp/c.db" "SELECT count(*) FROM $t") rows"
done
per_hour=$(echo "$bytes / $hours" | bc -l)
echo "bytes per run-hour: $(printf '%.0f' "$per_hour")"
echo "projected paper preset (1400 runs x 18 h): $(echo "$per_hour * 1400 * 18 / 1000000000" | bc -l | xargs printf '%.1f') GB"
