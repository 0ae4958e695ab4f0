#!/usr/bin/env bash
# Remakes docs/report/ (the demo campaign's report): runs the demo campaign into DB (default
# /tmp/chainlab-demo/demo.db; resumed if it is there, so a finished one is only reported), then writes
# its report. Uses build/cli/chainlab if it exists, else chainlab on the PATH.
# Usage: analysis/demo-report.sh [DB]
set -euo pipefail
cd "$(dirname "$0")/.."
db=${1:-/tmp/chainlab-demo/demo.db}
mkdir -p "$(dirname "$db")"
chainlab=build/cli/chainlab
[ -x "$chainlab" ] || chainlab=$(command -v chainlab)
"$chainlab" run --db "$db" --config demo -q
# report.py replaces its own files (report.md, fig*.png) and leaves docs/report/README.md alone.
"$chainlab" report --db "$db" --out docs/report
