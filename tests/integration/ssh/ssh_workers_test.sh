#!/usr/bin/env bash
# deploy/ssh/chainlab-workers against two sshd instances started here.
#
#   ssh_workers_test.sh /path/to/chainlab
#
# Two "hosts": sshd on two free loopback ports, each with its own host key made here; one user key
# (ssh-keygen), a temp known_hosts and ssh config, so nothing of the machine's ssh set-up is read or
# changed (sshd needs its privilege-separation folder /run/sshd: made if missing, and removed again).
# The hosts file names one host by an ssh-config alias and the other as root@127.0.0.1:PORT; the
# user key is passed with -i. The test
#   1. runs the campaign locally (`chainlab run`, loopback) for the reference lineage hash;
#   2. starts a master on loopback, then `chainlab-workers start` (one evaluator per host);
#   3. checks: both workers up with their pid files, detached (own session), `status` says up (0);
#   4. waits for the campaign: "8 of 8 runs done", the reference hash, both workers evaluated;
#   5. `chainlab-workers stop`: both PIDs and their evaluators gone, pid files removed, the shared
#      connections closed; `status` says down (3);
#   6. each sshd accepted exactly one connection for start, status, stop and status (ControlMaster);
#   7. keys: steps 2-6 run keyed (chainlab keygen; a binary without it fails the test): the key
#      files reach each remote folder intact, mode 600, and are on the worker's command line.
#      CL_SSH_CURVE=0 runs them plaintext instead, and then checks the keys' transport alone with
#      stand-in files (which the worker, given no real keys, refuses);
#   8. `chainlab-workers --help` prints the usage block of the script's header, and only it.
# Everything started is stopped by PID on any exit. Needs root (sshd) and openssh-server; without
# them it FAILS.
set -euo pipefail
TEST_NAME=ssh
source "$(dirname "$0")/../lib/harness.sh"
export PATH=$PATH:/usr/sbin:/sbin

[ $# -ge 1 ] || { echo "usage: $0 /path/to/chainlab" >&2; exit 2; }
CHAINLAB=$(readlink -f "$1")
[ -x "$CHAINLAB" ] || { echo "$0: $1 is not an executable" >&2; exit 2; }
LAUNCHER=$(readlink -f "$(dirname "$0")/../../../deploy/ssh/chainlab-workers")
[ -x "$LAUNCHER" ] || fail "no executable $LAUNCHER"
require_root "sshd runs as root to log a user in"
require_tools sshd ssh ssh-keygen python3 sqlite3 bc timeout
SSHD=$(command -v sshd)
readonly REFERENCE_DEADLINE_S=120 CAMPAIGN_DEADLINE_S=180

TMP="" MASTER_PID="" SSHD1_PID="" SSHD2_PID="" MADE_RUN_SSHD=0
declare -A WORKER_PIDS=()

# ---------------------------------------------------------------------------------------------
teardown_done=0
teardown() {
  local pid f
  [ "$teardown_done" = 0 ] || return 0
  teardown_done=1
  # Workers by their pid files (the launcher's stop should already have removed them).
  for f in "$TMP"/remote-*/worker.pid; do
    [ -s "$f" ] || continue
    pid=$(cat "$f")
    log "cleanup: worker pid $pid (from $f) still runs"
    stop_pid "$pid" 10
  done
  for pid in "${!WORKER_PIDS[@]}"; do stop_pid "$pid" 5; done
  stop_pid "$MASTER_PID" 10
  # The shared ssh connections: ask each master connection to exit, then its PID if it holds on.
  if [ -f "$TMP/ssh_config" ]; then
    for dest in h1 "-p $PORT2 root@127.0.0.1"; do
      # shellcheck disable=SC2086
      pid=$(ssh -F "$TMP/ssh_config" -i "$TMP/user_key" -o "ControlPath=$TMP/ctl/%C" -O check $dest 2>&1 | grep -Eo 'pid=[0-9]+' | cut -d= -f2 || true)
      # shellcheck disable=SC2086
      ssh -F "$TMP/ssh_config" -i "$TMP/user_key" -o "ControlPath=$TMP/ctl/%C" -O exit $dest >/dev/null 2>&1 || true
      [ -z "$pid" ] || stop_pid "$pid" 5
    done
  fi
  stop_pid "$SSHD1_PID" 10
  stop_pid "$SSHD2_PID" 10
  for pid in $MASTER_PID $SSHD1_PID $SSHD2_PID; do wait "$pid" 2>/dev/null || true; done
  [ "$MADE_RUN_SSHD" = 0 ] || rmdir /run/sshd 2>/dev/null || true
  remove_tmp "$TMP" "${CL_SSH_KEEP:-0}"
}
cleanup() {
  local rc=$?
  set +e
  trap - EXIT INT TERM
  if [ "$rc" -ne 0 ] && [ -n "$TMP" ]; then
    for f in "$TMP"/*.log "$TMP"/remote-*/worker.log; do
      [ -s "$f" ] || continue
      echo "----- last lines of ${f#$TMP/} -----"
      tail -n 20 "$f"
    done
  fi
  teardown
  exit "$rc"
}
trap cleanup EXIT
trap 'log "interrupted (SIGINT): cleaning up"; exit 130' INT
trap 'log "interrupted (SIGTERM): cleaning up"; exit 143' TERM

TMP=$(mktemp -d /tmp/cl-ssh-$$.XXXXXX)
mkdir -p -m 700 "$TMP/ctl"
cp "$(dirname "$0")/../small.toml" "$TMP/small.toml"  # the integration tests' small campaign

# ---------------------------------------------------------------------------------------------
# 1. The reference.
reference_run "$TMP" "$TMP/small.toml"

# ---------------------------------------------------------------------------------------------
# Two sshd "hosts" on loopback.
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
ssh-keygen -q -t ed25519 -N '' -C chainlab-test-user -f "$TMP/user_key"
cp "$TMP/user_key.pub" "$TMP/authorized_keys"
if [ ! -d /run/sshd ]; then
  mkdir -m 755 /run/sshd
  MADE_RUN_SSHD=1
fi
start_sshd() {  # start_sshd N PORT: sets SSHD_PID
  ssh-keygen -q -t ed25519 -N '' -C "chainlab-test-host$1" -f "$TMP/host$1_key"
  cat >"$TMP/sshd$1_config" <<EOF
Port $2
ListenAddress 127.0.0.1
HostKey $TMP/host$1_key
PidFile $TMP/sshd$1.pid
AuthorizedKeysFile $TMP/authorized_keys
PubkeyAuthentication yes
PasswordAuthentication no
KbdInteractiveAuthentication no
PermitRootLogin prohibit-password
AllowUsers $(id -un)
UsePAM no
StrictModes no
LogLevel VERBOSE
EOF
  "$SSHD" -D -e -f "$TMP/sshd$1_config" >"$TMP/sshd$1.log" 2>&1 &
  SSHD_PID=$!
  echo "[127.0.0.1]:$2 $(cut -d' ' -f1,2 "$TMP/host$1_key.pub")" >>"$TMP/known_hosts"
}
PORT1=$(free_port)
start_sshd 1 "$PORT1"
SSHD1_PID=$SSHD_PID
PORT2=$(free_port)
start_sshd 2 "$PORT2"
SSHD2_PID=$SSHD_PID
wait_for_line "$TMP/sshd1.log" "Server listening on 127.0.0.1 port $PORT1" 10 "$SSHD1_PID"
wait_for_line "$TMP/sshd2.log" "Server listening on 127.0.0.1 port $PORT2" 10 "$SSHD2_PID"
cat >"$TMP/ssh_config" <<EOF
Host h1
  HostName 127.0.0.1
  Port $PORT1
Host *
  User $(id -un)
  IdentitiesOnly yes
  UserKnownHostsFile $TMP/known_hosts
  GlobalKnownHostsFile /dev/null
  StrictHostKeyChecking yes
  LogLevel ERROR
EOF
cat >"$TMP/hosts" <<EOF
# Two hosts, as a user writes them.
h1 -j 1 --dir $TMP/remote-h1              # an alias of the ssh config
root@127.0.0.1:$PORT2 -j 1 --dir $TMP/remote-h2   # user@host:port
EOF
log "sshd pids $SSHD1_PID (port $PORT1), $SSHD2_PID (port $PORT2)"
workers() { "$LAUNCHER" "$@" --hosts "$TMP/hosts" -F "$TMP/ssh_config" -i "$TMP/user_key" --control-dir "$TMP/ctl" --chainlab "$CHAINLAB"; }

# Keys (`chainlab keygen`): the whole test runs keyed; CL_SSH_CURVE=0 runs it plaintext, and the
# key files' transport alone is checked (below).
MASTER_AUTH=() WORKER_AUTH=()
if [ "${CL_SSH_CURVE:-1}" = 1 ]; then
  KEYED=1
  "$CHAINLAB" keygen --help >/dev/null 2>&1 || fail "this chainlab has no 'keygen' command (CL_SSH_CURVE=0 for plaintext)"
  mkdir -p -m 700 "$TMP/keys/workers"
  "$CHAINLAB" keygen --out "$TMP/keys/master" >/dev/null || fail "chainlab keygen (master) failed"
  "$CHAINLAB" keygen --out "$TMP/keys/worker" >/dev/null || fail "chainlab keygen (worker) failed"
  cp "$TMP/keys/worker.pub" "$TMP/keys/workers/"
  MASTER_AUTH=(--curve-secret "$TMP/keys/master.key" --allow "$TMP/keys/workers")
  WORKER_AUTH=(--curve-key "$TMP/keys/worker.key" --server-public "$TMP/keys/master.pub")
else
  KEYED=0
fi
log "keys: $([ "$KEYED" = 1 ] && echo "CurveZMQ (chainlab keygen)" || echo "none (CL_SSH_CURVE=0)")"

# ---------------------------------------------------------------------------------------------
# 2. The master, then the workers.
"$CHAINLAB" master --db "$TMP/campaign.db" --create --config "$TMP/small.toml" --bind 'tcp://127.0.0.1:*' \
  --endpoint-file "$TMP/endpoint" -q "${MASTER_AUTH[@]}" >"$TMP/master.log" 2>&1 &
MASTER_PID=$!
deadline=$(($(date +%s) + 30))
until [ -s "$TMP/endpoint" ]; do
  alive "$MASTER_PID" || fail "the master ended before listening"
  [ "$(date +%s)" -lt "$deadline" ] || fail "the master did not write its endpoint within 30 s"
  sleep 0.05
done
ENDPOINT=$(cat "$TMP/endpoint")
log "master pid $MASTER_PID on $ENDPOINT"
campaign_start=$(date +%s.%N)
set +e
start_out=$(workers start --master "$ENDPOINT" "${WORKER_AUTH[@]}" 2>&1)
start_rc=$?
set -e
echo "$start_out" | sed 's/^/    /'
[ "$start_rc" -eq 0 ] || fail "chainlab-workers start exited $start_rc"
[ "$(grep -c 'started, pid' <<<"$start_out")" -eq 2 ] || fail "start did not report two started workers"

# ---------------------------------------------------------------------------------------------
# 3. Up, detached, and status says so.
for h in h1 h2; do
  f="$TMP/remote-$h/worker.pid"
  [ -s "$f" ] || fail "no pid file $f"
  pid=$(cat "$f")
  alive "$pid" || fail "worker $h (pid $pid) is not running"
  WORKER_PIDS[$pid]=1
  [ "$(ps -o sid= -p "$pid" | tr -d ' ')" = "$pid" ] || fail "worker $h (pid $pid) is not detached (not its own session)"
  grep -q "chainlab" "/proc/$pid/cmdline" || fail "pid $pid is not chainlab"
done
log "workers up: pids ${!WORKER_PIDS[*]}, each its own session leader"
# Keyed: each remote folder got both key files intact, the secret one mode 600, and the worker runs
# with them.
if [ "$KEYED" = 1 ]; then
  for h in h1 h2; do
    remote="$TMP/remote-$h"
    cmp -s "$TMP/keys/worker.key" "$remote/worker.key" || fail "the worker key did not reach $remote intact"
    cmp -s "$TMP/keys/master.pub" "$remote/master.pub" || fail "the master's public key did not reach $remote intact"
    [ "$(stat -c %a "$remote/worker.key")" = 600 ] || fail "$remote/worker.key is mode $(stat -c %a "$remote/worker.key"), not 600"
  done
  for pid in "${!WORKER_PIDS[@]}"; do
    args=$(tr '\0' ' ' <"/proc/$pid/cmdline")
    [[ "$args" == *"--curve-key $TMP/remote-h"[12]"/worker.key --server-public $TMP/remote-h"[12]"/master.pub"* ]] ||
      fail "worker $pid does not run with the copied keys: $args"
  done
  log "keys: copied intact to both remote folders (worker.key mode 600) and given to the workers"
fi
set +e
status_out=$(workers status 2>&1)
status_rc=$?
set -e
echo "$status_out" | sed 's/^/    /'
[ "$status_rc" -eq 0 ] || fail "status exited $status_rc with both workers up (expected 0)"
[ "$(grep -c ' up, pid' <<<"$status_out")" -eq 2 ] || fail "status does not show both workers up"

# The evaluators, children of the two supervisors.
declare -A EVALUATORS=()
deadline=$(($(date +%s) + 20))
while [ ${#EVALUATORS[@]} -lt 2 ]; do
  for pid in "${!WORKER_PIDS[@]}"; do
    for child in $(cat "/proc/$pid/task/$pid/children" 2>/dev/null); do EVALUATORS[$child]=$pid; done
  done
  [ "$(date +%s)" -lt "$deadline" ] || fail "the workers' evaluator processes did not appear"
  sleep 0.1
done

# ---------------------------------------------------------------------------------------------
# 4. The campaign completes.
deadline=$(($(date +%s) + CAMPAIGN_DEADLINE_S))
while alive "$MASTER_PID"; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "the master still runs after ${CAMPAIGN_DEADLINE_S} s"
  sleep 0.2
done
master_rc=0
wait "$MASTER_PID" || master_rc=$?
log "master exited $master_rc after $(elapsed "$campaign_start") s"
[ "$master_rc" -eq 0 ] || fail "master exit status $master_rc (expected 0)"
"$CHAINLAB" status --db "$TMP/campaign.db" | grep -q "8 of 8 runs done" || fail "status does not say '8 of 8 runs done'"
HASH=$("$CHAINLAB" status --db "$TMP/campaign.db" --lineage-hash)
log "lineage hash: ssh $HASH, reference $REF_HASH"
[ "$HASH" = "$REF_HASH" ] || fail "the lineage hash differs from the local reference"
for child in "${!EVALUATORS[@]}"; do
  n=$(sql "$TMP/campaign.db" "select coalesce(sum(evaluations), 0) from workers where pid = $child")
  [ "$n" -gt 0 ] || fail "evaluator $child (of worker ${EVALUATORS[$child]}) did no evaluation"
  log "evaluator $child of worker ${EVALUATORS[$child]}: $n evaluations"
done

# ---------------------------------------------------------------------------------------------
# 5. Stop, then status.
set +e
stop_out=$(workers stop --wait 30 2>&1)
stop_rc=$?
set -e
echo "$stop_out" | sed 's/^/    /'
[ "$stop_rc" -eq 0 ] || fail "chainlab-workers stop exited $stop_rc"
[ "$(grep -c 'stopped pid' <<<"$stop_out")" -eq 2 ] || fail "stop did not report two stopped workers"
for pid in "${!WORKER_PIDS[@]}" "${!EVALUATORS[@]}"; do
  wait_gone "$pid" 5 || fail "pid $pid still runs after stop"
done
for h in h1 h2; do [ ! -e "$TMP/remote-$h/worker.pid" ] || fail "stop left $TMP/remote-$h/worker.pid"; done
[ -z "$(ls -A "$TMP/ctl")" ] || fail "stop left shared connections open: $(ls "$TMP/ctl")"
log "stopped: workers ${!WORKER_PIDS[*]} and evaluators ${!EVALUATORS[*]} gone, connections closed"
set +e
status_out=$(workers status 2>&1)
status_rc=$?
set -e
echo "$status_out" | sed 's/^/    /'
[ "$status_rc" -eq 3 ] || fail "status exited $status_rc with both workers down (expected 3)"
[ "$(grep -c ' down$' <<<"$status_out")" -eq 2 ] || fail "status does not show both workers down"

# ---------------------------------------------------------------------------------------------
# 6. One connection per host for start + status + stop (ControlMaster), a second for the last status.
for n in 1 2; do
  c=$(grep -c 'Accepted publickey' "$TMP/sshd$n.log" || true)
  log "sshd $n accepted $c connection(s)"
  [ "$c" -eq 2 ] || fail "sshd $n accepted $c connections (expected 2: one shared by start, status and stop, one for the last status)"
done
# The last status opened shared connections again: close them (ControlPersist would keep them).
"$LAUNCHER" stop --hosts "$TMP/hosts" -F "$TMP/ssh_config" -i "$TMP/user_key" --control-dir "$TMP/ctl" >/dev/null 2>&1 || true
[ -z "$(ls -A "$TMP/ctl")" ] || fail "connections left open: $(ls "$TMP/ctl")"

# ---------------------------------------------------------------------------------------------
# 7. Plaintext (CL_SSH_CURVE=0): stand-in key files still travel (mode 600, same bytes) and reach the
#    worker's command line; the worker, which cannot read them as keys, dies at once and start says so.
if [ "$KEYED" = 0 ]; then
  printf 'test-secret-key\n' >"$TMP/fake-worker.key"
  printf 'test-master-public-key\n' >"$TMP/fake-master.pub"
  echo "h1 -j 1 --dir $TMP/remote-keys" >"$TMP/hosts-keys"
  set +e
  out=$("$LAUNCHER" start --hosts "$TMP/hosts-keys" -F "$TMP/ssh_config" -i "$TMP/user_key" --control-dir "$TMP/ctl" \
    --chainlab "$CHAINLAB" --master "$ENDPOINT" --curve-key "$TMP/fake-worker.key" --server-public "$TMP/fake-master.pub" 2>&1)
  rc=$?
  set -e
  [ "$rc" -eq 1 ] || fail "start with keys the binary does not know exited $rc (expected 1): $out"
  grep -q 'did not stay up' <<<"$out" || fail "start did not say the worker died: $out"
  cmp -s "$TMP/fake-worker.key" "$TMP/remote-keys/worker.key" || fail "the worker key did not arrive intact"
  cmp -s "$TMP/fake-master.pub" "$TMP/remote-keys/master.pub" || fail "the master's public key did not arrive intact"
  [ "$(stat -c %a "$TMP/remote-keys/worker.key")" = 600 ] || fail "the remote worker key is not mode 600"
  grep -q -- "--curve-key" "$TMP/remote-keys/worker.log" || fail "the worker was not given --curve-key"
  "$LAUNCHER" stop --hosts "$TMP/hosts-keys" -F "$TMP/ssh_config" -i "$TMP/user_key" --control-dir "$TMP/ctl" >/dev/null 2>&1 || true
  log "keys' transport: copied intact (mode 600) and passed as --curve-key/--server-public; start reported the worker's refusal"
fi

# ---------------------------------------------------------------------------------------------
# 8. --help: the header's usage block, from the subcommands to the exit statuses, and no code.
help_out=$("$LAUNCHER" --help 2>&1) || fail "chainlab-workers --help exited non-zero"
grep -q '^  chainlab-workers start  --hosts FILE' <<<"$help_out" || fail "--help lacks the usage lines: $help_out"
grep -q '^2 for bad usage\.$' <<<"$help_out" || fail "--help lacks the end of the usage block: $help_out"
if grep -Eq '^#|set -uo|readonly|^usage[:.]$' <<<"$help_out"; then fail "--help prints more than the usage block: $help_out"; fi

teardown
log "cleanup: done (run took $(elapsed "$HARNESS_T0") s)"
echo "ssh workers: PASS (hash $HASH)"
