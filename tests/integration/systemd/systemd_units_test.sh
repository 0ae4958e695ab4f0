#!/usr/bin/env bash
# The systemd units of deploy/systemd/, checked two ways:
#   1. `systemd-analyze verify` on temp copies whose ExecStart points at the built binary and whose
#      EnvironmentFile points at the example env files: exit 0 and not one warning (an unknown key
#      is only a warning to systemd; here it fails). `systemd-analyze security --offline` must rate
#      both units at most 2.5 ("OK").
#   2. The units' command lines, expanded from env files by this script the way systemd does for
#      the forms they use (${VAR} one word, $VAR split into words, an empty $VAR none), run for real
#      on loopback: the master starts (on the campaign made once by `chainlab create`, the README's
#      creating step) and listens, the worker joins it, the ExecStartPre warnings appear exactly
#      when there are no keys, SIGTERM stops the worker (0) and the master (130, which the unit
#      declares a success).
#   3. Each unit's command line with a typo in its arguments (an unknown flag, a bad value, a missing
#      database, a malformed endpoint) exits with a code the unit does not restart on (0, its
#      SuccessExitStatus or its RestartPreventExitStatus; docs/exit-codes.md), and a worker that gave
#      up too: a typo never makes a restart loop.
#
#   systemd_units_test.sh /path/to/chainlab
#
# Fails (does not skip) when systemd-analyze is missing: install-deps.sh installs systemd.
# The pair runs keyed (CHAINLAB_*_AUTH with keys from `chainlab keygen`; a binary without it fails
# the test), or with --insecure when CL_SYSTEMD_CURVE=0. Keyed, a second worker whose key is not on
# the allow-list must exit 3, and the worker unit must restart on 3 (its key may be listed later),
# after a long RestartSec.
set -euo pipefail
TEST_NAME=systemd
source "$(dirname "$0")/../lib/harness.sh"

[ $# -ge 1 ] || { echo "usage: $0 /path/to/chainlab" >&2; exit 2; }
CHAINLAB=$(readlink -f "$1")
[ -x "$CHAINLAB" ] || { echo "$0: $1 is not an executable" >&2; exit 2; }
UNITS=$(cd "$(dirname "$0")/../../../deploy/systemd" && pwd)
require_tools systemd-analyze sqlite3 bc

TMP="" MASTER_PID="" WORKER_PID="" STRANGER_PID=""
cleanup() {
  local rc=$?
  set +e
  trap - EXIT INT TERM
  stop_pid "$WORKER_PID" 10
  stop_pid "$STRANGER_PID" 10
  stop_pid "$MASTER_PID" 10
  if [ "$rc" -ne 0 ] && [ -n "$TMP" ]; then
    for f in "$TMP"/*.log; do [ -s "$f" ] && { echo "----- $(basename "$f") -----"; tail -n 20 "$f"; }; done
  fi
  [ -z "$TMP" ] || rm -rf -- "$TMP"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
TMP=$(mktemp -d /tmp/cl-systemd-$$.XXXXXX)

# ---------------------------------------------------------------------------------------------
# 1. systemd-analyze.
for unit in chainlab-master chainlab-worker; do
  env_name=${unit#chainlab-}.env
  cp "$UNITS/$env_name.example" "$TMP/$env_name"
  sed -e "s|/usr/local/bin/chainlab|$CHAINLAB|" -e "s|EnvironmentFile=/etc/chainlab/|EnvironmentFile=$TMP/|" \
    "$UNITS/$unit.service" >"$TMP/$unit.service"
  grep -q "^ExecStart=$CHAINLAB " "$TMP/$unit.service" || fail "$unit.service: no ExecStart=/usr/local/bin/chainlab ... line"
  if ! out=$(cd "$TMP" && systemd-analyze verify --man=no "./$unit.service" 2>&1); then
    fail "systemd-analyze verify $unit.service: $out"
  fi
  [ -z "$out" ] || fail "systemd-analyze verify $unit.service warns: $out"
  score=$(cd "$TMP" && systemd-analyze security --offline=yes "./$unit.service" 2>&1 | grep -o 'exposure level for [^:]*: [0-9.]*' | grep -o '[0-9.]*$')
  [ -n "$score" ] || fail "systemd-analyze security gave no exposure level for $unit.service"
  [ "$(echo "$score <= 2.5" | bc)" -eq 1 ] || fail "$unit.service: exposure level $score > 2.5"
  log "$unit.service: systemd-analyze verify clean, exposure level $score"
done

# ---------------------------------------------------------------------------------------------
# 2. The command lines, run.

# Prints the value of VAR in env file $1 (the last assignment wins, like systemd).
env_value() { sed -n "s/^$2=//p" "$1" | tail -n 1; }

# Expands unit line $2 (ExecStart= or ExecStartPre=) of unit file $1 with env file $3 into the array
# CMD, as systemd does for ${VAR}, $VAR and $$.
expand_line() {
  local unit=$1 key=$2 env=$3 line word name value
  line=$(sed -n "s/^$key=//p" "$unit" | head -n 1)
  [ -n "$line" ] || fail "$(basename "$unit"): no $key line"
  CMD=()
  if [ "$key" = ExecStartPre ]; then
    # One shell command: pass it to sh with the env file's variables, $$ meaning $.
    CMD=(env)
    while IFS= read -r value; do CMD+=("$value"); done < <(grep -E '^[A-Z_]+=' "$env")
    line=${line#/bin/sh -c \'}
    line=${line%\'}
    CMD+=(/bin/sh -c "${line//\$\$/\$}")
    return
  fi
  for word in $line; do
    if [[ $word =~ ^\$\{([A-Z_]+)\}$ ]]; then
      CMD+=("$(env_value "$env" "${BASH_REMATCH[1]}")")
    elif [[ $word =~ ^\$([A-Z_]+)$ ]]; then
      value=$(env_value "$env" "${BASH_REMATCH[1]}")
      for name in $value; do CMD+=("$name"); done
    else
      CMD+=("$word")
    fi
  done
}

cat >"$TMP/tiny.toml" <<'EOF'
[campaign]
name = "systemd-units"
seed = 3
regimes = ["quadruped"]
initial_distances = [0.0]
runs_per_trial = 1
[budget]
unit = "steps"
per_run = 400000
EOF
# Keys (`chainlab keygen`): the pair below runs keyed; CL_SYSTEMD_CURVE=0 runs it with --insecure
# (harmless on loopback).
if [ "${CL_SYSTEMD_CURVE:-1}" = 1 ]; then
  KEYED=1
  "$CHAINLAB" keygen --help >/dev/null 2>&1 || fail "this chainlab has no 'keygen' command (CL_SYSTEMD_CURVE=0 for --insecure)"
  mkdir -p -m 700 "$TMP/keys/workers"
  for name in master worker stranger; do
    "$CHAINLAB" keygen --out "$TMP/keys/$name" >/dev/null || fail "chainlab keygen ($name) failed"
  done
  cp "$TMP/keys/worker.pub" "$TMP/keys/workers/"
  MASTER_AUTH_VALUE="--curve-key $TMP/keys/master.key --allow $TMP/keys/workers"
  WORKER_AUTH_VALUE="--curve-key $TMP/keys/worker.key --server-public $TMP/keys/master.pub"
else
  KEYED=0
  MASTER_AUTH_VALUE=--insecure
  WORKER_AUTH_VALUE=
fi
log "keys: $([ "$KEYED" = 1 ] && echo "CurveZMQ (chainlab keygen)" || echo "none (CL_SYSTEMD_CURVE=0): --insecure")"
# On loopback, any free port: the worker's env file is written once the master says which.
# The creating step, once (deploy/systemd/README.md): the unit itself never creates a campaign.
"$CHAINLAB" create --db "$TMP/campaign.db" --config "$TMP/tiny.toml" >"$TMP/create.log" 2>&1 ||
  fail "chainlab create failed: $(cat "$TMP/create.log")"
cat >"$TMP/master-run.env" <<EOF
CHAINLAB_DB=$TMP/campaign.db
CHAINLAB_BIND=tcp://127.0.0.1:*
CHAINLAB_MASTER_AUTH=$MASTER_AUTH_VALUE
CHAINLAB_MASTER_ARGS=--heartbeat-ms 200
EOF
write_worker_env() {
  cat >"$TMP/worker-run.env" <<EOF
CHAINLAB_MASTER=tcp://127.0.0.1:$1
CHAINLAB_WORKER_AUTH=$WORKER_AUTH_VALUE
CHAINLAB_WORKER_ARGS=-j 1 --heartbeat-ms 200
EOF
}
# The warnings, from env files without keys.
cat >"$TMP/master-insecure.env" <<EOF
CHAINLAB_BIND=tcp://*:5555
CHAINLAB_MASTER_AUTH=--insecure
EOF
cat >"$TMP/worker-insecure.env" <<EOF
CHAINLAB_MASTER=tcp://master.example.org:5555
CHAINLAB_WORKER_AUTH=
EOF

expand_line "$TMP/chainlab-master.service" ExecStartPre "$TMP/master-insecure.env"
"${CMD[@]}" >"$TMP/master-pre.log" 2>&1 || fail "the master's ExecStartPre failed"
grep -q 'WARNING: chainlab master on tcp://\*:5555 WITHOUT authentication' "$TMP/master-pre.log" ||
  fail "the master's ExecStartPre did not warn about --insecure: $(cat "$TMP/master-pre.log")"
expand_line "$TMP/chainlab-master.service" ExecStartPre "$TMP/master.env"
out=$("${CMD[@]}" 2>&1) || fail "the master's ExecStartPre failed with the example env"
[ -z "$out" ] || fail "the master's ExecStartPre warns with keys configured: $out"
expand_line "$TMP/chainlab-worker.service" ExecStartPre "$TMP/worker-insecure.env"
"${CMD[@]}" >"$TMP/worker-pre.log" 2>&1 || fail "the worker's ExecStartPre failed"
grep -q 'WARNING: chainlab worker without CurveZMQ keys' "$TMP/worker-pre.log" ||
  fail "the worker's ExecStartPre did not warn without keys: $(cat "$TMP/worker-pre.log")"
expand_line "$TMP/chainlab-worker.service" ExecStartPre "$TMP/worker.env"
out=$("${CMD[@]}" 2>&1) || fail "the worker's ExecStartPre failed with the example env"
[ -z "$out" ] || fail "the worker's ExecStartPre warns with keys configured: $out"
log "ExecStartPre: warns without keys, silent with them"

expand_line "$TMP/chainlab-master.service" ExecStart "$TMP/master-run.env"
log "master: ${CMD[*]}"
"${CMD[@]}" >"$TMP/master.log" 2>&1 &
MASTER_PID=$!
wait_for_line "$TMP/master.log" "listening on tcp://127.0.0.1:[0-9]+" 30 "$MASTER_PID"
port=$(grep -Eo 'listening on tcp://127.0.0.1:[0-9]+' "$TMP/master.log" | head -n 1 | grep -Eo '[0-9]+$')
write_worker_env "$port"
expand_line "$TMP/chainlab-worker.service" ExecStart "$TMP/worker-run.env"
log "worker: ${CMD[*]}"
"${CMD[@]}" >"$TMP/worker.log" 2>&1 &
WORKER_PID=$!
wait_for_line "$TMP/worker.log" 'joined campaign' 30 "$WORKER_PID"
wait_for_line "$TMP/master.log" 'joined' 30 "$MASTER_PID"
log "worker joined the master"

# A worker whose key is not (yet) on the master's allow-list exits 3; the unit restarts it on 3,
# no sooner than a minute later, so that listing its key later lets it in without a hand restart.
if [ "$KEYED" = 1 ]; then
  sed "s|^CHAINLAB_WORKER_AUTH=.*|CHAINLAB_WORKER_AUTH=--curve-key $TMP/keys/stranger.key --server-public $TMP/keys/master.pub|" \
    "$TMP/worker-run.env" >"$TMP/stranger-run.env"
  expand_line "$TMP/chainlab-worker.service" ExecStart "$TMP/stranger-run.env"
  "${CMD[@]}" >"$TMP/stranger.log" 2>&1 &
  STRANGER_PID=$!
  wait_gone "$STRANGER_PID" 30 || { stop_pid "$STRANGER_PID" 5; fail "the unlisted worker still runs after 30 s (expected exit 3)"; }
  rc=0
  wait "$STRANGER_PID" || rc=$?
  [ "$rc" -eq 3 ] || fail "the unlisted worker exited $rc (expected 3, refused): $(tail -n 5 "$TMP/stranger.log")"
  restart=$(sed -n 's/^Restart=//p' "$TMP/chainlab-worker.service")
  prevent=$(sed -n 's/^RestartPreventExitStatus=//p' "$TMP/chainlab-worker.service")
  restart_sec=$(sed -n 's/^RestartSec=//p' "$TMP/chainlab-worker.service")
  [ "$restart" = on-failure ] || fail "the worker unit has Restart=$restart (expected on-failure)"
  [[ " $prevent " != *" 3 "* ]] || fail "the worker unit does not restart a refused worker (RestartPreventExitStatus=$prevent)"
  [ "${restart_sec:-0}" -ge 60 ] 2>/dev/null || fail "the worker unit restarts after RestartSec=$restart_sec (expected >= 60 s)"
  log "an unlisted worker exits 3; the unit restarts it after ${restart_sec}s (RestartPreventExitStatus=$prevent)"
fi
log "stopping both with SIGTERM (the units' KillSignal)"

kill -TERM "$WORKER_PID"
wait_gone "$WORKER_PID" 60 || fail "the worker still runs 60 s (its TimeoutStopSec) after SIGTERM"
rc=0
wait "$WORKER_PID" || rc=$?
[ "$rc" -eq 0 ] || fail "the worker exited $rc after SIGTERM (expected 0)"
kill -TERM "$MASTER_PID"
wait_gone "$MASTER_PID" 120 || fail "the master still runs 120 s (its TimeoutStopSec) after SIGTERM"
rc=0
wait "$MASTER_PID" || rc=$?
success=$(sed -n 's/^SuccessExitStatus=//p' "$TMP/chainlab-master.service")
[ "$rc" -eq 0 ] || [[ " $success " == *" $rc "* ]] || fail "the master exited $rc, not 0 nor in SuccessExitStatus=$success"
log "worker exited 0, master exited $rc (SuccessExitStatus=$success)"
[ "$(sql "$TMP/campaign.db" "select count(*) from runs")" -eq 1 ] || fail "the master's database has no run"
# ---------------------------------------------------------------------------------------------
# 3. A typo in a unit's arguments: an exit code the unit does not restart on.

# True if unit file $1 does not restart a process that exited $2: Restart=on-failure restarts any
# code but 0, SuccessExitStatus and RestartPreventExitStatus.
not_restarted() {
  local unit=$1 rc=$2 success prevent
  success=$(sed -n 's/^SuccessExitStatus=//p' "$unit")
  prevent=$(sed -n 's/^RestartPreventExitStatus=//p' "$unit")
  [ "$(sed -n 's/^Restart=//p' "$unit")" = on-failure ] || fail "$(basename "$unit"): Restart= is not on-failure"
  [ "$rc" -eq 0 ] || [[ " $success $prevent " == *" $rc "* ]]
}
# Runs unit $1's ExecStart with env file $2 (bounded), expects exit status $3 and output matching $4.
typo_case() {
  local unit=$1 env=$2 want=$3 pattern=$4 rc=0
  expand_line "$unit" ExecStart "$env"
  timeout 60 "${CMD[@]}" >"$TMP/typo.log" 2>&1 || rc=$?
  [ "$rc" -ne 124 ] || fail "$(basename "$unit"): ${CMD[*]}: still running after 60 s"
  [ "$rc" -eq "$want" ] || fail "$(basename "$unit"): ${CMD[*]} exited $rc, expected $want: $(tail -n 3 "$TMP/typo.log")"
  grep -Eq -- "$pattern" "$TMP/typo.log" || fail "$(basename "$unit"): no '$pattern' in: $(tail -n 3 "$TMP/typo.log")"
  not_restarted "$unit" "$rc" || fail "$(basename "$unit") restarts on exit $rc: a restart loop"
  log "$(basename "$unit") ${CMD[*]:2}: exit $rc, not restarted"
}
master_env() {
  cat >"$TMP/typo.env" <<ENV
CHAINLAB_DB=${2:-$TMP/campaign.db}
CHAINLAB_BIND=tcp://127.0.0.1:*
CHAINLAB_MASTER_AUTH=$MASTER_AUTH_VALUE
CHAINLAB_MASTER_ARGS=$1
ENV
}
worker_env() {
  cat >"$TMP/typo.env" <<ENV
CHAINLAB_MASTER=$2
CHAINLAB_WORKER_AUTH=$WORKER_AUTH_VALUE
CHAINLAB_WORKER_ARGS=$1
ENV
}
MASTER_UNIT="$TMP/chainlab-master.service" WORKER_UNIT="$TMP/chainlab-worker.service"
master_env "--heartbeat-msx 200"
typo_case "$MASTER_UNIT" "$TMP/typo.env" 2 'heartbeat-msx'
master_env "--heartbeat-ms 2OO"
typo_case "$MASTER_UNIT" "$TMP/typo.env" 2 'heartbeat-ms'
master_env "--speculation sometimes"
typo_case "$MASTER_UNIT" "$TMP/typo.env" 2 'speculation sometimes'
master_env "" "$TMP/campaign-typo.db"
typo_case "$MASTER_UNIT" "$TMP/typo.env" 2 "no database at '$TMP/campaign-typo.db'"
[ ! -e "$TMP/campaign-typo.db" ] && [ ! -e "$TMP/campaign-typo.db.writer.lock" ] ||
  fail "a master refused for a missing database left files behind"
# The master is stopped: nothing answers at its port any more.
worker_env "-j x" "tcp://127.0.0.1:$port"
typo_case "$WORKER_UNIT" "$TMP/typo.env" 2 'processes'
worker_env "--heartbeat-msx 200" "tcp://127.0.0.1:$port"
typo_case "$WORKER_UNIT" "$TMP/typo.env" 2 'heartbeat-msx'
worker_env "-j 1" "tcp//127.0.0.1:$port"
typo_case "$WORKER_UNIT" "$TMP/typo.env" 4 'evaluators could not start'
worker_env "-j 1 --give-up-after 1s" "tcp://127.0.0.1:$port"
typo_case "$WORKER_UNIT" "$TMP/typo.env" 5 'gave up'
echo "systemd units: PASS"
