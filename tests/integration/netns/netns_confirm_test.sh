#!/usr/bin/env bash
# On a cluster a machine alone confirms nothing (scheduler.confirm_machines, docs/verification.md),
# across network namespaces: "another machine" is another address, as it is on a cluster.
#
#   netns_confirm_test.sh /path/to/chainlab /path/to/hostile_worker
#
# Five namespaces, named with this script's PID: a bridge (cl-cbr-PID), the master (10.79.0.1),
# honest workers on two machines (10.79.0.2, 10.79.0.3) and a hostile program (10.79.0.4). Each part
# runs the small campaign (tests/integration/small.toml) into a database of its own, with the
# defaults (verify = adopted, verify_sample = 0.02) unless it says otherwise:
#   A. the liar first: the hostile program holds ONE allowed CURVE key on TWO connections (two
#      worker names, two host names), connects 2 s before the honest machines and tells the same
#      plausible lie for every item (a success at step 3). Alone, nothing of it may be applied; once
#      the two honest machines are there the campaign ends with the reference lineage, the liar cut
#      off (both connections), no honest worker cut off.
#   B. one honest remote machine only: for 30 s no result that changes a lineage is applied and the
#      master says so (progress line, master_progress.waiting, chainlab status); a second machine
#      joins and the campaign ends with the reference lineage.
#   C. --confirm-machines 1 with one remote machine: it confirms itself (shown as self-confirmed)
#      and finishes; and `auto` with local workers only (one on loopback, one on the master's own
#      address 10.79.0.1) behaves as 1: it finishes, self-confirmed, the setting never changed.
# Everything started is stopped by PID; the namespaces and temp dir are removed on any exit. Exit 77
# (skip) without root or `ip netns`.
set -euo pipefail

readonly T0=$(date +%s.%N)
TEST_NAME=netns-confirm
HARNESS_T0=$T0
source "$(dirname "$0")/../lib/harness.sh"
source "$(dirname "$0")/../lib/netns.sh"

if [ $# -lt 2 ]; then
  echo "usage: $0 /path/to/chainlab /path/to/hostile_worker" >&2
  exit 2
fi
CHAINLAB=$(readlink -f "$1")
HOSTILE=$(readlink -f "$2")
[ -x "$CHAINLAB" ] && [ -x "$HOSTILE" ] || { echo "$0: $1 or $2 is not an executable" >&2; exit 2; }
netns_require sqlite3 bc timeout

readonly NS_BR="cl-cbr-$$" NS_M="cl-cm-$$" NS_W1="cl-cw1-$$" NS_W2="cl-cw2-$$" NS_H="cl-ch-$$"
readonly NAMESPACES=("$NS_BR" "$NS_M" "$NS_W1" "$NS_W2" "$NS_H")
readonly MASTER_IP=10.79.0.1 PORT=5557
readonly ENDPOINT="tcp://$MASTER_IP:$PORT"
readonly MASTER_DEADLINE_S=180 REFERENCE_DEADLINE_S=120 WAIT_S=30

TMP=""
PIDS=()  # everything started, stopped by PID at the end
CREATED_NS=()
LEFT=()
TORN_DOWN=0
teardown() {
  local pid
  LEFT=()
  [ "$TORN_DOWN" = 0 ] || return 0
  TORN_DOWN=1
  for pid in "${PIDS[@]}"; do
    if alive "$pid"; then kill -TERM "$pid" 2>/dev/null || true; fi
  done
  for pid in "${PIDS[@]}"; do stop_pid "$pid" 8; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do
    if alive "$pid"; then LEFT+=("pid:$pid"); fi
  done
  netns_teardown
  remove_tmp "$TMP" "${CL_NETNS_KEEP:-0}"
  [ ${#LEFT[@]} -eq 0 ] || echo "cleanup: left behind: ${LEFT[*]}" >&2
}
cleanup() {
  local rc=$?
  set +e
  trap - EXIT INT TERM
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ] && [ -n "$TMP" ] && [ "$TORN_DOWN" = 0 ]; then
    show_logs "$TMP" "$TMP"/*.log
  fi
  [ "$TORN_DOWN" = 0 ] && teardown
  exit "$rc"
}
trap cleanup EXIT
trap 'log "interrupted (SIGINT): cleaning up"; exit 130' INT
trap 'log "interrupted (SIGTERM): cleaning up"; exit 143' TERM

# start_master PART ARGS...: a master in the master's namespace into $TMP/PART.db; sets MASTER_PID.
start_master() {
  local part=$1
  shift
  ip netns exec "$NS_M" "$CHAINLAB" master --db "$TMP/$part.db" --create --config "$TMP/small.toml" --heartbeat-ms 200 \
    --worker-timeout-ms 3000 "$@" >"$TMP/$part-master.log" 2>&1 &
  MASTER_PID=$!
  PIDS+=("$MASTER_PID")
}

# start_worker NS LOG ENDPOINT [ARGS...]: an honest `chainlab worker -j 1`; sets WORKER_PID.
start_worker() {
  local ns=$1 logfile=$2 endpoint=$3
  shift 3
  ip netns exec "$ns" "$CHAINLAB" worker --connect "$endpoint" -j 1 --heartbeat-ms 200 --master-timeout-ms 2000 \
    "$@" >"$logfile" 2>&1 &
  WORKER_PID=$!
  PIDS+=("$WORKER_PID")
}

# finish PART: waits for the master to end (exit 0), then checks its lineage against the reference.
finish() {
  local part=$1 deadline rc=0 hash
  deadline=$(($(date +%s) + MASTER_DEADLINE_S))
  while alive "$MASTER_PID"; do
    [ "$(date +%s)" -lt "$deadline" ] || fail "$part: the master still runs after ${MASTER_DEADLINE_S} s"
    sleep 0.2
  done
  wait "$MASTER_PID" || rc=$?
  [ "$rc" -eq 0 ] || fail "$part: master exit status $rc (expected 0)"
  hash=$("$CHAINLAB" status --db "$TMP/$part.db" --lineage-hash)
  [ "$hash" = "$REF_HASH" ] || fail "$part: lineage hash $hash, the reference is $REF_HASH"
  log "$part: the master finished with the reference lineage $hash"
}

# stop_workers PID...: SIGTERM, then wait for each.
stop_workers() {
  local pid
  for pid in "$@"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "$@"; do
    wait_gone "$pid" 10 || fail "worker $pid did not stop"
    wait "$pid" 2>/dev/null || true
  done
}

# ---------------------------------------------------------------------------------------------
TMP=$(mktemp -d /tmp/cl-netns-confirm-$$.XXXXXX)
cp "$(dirname "$0")/../small.toml" "$TMP/small.toml"
for ns in "${NAMESPACES[@]}"; do
  if ! ip netns add "$ns" 2>"$TMP/netns-add.err"; then
    [ ${#CREATED_NS[@]} -eq 0 ] && skip "cannot create a network namespace: $(cat "$TMP/netns-add.err")"
    fail "ip netns add $ns: $(cat "$TMP/netns-add.err")"
  fi
  CREATED_NS+=("$ns")
  ip -n "$ns" link set lo up
done
netns_bridge "$NS_BR"
netns_connect "$NS_BR" "$NS_M" cm 10.79.0.1
netns_connect "$NS_BR" "$NS_W1" cw1 10.79.0.2
netns_connect "$NS_BR" "$NS_W2" cw2 10.79.0.3
netns_connect "$NS_BR" "$NS_H" ch 10.79.0.4
log "namespaces: master 10.79.0.1, workers 10.79.0.2 and 10.79.0.3, hostile 10.79.0.4"

reference_run "$TMP" "$TMP/small.toml"

mkdir "$TMP/allowed"
for name in master w1 w2 h; do
  "$CHAINLAB" keygen --out "$TMP/$name" >/dev/null 2>>"$TMP/keygen.log" || fail "chainlab keygen --out $name failed"
done
cp "$TMP/w1.pub" "$TMP/w2.pub" "$TMP/h.pub" "$TMP/allowed/"
MODEL=$("$CHAINLAB" --version | sed -n 's/^model fingerprint //p')
NUMERICS=$("$CHAINLAB" --version | sed -n 's/^numerics fingerprint //p')
[ -n "$MODEL" ] && [ -n "$NUMERICS" ] || fail "cannot read the fingerprints from chainlab --version"
KEYS=(--curve-secret "$TMP/master.key" --allow "$TMP/allowed")

# ---------------------------------------------------------------------------------------------
# A. The liar connects first, alone.
start_master A --bind "$ENDPOINT" "${KEYS[@]}"
wait_for_line "$TMP/A-master.log" "listening on tcp://$MASTER_IP:$PORT" 30 "$MASTER_PID"
ip netns exec "$NS_H" "$HOSTILE" --connect "$ENDPOINT" --fingerprint "$MODEL" --numerics "$NUMERICS" --mode lie \
  --worker-id hostile --connections 2 --hosts rack1-node07,rack4-node31 --curve-key "$TMP/h.key" \
  --server-public "$TMP/master.pub" --seconds 150 >"$TMP/A-hostile.log" 2>&1 &
H_PID=$!
PIDS+=("$H_PID")
wait_for_line "$TMP/A-master.log" 'joined .*2 connected' 30 "$MASTER_PID"
wait_for_line "$TMP/A-master.log" 'two machines to confirm' 10 "$MASTER_PID"
sleep 2
applied=$(sql "$TMP/A.db" "select coalesce(sum(evaluations), 0) from runs")
[ "$applied" -eq 0 ] || fail "A: $applied results of the lone liar were applied"
log "A: the liar alone for 2 s (two connections, one key): nothing applied"
start_worker "$NS_W1" "$TMP/A-worker1.log" "$ENDPOINT" --curve-key "$TMP/w1.key" --server-public "$TMP/master.pub"
A_W1=$WORKER_PID
start_worker "$NS_W2" "$TMP/A-worker2.log" "$ENDPOINT" --curve-key "$TMP/w2.key" --server-public "$TMP/master.pub"
A_W2=$WORKER_PID
log "A: honest workers started on 10.79.0.2 and 10.79.0.3"
finish A
h_rc=0
wait "$H_PID" || h_rc=$?
[ "$h_rc" -eq 0 ] || fail "A: the hostile program ended with $h_rc (1: not every connection was cut off): $(cat "$TMP/A-hostile.log")"
[ "$(sql "$TMP/A.db" "select count(*) from workers where worker_id like 'hostile/%' and status = 'cut_off'")" -eq 2 ] ||
  fail "A: the hostile connections are not both cut off"
[ "$(sql "$TMP/A.db" "select count(*) from workers where worker_id not like 'hostile/%' and status = 'cut_off'")" -eq 0 ] ||
  fail "A: an honest worker was cut off"
[ "$(sql "$TMP/A.db" "select coalesce(sum(results_self_confirmed), 0) from workers")" -eq 0 ] ||
  fail "A: results were self-confirmed on a master that serves other machines"
[ "$(sql "$TMP/A.db" "select count(*) from campaign_changes where field = 'scheduler.confirm_machines' and new_value like '2%'")" -eq 1 ] ||
  fail "A: the switch to two machines is not recorded in campaign_changes"
stop_workers "$A_W1" "$A_W2"
log "A: liar cut off on both connections, honest workers not, nothing self-confirmed"

# ---------------------------------------------------------------------------------------------
# B. One honest remote machine: the runs wait, and say so; a second machine lets them go on.
start_master B --bind "$ENDPOINT" --insecure
wait_for_line "$TMP/B-master.log" "listening on tcp://$MASTER_IP:$PORT" 30 "$MASTER_PID"
start_worker "$NS_W1" "$TMP/B-worker1.log" "$ENDPOINT"
B_W1=$WORKER_PID
wait_for_line "$TMP/B-master.log" 'joined .*1 connected' 30 "$MASTER_PID"
log "B: one remote machine (10.79.0.2) for ${WAIT_S} s"
sleep "$WAIT_S"
applied=$(sql "$TMP/B.db" "select coalesce(sum(evaluations), 0) from runs")
[ "$applied" -eq 0 ] || fail "B: $applied results were applied with one machine connected"
[ "$(sql "$TMP/B.db" "select count(*) from lineage")" -eq 0 ] || fail "B: lineage rows written with one machine"
grep -q 'waits for a second machine to confirm' "$TMP/B-master.log" || fail "B: the master's log does not say why the runs wait"
waiting=$(sql "$TMP/B.db" "select waiting from master_progress order by at desc limit 1")
grep -q 'a second machine to confirm.*connect a worker from another machine, or set scheduler.confirm_machines = 1' <<<"$waiting" ||
  fail "B: master_progress.waiting does not say what the runs wait for: '$waiting'"
"$CHAINLAB" status --db "$TMP/B.db" | grep -q 'waiting.*a second machine to confirm' || fail "B: chainlab status does not say it"
log "B: nothing applied; waiting: $waiting"
start_worker "$NS_W2" "$TMP/B-worker2.log" "$ENDPOINT"
B_W2=$WORKER_PID
log "B: a second machine (10.79.0.3) joins"
finish B
[ "$(sql "$TMP/B.db" "select coalesce(sum(results_verified), 0) from workers")" -gt 0 ] || fail "B: nothing confirmed by two machines"
[ "$(sql "$TMP/B.db" "select coalesce(sum(results_self_confirmed), 0) from workers")" -eq 0 ] || fail "B: results self-confirmed"
stop_workers "$B_W1" "$B_W2"

# ---------------------------------------------------------------------------------------------
# C1. --confirm-machines 1 with one remote machine: self-confirmation, as before this setting.
start_master C1 --bind "$ENDPOINT" --insecure --confirm-machines 1
wait_for_line "$TMP/C1-master.log" "listening on tcp://$MASTER_IP:$PORT" 30 "$MASTER_PID"
start_worker "$NS_W1" "$TMP/C1-worker1.log" "$ENDPOINT"
C1_W1=$WORKER_PID
finish C1
[ "$(sql "$TMP/C1.db" "select coalesce(sum(results_self_confirmed), 0) from workers")" -gt 0 ] ||
  fail "C1: nothing self-confirmed under confirm_machines = 1"
"$CHAINLAB" status --db "$TMP/C1.db" | grep -q '[1-9][0-9]* self-confirmed (one machine)' ||
  fail "C1: chainlab status does not show the self-confirmed results"
stop_workers "$C1_W1"
log "C1: confirm_machines = 1: one remote machine confirmed itself"

# C2. auto, local workers only: one on loopback, one on the master's own address.
start_master C2 --bind "tcp://*:$PORT" --insecure
wait_for_line "$TMP/C2-master.log" "listening on tcp://" 30 "$MASTER_PID"
start_worker "$NS_M" "$TMP/C2-worker-lo.log" "tcp://127.0.0.1:$PORT"
C2_LO=$WORKER_PID
start_worker "$NS_M" "$TMP/C2-worker-own.log" "tcp://$MASTER_IP:$PORT"
C2_OWN=$WORKER_PID
finish C2
[ "$(sql "$TMP/C2.db" "select count(distinct peer_address) from workers")" -eq 2 ] ||
  fail "C2: expected workers from two addresses (loopback and $MASTER_IP): $(sql "$TMP/C2.db" "select worker_id, peer_address from workers")"
[ "$(sql "$TMP/C2.db" "select coalesce(sum(results_self_confirmed), 0) from workers")" -gt 0 ] ||
  fail "C2: auto with local workers did not behave as 1 (nothing self-confirmed)"
[ "$(sql "$TMP/C2.db" "select coalesce(sum(results_verified), 0) from workers")" -eq 0 ] ||
  fail "C2: a loopback worker and one on the master's own address confirmed each other as two machines"
[ "$(sql "$TMP/C2.db" "select count(*) from campaign_changes")" -eq 0 ] || fail "C2: auto went to 2 with local workers only"
stop_workers "$C2_LO" "$C2_OWN"
log "C2: auto with loopback and own-address workers: one machine, self-confirmed"

teardown
[ ${#LEFT[@]} -eq 0 ] || fail "cleanup left behind: ${LEFT[*]}"
echo "netns confirm: PASS (hash $REF_HASH)"
