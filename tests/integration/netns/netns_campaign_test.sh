#!/usr/bin/env bash
# A small campaign across network namespaces, as a user would run it across machines.
#
#   netns_campaign_test.sh /path/to/chainlab
#
# Four namespaces, all named with this script's PID so that parallel runs do not clash:
#   cl-br-PID  a bridge (br0) and the bridge ends of three veth pairs (vm, vw1, vw2)
#   cl-m-PID   the master, eth0 10.77.0.1/24
#   cl-w1-PID  worker 1,   eth0 10.77.0.2/24
#   cl-w2-PID  worker 2,   eth0 10.77.0.3/24
# Nothing is created in the root namespace, and 10.77.0.0/24 is only ever contacted from inside
# the namespaces. The test
#   1. runs the campaign locally (`chainlab run`, loopback, root namespace) for the reference hash;
#   2. runs it again with the master in cl-m and one worker in each of cl-w1 and cl-w2, with CURVE
#      keys from `chainlab keygen` (CL_NETNS_CURVE=0: plaintext with --insecure);
#   3. takes worker 1's link down mid-run for ~4 s (the master must notice the silent worker and
#      requeue its evaluations; worker 2 goes on evaluating, while the results that change a lineage
#      wait for a second machine: scheduler.confirm_machines auto is 2 here), then brings it back
#      (worker 1 should rejoin);
#   4. optionally drops worker 2's packets to the master with iptables for 3 s (CL_NETNS_IPTABLES=0
#      turns this off);
#   5. checks: the master exits 0, "8 of 8 runs done", the lineage hash equals the reference, both
#      workers appear in the workers table, worker 1 evaluated before the cut (and after it, when the
#      campaign lasted long enough for it to rejoin).
# Everything started is stopped by PID and the namespaces and temp dir are removed on any exit
# (CL_NETNS_KEEP=1 keeps the temp dir for a post-mortem). Exit 77 (skip) without root or `ip netns`.
set -euo pipefail

readonly T0=$(date +%s.%N)
TEST_NAME=netns
HARNESS_T0=$T0
# log, fail, alive, wait_gone, stop_pid, wait_for_line, sql; netns_bridge, netns_connect.
source "$(dirname "$0")/../lib/harness.sh"
source "$(dirname "$0")/../lib/netns.sh"

# ---------------------------------------------------------------------------------------------
# Preconditions.
if [ $# -lt 1 ]; then
  echo "usage: $0 /path/to/chainlab" >&2
  exit 2
fi
CHAINLAB=$(readlink -f "$1")
[ -x "$CHAINLAB" ] || { echo "$0: $1 is not an executable" >&2; exit 2; }
netns_require sqlite3 bc timeout

readonly NS_M="cl-m-$$" NS_W1="cl-w1-$$" NS_W2="cl-w2-$$" NS_BR="cl-br-$$"
readonly NAMESPACES=("$NS_M" "$NS_W1" "$NS_W2" "$NS_BR")
readonly MASTER_IP=10.77.0.1 PORT=5555
readonly ENDPOINT="tcp://$MASTER_IP:$PORT"
readonly MASTER_DEADLINE_S=180 REFERENCE_DEADLINE_S=120
IPTABLES_VARIANT=${CL_NETNS_IPTABLES:-1}

TMP=""
MASTER_PID="" W1_PID="" W2_PID=""
CREATED_NS=()
declare -A EVALUATOR_PIDS=()  # evaluator children of the worker supervisors (killed with them)

# ---------------------------------------------------------------------------------------------
# Processes, by PID only.

# Records the current evaluator children of worker supervisor $1.
note_children() {
  local sup=$1 child
  [ -n "$sup" ] && [ -r "/proc/$sup/task/$sup/children" ] || return 0
  for child in $(cat "/proc/$sup/task/$sup/children" 2>/dev/null); do EVALUATOR_PIDS[$child]=1; done
}

# Stops every process started here (workers' evaluators included), deletes the namespaces (and so
# the veths and the iptables rule) and the temp dir. Sets LEFT to whatever survived.
LEFT=()
TORN_DOWN=0
teardown() {
  local pid ns
  LEFT=()
  [ "$TORN_DOWN" = 0 ] || return 0
  TORN_DOWN=1
  note_children "$W1_PID"
  note_children "$W2_PID"
  # Supervisors forward SIGTERM to their evaluators, which send a drain and exit (up to ~2 s of
  # ZeroMQ linger); a supervisor killed outright takes its evaluators with it (PDEATHSIG).
  for pid in $MASTER_PID $W1_PID $W2_PID; do
    if alive "$pid"; then kill -TERM "$pid" 2>/dev/null || true; fi
  done
  for pid in $MASTER_PID $W1_PID $W2_PID; do stop_pid "$pid" 8; done
  for pid in "${!EVALUATOR_PIDS[@]}"; do
    wait_gone "$pid" 5 || stop_pid "$pid" 3
  done
  for pid in $MASTER_PID $W1_PID $W2_PID; do wait "$pid" 2>/dev/null || true; done
  for pid in $MASTER_PID $W1_PID $W2_PID "${!EVALUATOR_PIDS[@]}"; do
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
  if [ "$TORN_DOWN" = 0 ]; then
    teardown
    [ ${#LEFT[@]} -ne 0 ] || log "cleanup: all processes stopped, namespaces and temp dir removed"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'log "interrupted (SIGINT): cleaning up"; exit 130' INT
trap 'log "interrupted (SIGTERM): cleaning up"; exit 143' TERM

# ---------------------------------------------------------------------------------------------
# Helpers.

# Seconds since the epoch of a spdlog line "[YYYY-mm-dd HH:MM:SS.mmm] ..." (local time).
line_time() { date -d "$(sed -E 's/^\[([^]]+)\].*$/\1/' <<<"$1")" +%s.%N; }

# The worker id (host:pid/index) of the first evaluator that joined, from a worker's log.
evaluator_id() {
  local pid
  pid=$(grep -Eo '\[worker [0-9]+\] \[info\] joined campaign' "$1" | head -n 1 | grep -Eo '[0-9]+') || return 1
  sql "$DB" "select worker_id from workers where pid = $pid"
}

worker_evaluations() { sql "$DB" "select coalesce(sum(evaluations), 0) from workers where worker_id = '$1'"; }

# ---------------------------------------------------------------------------------------------
# The namespaces.
TMP=$(mktemp -d /tmp/cl-netns-$$.XXXXXX)
DB="$TMP/netns.db"
cp "$(dirname "$0")/../small.toml" "$TMP/small.toml"  # the integration tests' small campaign

log "chainlab: $CHAINLAB"
log "creating namespaces ${NAMESPACES[*]}"
for ns in "${NAMESPACES[@]}"; do
  if ! ip netns add "$ns" 2>"$TMP/netns-add.err"; then
    [ ${#CREATED_NS[@]} -eq 0 ] && skip "cannot create a network namespace: $(cat "$TMP/netns-add.err")"
    fail "ip netns add $ns: $(cat "$TMP/netns-add.err")"
  fi
  CREATED_NS+=("$ns")
  ip -n "$ns" link set lo up
done
netns_bridge "$NS_BR"
netns_connect "$NS_BR" "$NS_M" vm 10.77.0.1
netns_connect "$NS_BR" "$NS_W1" vw1 10.77.0.2
netns_connect "$NS_BR" "$NS_W2" vw2 10.77.0.3
log "bridge br0 in $NS_BR; master 10.77.0.1 in $NS_M, workers 10.77.0.2 in $NS_W1, 10.77.0.3 in $NS_W2"

# ---------------------------------------------------------------------------------------------
# The local reference, on loopback in the root namespace.
reference_run "$TMP" "$TMP/small.toml"

# ---------------------------------------------------------------------------------------------
# The campaign across namespaces.
# With CURVE keys (docs/security.md), as a campaign across machines should run; CL_NETNS_CURVE=0
# runs it plaintext with --insecure instead.
MASTER_SECURITY=(--insecure) W1_SECURITY=() W2_SECURITY=()
if [ "${CL_NETNS_CURVE:-1}" = 1 ]; then
  mkdir "$TMP/allowed"
  for name in master w1 w2; do
    "$CHAINLAB" keygen --out "$TMP/$name" >/dev/null 2>>"$TMP/keygen.log" || fail "chainlab keygen --out $name failed"
  done
  cp "$TMP/w1.pub" "$TMP/w2.pub" "$TMP/allowed/"
  MASTER_SECURITY=(--curve-secret "$TMP/master.key" --allow "$TMP/allowed")
  W1_SECURITY=(--curve-key "$TMP/w1.key" --server-public "$TMP/master.pub")
  W2_SECURITY=(--curve-key "$TMP/w2.key" --server-public "$TMP/master.pub")
fi
log "starting the master in $NS_M on $ENDPOINT (${MASTER_SECURITY[0]})"
ip netns exec "$NS_M" "$CHAINLAB" master --db "$DB" --create --config "$TMP/small.toml" --bind "$ENDPOINT" "${MASTER_SECURITY[@]}" -q \
  --heartbeat-ms 200 --worker-timeout-ms 3000 >"$TMP/master.log" 2>&1 &
MASTER_PID=$!
wait_for_line "$TMP/master.log" "listening on tcp://$MASTER_IP:$PORT" 30 "$MASTER_PID"
log "master pid $MASTER_PID listening"

ip netns exec "$NS_W1" "$CHAINLAB" worker --connect "$ENDPOINT" -j 1 --heartbeat-ms 200 --master-timeout-ms 2000 \
  "${W1_SECURITY[@]}" >"$TMP/worker1.log" 2>&1 &
W1_PID=$!
ip netns exec "$NS_W2" "$CHAINLAB" worker --connect "$ENDPOINT" -j 1 --heartbeat-ms 200 --master-timeout-ms 2000 \
  "${W2_SECURITY[@]}" >"$TMP/worker2.log" 2>&1 &
W2_PID=$!
campaign_start=$(date +%s.%N)
log "workers: supervisor pids $W1_PID ($NS_W1), $W2_PID ($NS_W2)"
wait_for_line "$TMP/worker1.log" 'joined campaign' 30 "$MASTER_PID"
wait_for_line "$TMP/worker2.log" 'joined campaign' 30 "$MASTER_PID"
if [ "${CL_NETNS_CURVE:-1}" = 1 ]; then
  for name in w1 w2; do
    grep -Fq "accepted CURVE key $(cat "$TMP/$name.pub") (first seen from 10.77.0." "$TMP/master.log" ||
      fail "the master did not log accepting $name's CURVE key from its namespace address"
  done
  log "both workers joined over CURVE"
fi
wait_for_line "$TMP/master.log" 'joined .*2 connected' 30 "$MASTER_PID"
note_children "$W1_PID"
note_children "$W2_PID"
# The master commits every 0.5 s: the workers' rows exist once it has.
deadline=$(($(date +%s) + 10))
until W1_ID=$(evaluator_id "$TMP/worker1.log") && [ -n "$W1_ID" ] && W2_ID=$(evaluator_id "$TMP/worker2.log") &&
  [ -n "$W2_ID" ]; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "the workers' rows did not appear in the workers table"
  sleep 0.1
done
log "both workers joined: worker 1 is $W1_ID, worker 2 is $W2_ID"

# Mid-run: the campaign must be under way (evaluations growing, master alive) at ~2 s.
evals_a=$(sql "$DB" "select sum(evaluations) from runs")
sleep 1
evals_b=$(sql "$DB" "select sum(evaluations) from runs")
[ "$evals_b" -gt "$evals_a" ] || fail "evaluations do not grow ($evals_a -> $evals_b)"
remaining=$(echo "2 - ($(date +%s.%N) - $campaign_start)" | bc)
if [ "$(echo "$remaining > 0" | bc)" -eq 1 ]; then sleep "$remaining"; fi
alive "$MASTER_PID" || fail "the master ended before the link cut (too fast a campaign to test anything)"
evals_cut=$(sql "$DB" "select sum(evaluations) from runs")
log "campaign running: $evals_a -> $evals_b -> $evals_cut evaluations"

# ---------------------------------------------------------------------------------------------
# Worker 1's link down for ~4 s.
cut_time=$(date +%s.%N)
ip -n "$NS_W1" link set eth0 down
log "worker 1's link DOWN (ip -n $NS_W1 link set eth0 down)"
# The master must drop worker 1 once it has been silent for --worker-timeout-ms (3 s); allow it a
# bounded grace beyond that.
deadline=$(($(date +%s) + 14))
until grep -Fq "worker $W1_ID went silent" "$TMP/master.log"; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "the master did not notice worker 1's dead link within 14 s"
  alive "$MASTER_PID" || break
  sleep 0.05
done
seen_time=$(date +%s.%N)
silent_line=$(grep -F "worker $W1_ID went silent" "$TMP/master.log" | head -n 1 || true)
if [ -n "$silent_line" ]; then
  notice_s=$(printf '%.2f' "$(echo "$(line_time "$silent_line") - $cut_time" | bc)")
  log "master noticed after ${notice_s} s: ${silent_line#*\] \[info\] }"
else
  fail "the campaign ended before the master noticed worker 1's dead link: nothing was tested"
fi
worker_line=$(grep -F 'silent for' "$TMP/worker1.log" | head -n 1 || true)
if [ -n "$worker_line" ]; then
  log "worker 1 noticed the silent master after $(printf '%.2f' "$(echo "$(line_time "$worker_line") - $cut_time" | bc)") s"
fi
# Down for ~4 s in all, and for at least 0.6 s after the drop: the master's next commit (every 0.5 s)
# writes worker 1's count as of the drop, which is then all it did before the cut.
wake=$(echo "t = $cut_time + 4; s = $seen_time + 0.6; if (s > t) t = s; t - $(date +%s.%N)" | bc)
if [ "$(echo "$wake > 0" | bc)" -eq 1 ]; then sleep "$wake"; fi
w1_before=$(worker_evaluations "$W1_ID")
up_time=$(date +%s.%N)
ip -n "$NS_W1" link set eth0 up
log "worker 1's link UP after $(printf '%.1f' "$(echo "$up_time - $cut_time" | bc)") s; worker 1 had $w1_before evaluations accepted"

# ---------------------------------------------------------------------------------------------
# Optional: worker 2's packets to the master dropped by iptables for 3 s.
iptables_note="not run"
drop_time=""
if [ "$IPTABLES_VARIANT" = 1 ]; then
  # Let worker 1 rejoin first (bounded), so that someone works meanwhile.
  deadline=$(($(date +%s) + 6))
  while [ "$(grep -Fc "worker $W1_ID joined" "$TMP/master.log")" -lt 2 ] && alive "$MASTER_PID" &&
    [ "$(date +%s)" -lt "$deadline" ]; do
    sleep 0.1
  done
  if ! command -v iptables >/dev/null 2>&1 || ! ip netns exec "$NS_W2" iptables -S OUTPUT >/dev/null 2>&1; then
    iptables_note="skipped (iptables does not work in a namespace here)"
  elif ! alive "$MASTER_PID"; then
    iptables_note="skipped (the campaign was already complete)"
  else
    drop_time=$(date +%s.%N)
    ip netns exec "$NS_W2" iptables -A OUTPUT -d "$MASTER_IP" -j DROP
    log "worker 2's traffic to the master DROPPED (iptables in $NS_W2)"
    sleep 3
    ip netns exec "$NS_W2" iptables -D OUTPUT -d "$MASTER_IP" -j DROP
    log "iptables rule deleted"
    iptables_note="ran for 3 s"
  fi
fi

# ---------------------------------------------------------------------------------------------
# The end of the campaign, bounded.
log "waiting for the master to finish (at most ${MASTER_DEADLINE_S} s)"
deadline=$(($(date +%s) + MASTER_DEADLINE_S))
while alive "$MASTER_PID"; do
  note_children "$W1_PID"
  note_children "$W2_PID"
  [ "$(date +%s)" -lt "$deadline" ] || fail "the master still runs after ${MASTER_DEADLINE_S} s"
  sleep 0.2
done
master_rc=0
wait "$MASTER_PID" || master_rc=$?
end_time=$(date +%s.%N)
log "master exited with status $master_rc after $(printf '%.1f' "$(echo "$end_time - $campaign_start" | bc)") s"
[ "$master_rc" -eq 0 ] || fail "master exit status $master_rc (expected 0)"

# ---------------------------------------------------------------------------------------------
# Checks.
status_text=$("$CHAINLAB" status --db "$DB")
echo "$status_text" | sed 's/^/    /'
grep -q "8 of 8 runs done" <<<"$status_text" || fail "chainlab status does not say '8 of 8 runs done'"
HASH=$("$CHAINLAB" status --db "$DB" --lineage-hash)
log "lineage hash: netns $HASH, reference $REF_HASH"
[ "$HASH" = "$REF_HASH" ] || fail "the lineage hash differs from the local reference"

log "workers table (worker_id | host | evaluations):"
sql "$DB" "select worker_id, host, evaluations from workers order by worker_id" | sed 's/^/    /'
for id in "$W1_ID" "$W2_ID"; do
  [ "$(sql "$DB" "select count(*) from workers where worker_id = '$id'")" -eq 1 ] || fail "worker $id is not in the workers table"
done
w1_total=$(worker_evaluations "$W1_ID")
w2_total=$(worker_evaluations "$W2_ID")
w1_after=$((w1_total - w1_before))
total=$(sql "$DB" "select sum(evaluations) from runs")
log "evaluations: $total in all; worker 1 $w1_before before the cut + $w1_after after it; worker 2 $w2_total"
[ "$w1_before" -gt 0 ] || fail "worker 1 did no evaluation before the cut"
[ "$w2_total" -gt 0 ] || fail "worker 2 did no evaluation"
# Every accepted result is counted for exactly one worker, the requeued ones included: at least every
# applied evaluation, at most those plus the confirmations (docs/verification.md) and the evaluations
# made ahead (docs/speculation.md).
confirmations=$(sql "$DB" "select coalesce(sum(results_verified), 0) from workers")
ahead=$(sql "$DB" "select coalesce(sum(speculative_dispatched), 0) from runs")
[ $((w1_total + w2_total)) -ge "$total" ] || fail "the workers' counts ($w1_total + $w2_total) are below $total evaluations"
[ $((w1_total + w2_total)) -le $((total + confirmations + ahead)) ] ||
  fail "the workers' counts ($w1_total + $w2_total) exceed $total evaluations + $confirmations confirmations + $ahead ahead"

w1_joins=$(grep -Fc "worker $W1_ID joined" "$TMP/master.log" || true)
rejoin_line=$(grep -F "worker $W1_ID joined" "$TMP/master.log" | sed -n 2p || true)
rejoin_note="did not rejoin"
if [ -n "$rejoin_line" ]; then
  rejoin_note="rejoined $(printf '%.2f' "$(echo "$(line_time "$rejoin_line") - $up_time" | bc)") s after the link came up"
fi
log "worker 1 $rejoin_note; joins: $w1_joins"
# A campaign that went on for 3 s after the link came back leaves worker 1 ample time to rejoin (its
# reconnection attempts are at most ~2.5 s apart: the 2 s master timeout plus a 250-500 ms backoff)
# and to evaluate.
if [ "$(echo "$end_time - $up_time > 3" | bc)" -eq 1 ]; then
  [ "$w1_joins" -ge 2 ] || fail "worker 1 did not rejoin although the campaign ran on for 3+ s after the link came back"
  [ "$w1_after" -gt 0 ] || fail "worker 1 rejoined but did no evaluation after the cut"
else
  log "note: the campaign ended within 3 s of the link coming back; worker 1's rejoin is not required"
fi
w2_drops=$(grep -Fc "worker $W2_ID went silent" "$TMP/master.log" || true)
w2_joins=$(grep -Fc "worker $W2_ID joined" "$TMP/master.log" || true)
w2_silent_line=$(grep -F "worker $W2_ID went silent" "$TMP/master.log" | head -n 1 || true)
if [ -n "$drop_time" ] && [ -n "$w2_silent_line" ]; then
  iptables_note="$iptables_note, the master dropped worker 2 $(printf '%.2f' "$(echo "$(line_time "$w2_silent_line") - $drop_time" | bc)") s after the DROP"
fi
log "iptables variant: $iptables_note; master dropped worker 2 $w2_drops time(s), worker 2 joined $w2_joins time(s)"
grep -E '\[(warning|error)\]' "$TMP/master.log" "$TMP/worker1.log" "$TMP/worker2.log" | sed "s|$TMP/||; s/^/    /" || true
log "master noticed the dead link after ${notice_s:-?} s"

log "cleanup: stopping the workers, deleting the namespaces"
teardown
[ ${#LEFT[@]} -eq 0 ] || fail "cleanup left behind: ${LEFT[*]}"
log "cleanup: no process, namespace or file left (run took $(printf '%.1f' "$(echo "$(date +%s.%N) - $T0" | bc)") s)"
echo "netns campaign: PASS (hash $HASH)"
