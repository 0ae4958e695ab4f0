#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: install what is missing, build the chainlab
# executable alone (no tests, no benchmarks), install it, run the demo campaign on this machine
# (master and local worker processes) into demo.db (SQLite), write its report (the paper's figures:
# demo-report/report.md) and print the command that shows it live in a browser.
# Running it again resumes the campaign if it was interrupted, or only reports it if it is done.
# Usage: deploy/run-main.sh [DB [REPORT_DIR]]          (environment: PREFIX, JOBS)
set -euo pipefail
cd "$(dirname "$0")/.."
DB=${1:-demo.db}
REPORT=${2:-demo-report}
BUILD_WHAT=main deploy/build.sh
PREFIX=${PREFIX:-/usr/local}
"$PREFIX/bin/chainlab" run --db "$DB" --config demo   # creates the demo campaign in DB, or resumes it
"$PREFIX/bin/chainlab" report --db "$DB" --out "$REPORT"
echo "run-main: the campaign is in $DB (sqlite3 $DB 'SELECT * FROM run_state'); its report is $REPORT/report.md"
echo "run-main: watch it in a browser, and replay any success in 3D:"
echo "    $PREFIX/bin/chainlab dashboard --db $DB      # then open http://127.0.0.1:8080/"
