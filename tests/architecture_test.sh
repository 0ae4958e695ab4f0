#!/usr/bin/env bash
# The architecture the folders promise (README "Where things are"), checked on the sources:
#   common/    includes only common/                     (the shared contract and plumbing)
#   proto/     includes common/ and proto/               (the wire)
#   worker/    includes common/, proto/, worker/         (the simulation and the evaluator processes)
#   campaign/  includes common/, campaign/               (the campaign model: no database, no network)
#   store/     includes common/, campaign/, store/       (the campaign database: every SQL statement)
#   master/    includes common/, proto/, campaign/, store/, master/   (the process that runs a campaign)
#   dashboard/ includes common/, campaign/, store/, dashboard/       (a reader of a database: no master)
#   cli/       may include everything                    (the executable joins them)
# And: SQL statements only in store/ (no SQLite API, no raw SQL strings, no string literal holding an
# SQL statement's keywords, no .sql file elsewhere in the product's C++), and no ZeroMQ in common/,
# campaign/, store/ or dashboard/. Includes are matched in quotes or angle brackets, also as ../room/.
# Usage: tests/architecture_test.sh SOURCE_DIR. Prints every offending line; exit 1 if any.
set -u
cd "$1" || exit 2
status=0
folders="common proto worker campaign store master dashboard cli"
for folder in $folders; do
  [ -d "$folder" ] || { echo "no folder $folder/ (run from the source tree)"; exit 1; }
done
allow() {  # allow FOLDER ALLOWED...: FOLDER's quoted includes name only ALLOWED folders (or generated headers)
  local folder=$1
  shift
  local allowed=" $* "
  for other in $folders; do
    case "$allowed" in *" $other "*) continue ;; esac
    hits=$(grep -rnE --include='*.h' --include='*.cc' --include='*.in' \
      "^[[:space:]]*#[[:space:]]*include[[:space:]]*[\"<](\.\./)*$other/" "$folder" || true)
    if [ -n "$hits" ]; then
      echo "$folder/ must not include $other/:"
      echo "$hits"
      status=1
    fi
  done
}
allow common common
allow proto common proto
allow worker common proto worker
allow campaign common campaign
allow store common campaign store
allow master common proto campaign store master
allow dashboard common campaign store dashboard
allow cli $folders

# SQL only in store/: the SQLite API, and SQL keywords opening a string literal, anywhere else.
for folder in common proto worker campaign master dashboard cli; do
  hits=$(grep -rnE --include='*.h' --include='*.cc' --include='*.in' \
    -e 'sqlite3_|sqlite3\.h' -e 'R"sql\(' \
    -e '"[^"]*\b(SELECT|INSERT INTO|UPDATE [a-z_]+ SET|DELETE FROM|CREATE (TABLE|VIEW|INDEX|TEMP)|ALTER TABLE|DROP (TABLE|VIEW)|PRAGMA)\b' \
    "$folder" || true)
  hits+=$(find "$folder" -name '*.sql' | sed 's/$/: an SQL file/')
  if [ -n "$hits" ]; then
    echo "$folder/ holds SQL (every statement belongs in store/):"
    echo "$hits"
    status=1
  fi
done

# No ZeroMQ where no network belongs.
for folder in common campaign store dashboard; do
  hits=$(grep -rnE --include='*.h' --include='*.cc' -e 'zmq\.h|zmq::|zmq_' "$folder" || true)
  if [ -n "$hits" ]; then
    echo "$folder/ uses ZeroMQ (only proto/, worker/, master/ and cli/ may):"
    echo "$hits"
    status=1
  fi
done

[ $status -eq 0 ] && echo "architecture: include rules, SQL only in store/, no ZeroMQ in campaign/store/dashboard: hold"
exit $status
