#!/usr/bin/env bash
# What the bench scripts share (sourced: `. "$(dirname "$0")/lib.sh"`).

# The median of the numbers on stdin (separated by spaces or newlines).
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

# Runs "$@" with its output discarded; prints its wall time in seconds. Fails as the command does.
wall_seconds() {
  local start end
  start=$(date +%s.%N)
  "$@" > /dev/null 2>&1 || return
  end=$(date +%s.%N)
  echo "$end - $start" | bc -l
}

# `chainlab status --lineage-hash` of database $2 with the chainlab of build folder $1.
lineage_hash() { "$1/cli/chainlab" status --db "$2" --lineage-hash; }
