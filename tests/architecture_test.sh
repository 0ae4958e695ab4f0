#!/usr/bin/env bash
# The architecture the folders promise (README "Where things are"), checked on the sources:
#   common/  includes only common/           (the shared contract and plumbing)
#   proto/   includes common/ and proto/     (the wire)
#   worker/  never includes master/ or cli/  (the simulation and the evaluator processes)
#   master/  never includes worker/ or cli/  (the campaign side: no simulator)
#   cli/     may include everything          (the executable joins them)
# Usage: tests/architecture_test.sh SOURCE_DIR. Prints every offending line; exit 1 if any.
set -u
cd "$1" || exit 2
status=0
check() {  # check FOLDER FORBIDDEN_PREFIX...
  local folder=$1
  shift
  for prefix in "$@"; do
    hits=$(grep -rn --include='*.h' --include='*.cc' "#include \"$prefix/" "$folder" || true)
    if [ -n "$hits" ]; then
      echo "$folder/ must not include $prefix/:"
      echo "$hits"
      status=1
    fi
  done
}
check common proto worker master cli
check proto worker master cli
check worker master cli
check master worker cli
[ $status -eq 0 ] && echo "architecture: common <- proto <- {worker, master} <- cli holds"
exit $status
