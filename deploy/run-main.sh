#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: install what is missing, build, install, then run
# the demo campaign on this machine (master and local worker processes) into demo.db (SQLite).
# Running it again resumes the campaign if it was interrupted, or prints its summary if it is done.
# Usage: deploy/run-main.sh [DB]          (environment: PREFIX, JOBS)
set -euo pipefail
cd "$(dirname "$0")/.."
DB=${1:-demo.db}
deploy/build.sh
PREFIX=${PREFIX:-/usr/local}
"$PREFIX/bin/chainlab" run --db "$DB"
echo "run-main: the campaign is in $DB; query it with: sqlite3 $DB 'SELECT * FROM run_state'"
