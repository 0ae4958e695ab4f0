#!/usr/bin/env bash
# Speculation on one run (docs/speculation.md): `chainlab run -j 2` of one quadruped run at d = 0
# (bench/one_run.toml, steps budget) with --speculation 1 and 2, one after the other, REPEATS times
# each (alternating, so that the machine's noise falls on both alike); prints each wall time, the
# median ratio K=1 / K=2 (target >= 1.8) and the lineage hashes (they must be equal).
# Usage: bench/speculation_speedup.sh [BUILD_DIR] [REPEATS] [CONFIG]   (environment: VERIFY, the
#        --verify of both runs; default the config's, adopted)
set -euo pipefail
cd "$(dirname "$0")/.."
. bench/lib.sh
BUILD=${1:-build}
REPEATS=${2:-3}
CONFIG=${3:-bench/one_run.toml}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
declare -A times hashes
for r in $(seq "$REPEATS"); do
  for k in 1 2; do
    rm -f "$tmp/k$k.db"*
    t=$(wall_seconds "$BUILD/cli/chainlab" run --db "$tmp/k$k.db" --config "$CONFIG" -j 2 -q --speculation "$k" \
      ${VERIFY:+--verify "$VERIFY"})
    times[$k]="${times[$k]:-} $t"
    hashes[$k]=$(lineage_hash "$BUILD" "$tmp/k$k.db")
    useful=$(sqlite3 "$tmp/k$k.db" "SELECT CASE WHEN total(speculative_dispatched) > 0 THEN printf('%.0f%% of the speculative evaluations applied', 100.0 * total(speculative_applied) / total(speculative_dispatched)) ELSE 'no speculation' END FROM runs")
    printf 'repeat %d, speculation %d: %.2f s, lineage %s, %s\n' "$r" "$k" "$t" "${hashes[$k]}" "$useful"
  done
done
m1=$(echo "${times[1]}" | median)
m2=$(echo "${times[2]}" | median)
echo "median wall time: speculation 1 $(printf '%.2f' "$m1") s, speculation 2 $(printf '%.2f' "$m2") s; ratio $(echo "$m1 / $m2" | bc -l | xargs printf '%.2f')"
[ "${hashes[1]}" = "${hashes[2]}" ] && echo "lineage hashes equal: ${hashes[1]}" || { echo "LINEAGE HASHES DIFFER"; exit 1; }
