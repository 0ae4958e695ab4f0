#!/usr/bin/env bash
# The cost of verification (docs/verification.md): the same campaign with --verify none, adopted and
# all, one after the other on this machine (`chainlab run -j 2`): results computed per applied
# evaluation, extra evaluations against none, wall time against none, and the lineage hash (equal
# for all three: honest workers). `adopted` includes the config's spot checks (scheduler.verify_sample,
# 0.02 unless the config says otherwise). On one machine every confirmation is a self-confirmation:
# "confirmed" counts both kinds.
# Usage: bench/verify_cost.sh [BUILD_DIR] [CONFIG]    (CONFIG: a file or a preset; default the
#        one-run campaign bench/one_run.toml)
set -euo pipefail
cd "$(dirname "$0")/.."
. bench/lib.sh
BUILD=${1:-build}
CONFIG=${2:-bench/one_run.toml}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
declare -A wall results
for v in none adopted all; do
  wall[$v]=$(wall_seconds "$BUILD/cli/chainlab" run --db "$tmp/$v.db" --config "$CONFIG" -j 2 -q --verify "$v")
  applied=$(sqlite3 "$tmp/$v.db" "SELECT sum(evaluations) FROM runs")
  results[$v]=$(sqlite3 "$tmp/$v.db" "SELECT sum(evaluations) FROM workers")
  verified=$(sqlite3 "$tmp/$v.db" "SELECT sum(results_verified) + sum(results_self_confirmed) FROM workers")
  hash=$(lineage_hash "$BUILD" "$tmp/$v.db")
  printf 'verify %-7s %8.1f s  %7d applied  %7d results computed (%.3f per applied)  %6d confirmed  lineage %s\n' \
    "$v" "${wall[$v]}" "$applied" "${results[$v]}" "$(echo "${results[$v]} / $applied" | bc -l)" "$verified" "$hash"
done
for v in adopted all; do
  printf 'verify %s against none: %+.1f%% evaluations, wall time x%.2f\n' "$v" \
    "$(echo "100 * (${results[$v]} / ${results[none]} - 1)" | bc -l)" "$(echo "${wall[$v]} / ${wall[none]}" | bc -l)"
done
