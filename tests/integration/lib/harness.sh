# Shell helpers shared by the shell integration tests (slurm/, ssh/, systemd/). Source it after
# setting TEST_NAME; it defines no traps and starts nothing.
#
#   log MSG...                 a line with the test's name and the seconds since it started
#   fail MSG...                log "FAIL: MSG" and exit 1 (the caller's EXIT trap cleans up)
#   alive PID                  true while PID runs (a zombie does not count)
#   wait_gone PID SECONDS      wait for PID to end; false if it still runs then
#   stop_pid PID SECONDS       SIGTERM, then SIGKILL after SECONDS; only PIDs the test started
#   wait_for_line FILE ERE SECONDS [PID]
#                              wait for a line matching ERE in FILE; fail after SECONDS, or as soon
#                              as PID (if given) has ended
#   elapsed SINCE              seconds since SINCE (a `date +%s.%N`), one decimal
#   sql DB QUERY               sqlite3 with a busy timeout (the master writes meanwhile, in WAL)
#   require_root WHY           fail (not skip) unless root
#   require_tools TOOL...      fail (not skip) naming every missing tool and the package set that
#                              brings it (deploy/install-deps.sh)
#   reference_run DIR CONFIG   the campaign CONFIG run locally (`chainlab run -j 2`, loopback) into
#                              DIR/reference.db within REFERENCE_DEADLINE_S; sets REF_HASH to its
#                              lineage hash (needs CHAINLAB); fails the test if it fails
#   remove_tmp DIR KEEP        removes DIR unless KEEP is 1; appends "dir:DIR" to LEFT if it remains
#   show_logs DIR FILE...      the last 25 lines of each non-empty FILE (named relative to DIR): what a
#                              failed test prints before it cleans up

HARNESS_T0=${HARNESS_T0:-$(date +%s.%N)}

elapsed() { printf '%.1f' "$(echo "$(date +%s.%N) - $1" | bc)"; }
log() { printf '[%s %6.1fs] %s\n' "${TEST_NAME:-test}" "$(echo "$(date +%s.%N) - $HARNESS_T0" | bc)" "$*"; }
fail() {
  log "FAIL: $*"
  exit 1
}

alive() {
  local state
  [ -n "${1:-}" ] && [ -r "/proc/$1/stat" ] || return 1
  state=$(sed -E 's/^.*\) (.).*$/\1/' "/proc/$1/stat" 2>/dev/null) || return 1
  [ -n "$state" ] && [ "$state" != Z ] && [ "$state" != X ]
}

wait_gone() {
  local pid=$1 deadline
  deadline=$(($(date +%s%N) + $2 * 1000000000))
  while alive "$pid"; do
    [ "$(date +%s%N)" -lt "$deadline" ] || return 1
    sleep 0.05
  done
}

stop_pid() {
  local pid=$1 grace=$2
  alive "$pid" || return 0
  kill -TERM "$pid" 2>/dev/null || true
  if ! wait_gone "$pid" "$grace"; then
    log "cleanup: pid $pid ignored SIGTERM for ${grace}s: SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
    wait_gone "$pid" 5 || log "cleanup: pid $pid survives SIGKILL"
  fi
}

wait_for_line() {
  local file=$1 pattern=$2 limit=$3 pid=${4:-} deadline
  deadline=$(($(date +%s%N) + limit * 1000000000))
  until grep -Eq -- "$pattern" "$file" 2>/dev/null; do
    [ "$(date +%s%N)" -lt "$deadline" ] || fail "no line /$pattern/ in $(basename "$file") after ${limit}s"
    if [ -n "$pid" ] && ! alive "$pid"; then fail "pid $pid ended before /$pattern/ appeared in $(basename "$file")"; fi
    sleep 0.05
  done
}

sql() { sqlite3 -cmd ".timeout 5000" "$1" "$2"; }

require_root() {
  [ "$(id -u)" -eq 0 ] || fail "needs root ($1); CI runs as root"
}

require_tools() {
  local tool missing=()
  for tool in "$@"; do command -v "$tool" >/dev/null 2>&1 || missing+=("$tool"); done
  [ ${#missing[@]} -eq 0 ] || fail "missing: ${missing[*]} (deploy/install-deps.sh installs them)"
}

reference_run() {
  local dir=$1 config=$2 start
  log "reference: chainlab run -j 2 (local, loopback)"
  start=$(date +%s.%N)
  timeout -k 10 "$REFERENCE_DEADLINE_S" "$CHAINLAB" run --db "$dir/reference.db" --config "$config" -j 2 -q \
    >"$dir/reference.log" 2>&1 || fail "the local reference campaign failed or took more than ${REFERENCE_DEADLINE_S}s"
  REF_HASH=$("$CHAINLAB" status --db "$dir/reference.db" --lineage-hash)
  [ -n "$REF_HASH" ] || fail "empty reference lineage hash"
  log "reference: $(elapsed "$start") s, lineage hash $REF_HASH"
}

remove_tmp() {
  local dir=$1 keep=$2
  [ -n "$dir" ] && [ -d "$dir" ] || return 0
  if [ "$keep" = 1 ]; then echo "cleanup: kept $dir"; else rm -rf -- "$dir"; fi
  if [ -d "$dir" ] && [ "$keep" != 1 ]; then LEFT+=("dir:$dir"); fi
}

show_logs() {
  local dir=$1 f
  shift
  for f in "$@"; do
    [ -s "$f" ] || continue
    echo "----- last lines of ${f#"$dir"/} -----"
    tail -n 25 "$f"
  done
}
