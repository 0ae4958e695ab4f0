#!/usr/bin/env bash
# The cost of pinning glibc's libm choice (README, "Determinism"): evaluation_bench's quadruped and
# hexapod evaluations, alternately with glibc's own choice for this CPU (CHAINLAB_NATIVE_LIBM=1) and
# pinned (the default), ROUNDS rounds in one run, so that the machine's drift hits both alike. Prints
# each round's ms per evaluation and the median ratio pinned / native per benchmark.
# Usage: bench/numerics_cost.sh [BUILD_DIR] [ROUNDS]    (default build, 3)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
ROUNDS=${2:-3}
FILTER='BM_Evaluate/hexapod:[01]/steps:1000|BM_ScriptedWalk/hexapod:[01]'
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for round in $(seq "$ROUNDS"); do
  for kind in native pinned; do
    if [ "$kind" = native ]; then env CHAINLAB_NATIVE_LIBM=1 "$BUILD/bench/evaluation_bench" \
      --benchmark_filter="$FILTER" --benchmark_format=csv 2>/dev/null >"$tmp/$kind.$round.csv"
    else "$BUILD/bench/evaluation_bench" --benchmark_filter="$FILTER" --benchmark_format=csv \
      2>/dev/null >"$tmp/$kind.$round.csv"
    fi
  done
done
python3 - "$tmp" "$ROUNDS" <<'PY'
import csv, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
names = {"hexapod:0": "quadruped", "hexapod:1": "hexapod"}
times = {}
for kind in ("native", "pinned"):
    for r in range(1, rounds + 1):
        with open(f"{tmp}/{kind}.{r}.csv") as f:
            rows = [row for row in csv.reader(f) if row and row[0].startswith("BM_")]
        for row in rows:
            name = row[0]
            for k, v in names.items():
                name = name.replace(k, v)
            times.setdefault(name.split("/min_time")[0], {}).setdefault(kind, []).append(float(row[3]))  # cpu_time, ms
for name, t in times.items():
    ratios = [p / n for n, p in zip(t["native"], t["pinned"])]
    print(f"{name:40s} native {' '.join(f'{x:7.2f}' for x in t['native'])} ms | pinned "
          f"{' '.join(f'{x:7.2f}' for x in t['pinned'])} ms | pinned/native median {statistics.median(ratios):.3f}")
PY
