#!/usr/bin/env bash
# Verification by machines (docs/verification.md), across network namespaces: "another machine" is
# another address, as it is on a cluster.
#
#   netns_verification_test.sh /path/to/chainlab /path/to/hostile_worker
#
# Five namespaces, named with this script's PID: a bridge (cl-vbr-PID), the master (10.78.0.1),
# honest workers on two machines (10.78.0.2, 10.78.0.3) and a hostile program (10.78.0.4) that holds
# ONE allowed CURVE key on TWO connections calling themselves "rack1-node07" and "rack4-node31", and
# tells the same plausible lie for every item (a success at step 3). CURVE keys from `chainlab
# keygen`, one per machine on the allow-list. The test:
#   1. runs the small campaign locally for the reference lineage hash;
#   2. starts the master and honest worker 1, then the hostile program: its two connections cannot
#      confirm each other, and worker 1 and the liar split one to one: the master waits for a third
#      machine, cutting nobody off;
#   3. stops worker 1: the liar is alone; its repeated lie must not be applied (it is disputed), and
#      worker 1 must not be cut off (the lone-liar sequence);
#   4. starts honest worker 2 (a third machine): the disputes are decided, and the liar's key is cut
#      off from its address, both connections at once;
#   5. worker 2 is then the only machine of a master that serves other machines
#      (scheduler.confirm_machines auto is 2): what changes a lineage waits, and says so, until
#      worker 1 comes back;
#   6. checks: the master exits 0 with the reference lineage, both hostile connections are cut off,
#      no honest worker is, the liar's machine is its address (not the names it gave).
# Everything started is stopped by PID; the namespaces and temp dir are removed on any exit. Exit 77
# (skip) without root or `ip netns`.
set -euo pipefail

readonly T0=$(date +%s.%N)
TEST_NAME=netns-verify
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

readonly NS_BR="cl-vbr-$$" NS_M="cl-vm-$$" NS_W1="cl-vw1-$$" NS_W2="cl-vw2-$$" NS_H="cl-vh-$$"
readonly NAMESPACES=("$NS_BR" "$NS_M" "$NS_W1" "$NS_W2" "$NS_H")
readonly MASTER_IP=10.78.0.1 HOSTILE_IP=10.78.0.4 PORT=5556
readonly ENDPOINT="tcp://$MASTER_IP:$PORT"
readonly MASTER_DEADLINE_S=240 REFERENCE_DEADLINE_S=120

TMP=""
MASTER_PID="" W1_PID="" W2_PID="" H_PID=""
CREATED_NS=()
LEFT=()
TORN_DOWN=0
teardown() {
  local pid
  LEFT=()
  [ "$TORN_DOWN" = 0 ] || return 0
  TORN_DOWN=1
  for pid in $H_PID $W1_PID $W2_PID $MASTER_PID; do
    if alive "$pid"; then kill -TERM "$pid" 2>/dev/null || true; fi
  done
  for pid in $H_PID $W1_PID $W2_PID $MASTER_PID; do stop_pid "$pid" 8; done
  for pid in $H_PID $W1_PID $W2_PID $MASTER_PID; do wait "$pid" 2>/dev/null || true; done
  for pid in $H_PID $W1_PID $W2_PID $MASTER_PID; do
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

start_worker() {  # NS KEYNAME LOG: an honest `chainlab worker -j 1` in namespace NS; prints its PID
  ip netns exec "$1" "$CHAINLAB" worker --connect "$ENDPOINT" -j 1 --heartbeat-ms 200 --master-timeout-ms 2000 \
    --curve-key "$TMP/$2.key" --server-public "$TMP/master.pub" >"$3" 2>&1 &
  echo $!
}

# ---------------------------------------------------------------------------------------------
TMP=$(mktemp -d /tmp/cl-netns-verify-$$.XXXXXX)
DB="$TMP/verify.db"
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
netns_connect "$NS_BR" "$NS_M" vm 10.78.0.1
netns_connect "$NS_BR" "$NS_W1" vw1 10.78.0.2
netns_connect "$NS_BR" "$NS_W2" vw2 10.78.0.3
netns_connect "$NS_BR" "$NS_H" vh 10.78.0.4
log "namespaces: master 10.78.0.1, workers 10.78.0.2 and 10.78.0.3, hostile 10.78.0.4"

reference_run "$TMP" "$TMP/small.toml"

mkdir "$TMP/allowed"
for name in master w1 w2 h; do
  "$CHAINLAB" keygen --out "$TMP/$name" >/dev/null 2>>"$TMP/keygen.log" || fail "chainlab keygen --out $name failed"
done
cp "$TMP/w1.pub" "$TMP/w2.pub" "$TMP/h.pub" "$TMP/allowed/"
MODEL=$("$CHAINLAB" --version | sed -n 's/^model fingerprint //p')
NUMERICS=$("$CHAINLAB" --version | sed -n 's/^numerics fingerprint //p')
[ -n "$MODEL" ] && [ -n "$NUMERICS" ] || fail "cannot read the fingerprints from chainlab --version"

ip netns exec "$NS_M" "$CHAINLAB" master --db "$DB" --create --config "$TMP/small.toml" --bind "$ENDPOINT" \
  --curve-secret "$TMP/master.key" --allow "$TMP/allowed" --heartbeat-ms 200 --worker-timeout-ms 3000 \
  >"$TMP/master.log" 2>&1 &
MASTER_PID=$!
wait_for_line "$TMP/master.log" "listening on tcp://$MASTER_IP:$PORT" 30 "$MASTER_PID"

W1_PID=$(start_worker "$NS_W1" w1 "$TMP/worker1.log")
wait_for_line "$TMP/master.log" 'joined .*1 connected' 30 "$MASTER_PID"
ip netns exec "$NS_H" "$HOSTILE" --connect "$ENDPOINT" --fingerprint "$MODEL" --numerics "$NUMERICS" --mode lie \
  --worker-id hostile --connections 2 --hosts rack1-node07,rack4-node31 --curve-key "$TMP/h.key" \
  --server-public "$TMP/master.pub" --seconds 200 >"$TMP/hostile.log" 2>&1 &
H_PID=$!
log "master $MASTER_PID, worker 1 $W1_PID (10.78.0.2), hostile $H_PID (10.78.0.4, two connections, one key)"

# 2. The split: worker 1 against the liar, with no third machine.
wait_for_line "$TMP/master.log" 'waits for a third machine' 60 "$MASTER_PID"
log "the master waits for a third machine: $(grep -m1 -o 'waits for a third machine.*' "$TMP/master.log")"
[ "$(sql "$DB" "select count(*) from workers where status = 'cut_off'")" -eq 0 ] ||
  fail "somebody was cut off on a one-to-one split"

# 3. The lone-liar sequence: worker 1 leaves; the liar is alone with its disputed lies.
kill -TERM "$W1_PID"
wait_gone "$W1_PID" 10 || fail "worker 1 did not stop"
wait "$W1_PID" 2>/dev/null || true
log "worker 1 stopped: the liar is alone for 4 s"
sleep 4
alive "$MASTER_PID" || fail "the master stopped while the liar was alone"
[ "$(sql "$DB" "select count(*) from workers where status = 'cut_off'")" -eq 0 ] ||
  fail "a worker was cut off while only the liar was left: $(sql "$DB" "select worker_id, cut_off_reason from workers where status = 'cut_off'")"
lies=$(sql "$DB" "select count(*) from successes where first_success_step = 3")
[ "$lies" -eq 0 ] || fail "$lies lies (a success at step 3) reached the successes table"

# 4. A third machine decides.
W2_PID=$(start_worker "$NS_W2" w2 "$TMP/worker2.log")
log "worker 2 started (10.78.0.3): a third machine"
deadline=$(($(date +%s) + 60))
while alive "$H_PID"; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "the hostile program was not refused on both connections within 60 s"
  sleep 0.2
done
h_rc=0
wait "$H_PID" || h_rc=$?
[ "$h_rc" -eq 0 ] || fail "the hostile program ended with $h_rc (1: not every connection was cut off): $(cat "$TMP/hostile.log")"
refused=$(grep -c 'refused for good: code 9' "$TMP/hostile.log" || true)
[ "$refused" -eq 2 ] || fail "expected both connections refused with REJECT_CUT_OFF (9), got: $(cat "$TMP/hostile.log")"
log "both hostile connections cut off at once"

# 5. Worker 2 alone confirms nothing; worker 1 back lets the campaign finish.
wait_for_line "$TMP/master.log" 'waits for a second machine to confirm' 60 "$MASTER_PID"
log "worker 2 alone: $(grep -m1 -o 'waits for a second machine to confirm.*' "$TMP/master.log")"
W1_PID=$(start_worker "$NS_W1" w1 "$TMP/worker1-again.log")
log "worker 1 started again (10.78.0.2)"

log "waiting for the master to finish (at most ${MASTER_DEADLINE_S} s)"
deadline=$(($(date +%s) + MASTER_DEADLINE_S))
while alive "$MASTER_PID"; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "the master still runs after ${MASTER_DEADLINE_S} s"
  sleep 0.2
done
master_rc=0
wait "$MASTER_PID" || master_rc=$?
[ "$master_rc" -eq 0 ] || fail "master exit status $master_rc (expected 0)"

# 6. Checks.
status_text=$("$CHAINLAB" status --db "$DB")
echo "$status_text" | sed 's/^/    /'
HASH=$("$CHAINLAB" status --db "$DB" --lineage-hash)
log "lineage hash: $HASH, reference $REF_HASH"
[ "$HASH" = "$REF_HASH" ] || fail "the liar changed the lineage"
[ "$(sql "$DB" "select count(*) from workers where worker_id like 'hostile/%' and status = 'cut_off'")" -eq 2 ] ||
  fail "the hostile connections are not both cut off in the workers table"
[ "$(sql "$DB" "select count(*) from workers where worker_id not like 'hostile/%' and status = 'cut_off'")" -eq 0 ] ||
  fail "an honest worker was cut off"
[ "$(sql "$DB" "select count(distinct peer_address) from workers where worker_id like 'hostile/%'")" = 1 ] &&
  [ "$(sql "$DB" "select peer_address from workers where worker_id = 'hostile/1'")" = "$HOSTILE_IP" ] ||
  fail "the hostile connections are not recorded at their address $HOSTILE_IP"
grep -q "cut off: hostile/" <<<"$status_text" || fail "chainlab status does not list the hostile connections"
[ "$(sql "$DB" "select coalesce(sum(results_verified), 0) from workers where worker_id not like 'hostile/%'")" -gt 0 ] ||
  fail "no result was confirmed by two machines"

teardown
[ ${#LEFT[@]} -eq 0 ] || fail "cleanup left behind: ${LEFT[*]}"
echo "netns verification: PASS (hash $HASH)"
