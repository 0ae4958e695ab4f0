#!/usr/bin/env bash
# deploy/slurm/chainlab.sbatch on a real Slurm cluster brought up on this machine.
#
#   slurm_campaign_test.sh /path/to/chainlab
#
# The cluster (Debian's slurm-wlm and munge, daemons started by hand, all state in a temp dir,
# never /etc/slurm; everything named with this script's PID so that parallel runs do not clash):
#   cl-sbr-PID  a bridge (br0, 10.78.0.254/24) and slurmctld, its hostname "ctl" (own UTS namespace);
#               sbatch, squeue, scontrol and scancel run here too
#   cl-sn1-PID  node n1: slurmd, eth0 10.78.0.1/24, hostname n1, 2 CPUs
#   cl-sn2-PID  node n2: slurmd, eth0 10.78.0.2/24, hostname n2, 2 CPUs
#   munged      on a socket in the temp dir, with a key made here
# slurmd needs /sys/fs/cgroup, which `ip netns exec` hides: it enters its namespace with nsenter.
# Nothing is created in the root namespace, and 10.78.0.0/24 is only contacted from inside them.
#
# The test
#   1. runs the campaign locally (`chainlab run`, loopback) for the reference lineage hash;
#   2. submits chainlab.sbatch with sbatch (4 tasks on n1+n2: the master in the batch shell on n1, not
#      a step of its own, and three workers laid out n1 x1, n2 x2), keyed (CurveZMQ; CL_SLURM_CURVE=0:
#      plaintext with --insecure): the copy of the script in the relocatable bundle made from this
#      build and unpacked here, without --chainlab, so the job must find the bundle's chainlab by
#      itself (deploy/bundle/README.md, "The launchers");
#   3. once workers on both nodes have evaluated, cancels the job with scancel: the master must get
#      SIGTERM, commit and exit 130, and the script must say so;
#   4. resubmits the same command (with --requeue-at-timeout); mid-run sends the batch shell the
#      time-limit warning (SIGUSR1, `scancel --batch --signal=USR1`): the job must stop its master
#      and requeue itself, and its second start resumes the database and completes the campaign;
#   5. checks "8 of 8 runs done", the lineage hash equals the reference, workers of both nodes are
#      in the workers table, and no process of the job outlives it;
#   6. (keyed) submits a job on a fresh database whose workers' key is not on the allow-list: every
#      worker exits 3, and the job must stop its master and FAIL saying so, not idle to its limit;
#   7. the other way round: a master outside the cluster (in the controller's namespace, 10.78.0.254,
#      as on a lab machine) and deploy/slurm/chainlab-workers.sbatch's workers-only job on n1+n2: the
#      job must end COMPLETED by itself when the campaign completes (--exit-when-complete), the master
#      exit 0, with the reference's lineage hash and workers of both nodes.
#   8. the workers-only job again with no master left to answer: its workers give up
#      (--give-up-after 5s, exit 5) and the job ends FAILED saying so; and chainlab.sbatch on a
#      database never created (`chainlab create` is the creating step): FAILED at once, exit 2,
#      naming the path and the creating step, nothing written.
# Every daemon is stopped by PID, any job process left over (found by the SLURM_CONF of this test in
# its environment, which nothing else has) is killed by PID, the namespaces and the temp dir are
# removed on any exit (CL_SLURM_KEEP=1 keeps the temp dir). Needs root and the packages of
# deploy/install-deps.sh; without them it FAILS.
set -euo pipefail
TEST_NAME=slurm
source "$(dirname "$0")/../lib/harness.sh"
source "$(dirname "$0")/../lib/netns.sh"
export PATH=$PATH:/usr/sbin:/sbin

[ $# -ge 1 ] || { echo "usage: $0 /path/to/chainlab" >&2; exit 2; }
CHAINLAB=$(readlink -f "$1")
[ -x "$CHAINLAB" ] || { echo "$0: $1 is not an executable" >&2; exit 2; }
SOURCE=$(readlink -f "$(dirname "$0")/../../..")
BUILD_DIR=$(dirname "$(dirname "$CHAINLAB")")  # BUILD/cli/chainlab
SBATCH_SCRIPT=$SOURCE/deploy/slurm/chainlab.sbatch
WORKERS_SCRIPT=$SOURCE/deploy/slurm/chainlab-workers.sbatch
[ -r "$SBATCH_SCRIPT" ] || fail "no $SBATCH_SCRIPT"
[ -r "$WORKERS_SCRIPT" ] || fail "no $WORKERS_SCRIPT"
require_root "network namespaces and Slurm's daemons"
# --help (answered before the script looks for Slurm): the header's usage block, and only it.
help_out=$(bash "$SBATCH_SCRIPT" --help 2>&1) || fail "chainlab.sbatch --help exited non-zero"
grep -q '^  sbatch \[SBATCH OPTIONS\] deploy/slurm/chainlab.sbatch --db' <<<"$help_out" || fail "--help lacks the usage line: $help_out"
grep -q -- '--server-public MASTER.pub\]$' <<<"$help_out" || fail "--help lacks the key options: $help_out"
[ "$(wc -l <<<"$help_out")" -eq 5 ] || fail "--help prints more than the 5 usage lines: $help_out"
require_tools ip nsenter unshare slurmctld slurmd slurmstepd sbatch squeue scontrol scancel sinfo munged mungekey \
  sqlite3 bc timeout flock

readonly NS_BR="cl-sbr-$$" NS_N1="cl-sn1-$$" NS_N2="cl-sn2-$$"
readonly NAMESPACES=("$NS_BR" "$NS_N1" "$NS_N2")
readonly CTLD_IP=10.78.0.254
readonly REFERENCE_DEADLINE_S=150 CLUSTER_UP_S=30 FIRST_JOB_PROGRESS_S=120 JOB_END_S=60 SECOND_JOB_S=240
readonly JOB_NAME="cl-test-$$"

TMP="" MUNGED_PID="" CTLD_PID="" N1_PID="" N2_PID="" OUTSIDE_MASTER_PID=""
CREATED_NS=()

# ---------------------------------------------------------------------------------------------
# Slurm commands run in the controller's namespace, against this test's config.
in_ctl() { nsenter --net="/run/netns/$NS_BR" env SLURM_CONF="$TMP/slurm.conf" "$@"; }
job_state() { in_ctl scontrol show job -o "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2; }

# The PIDs of processes that carry this test's SLURM_CONF in their environment (the daemons, the
# step daemons and every job process), other than this script.
marked_pids() {
  grep -lzxF "SLURM_CONF=$TMP/slurm.conf" /proc/[0-9]*/environ 2>/dev/null | sed -E 's|^/proc/([0-9]+)/environ$|\1|' |
    grep -vx "$$" || true
}
# Those of them that belong to jobs: neither the daemons nor their own children (slurmctld's
# slurmscriptd).
job_pids() {
  local pid ppid
  for pid in $(marked_pids); do
    case " $MUNGED_PID $CTLD_PID $N1_PID $N2_PID " in *" $pid "*) continue ;; esac
    ppid=$(sed -E 's/^.*\) . ([0-9]+) .*$/\1/' "/proc/$pid/stat" 2>/dev/null) || continue
    case " $MUNGED_PID $CTLD_PID $N1_PID $N2_PID " in *" $ppid "*) continue ;; esac
    echo "$pid"
  done
}

LEFT=()
TORN_DOWN=0
teardown() {
  local pid ns job
  LEFT=()
  [ "$TORN_DOWN" = 0 ] || return 0
  TORN_DOWN=1
  # Jobs first, through Slurm (their processes get SIGTERM, then SIGKILL after KillWait).
  if alive "$CTLD_PID"; then
    for job in $(in_ctl squeue -h -o %i 2>/dev/null); do in_ctl scancel "$job" 2>/dev/null || true; done
    for _ in $(seq 1 200); do
      [ -z "$(in_ctl squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.1
    done
  fi
  for pid in $OUTSIDE_MASTER_PID $N1_PID $N2_PID $CTLD_PID; do stop_pid "$pid" 10; done
  # Step daemons and job processes are not the slurmds' children: whatever is left, by PID.
  for pid in $(marked_pids); do
    [ "$pid" = "$MUNGED_PID" ] && continue
    log "cleanup: pid $pid ($(tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | cut -c1-60)) outlived the cluster"
    stop_pid "$pid" 5
  done
  stop_pid "$MUNGED_PID" 10
  for pid in $N1_PID $N2_PID $CTLD_PID $MUNGED_PID; do wait "$pid" 2>/dev/null || true; done
  for pid in $N1_PID $N2_PID $CTLD_PID $MUNGED_PID $(marked_pids); do
    if alive "$pid"; then LEFT+=("pid:$pid"); fi
  done
  netns_teardown
  remove_tmp "$TMP" "${CL_SLURM_KEEP:-0}"
  [ ${#LEFT[@]} -eq 0 ] || echo "cleanup: left behind: ${LEFT[*]}" >&2
}

cleanup() {
  local rc=$?
  set +e
  trap - EXIT INT TERM
  if [ "$rc" -ne 0 ] && [ -n "$TMP" ] && [ "$TORN_DOWN" = 0 ]; then
    for f in "$TMP"/job-*.out "$TMP"/log/*.log "$TMP"/*.log; do
      [ -s "$f" ] || continue
      echo "----- last lines of ${f#$TMP/} -----"
      tail -n 25 "$f"
    done
  fi
  if [ "$TORN_DOWN" = 0 ]; then
    teardown
    [ ${#LEFT[@]} -ne 0 ] || log "cleanup: daemons stopped, namespaces and temp dir removed"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'log "interrupted (SIGINT): cleaning up"; exit 130' INT
trap 'log "interrupted (SIGTERM): cleaning up"; exit 143' TERM

# ---------------------------------------------------------------------------------------------
# The campaign: 8 runs, like the netns test's, longer (24,000 steps a run: at 12,000 an unloaded
# machine had done 6 of 8 runs by the cancel, leaving job 2 too little for its time-limit part)
# so that the cancel lands mid-run.
TMP=$(mktemp -d /tmp/cl-slurm-$$.XXXXXX)
chmod 755 "$TMP"
cat >"$TMP/small.toml" <<'EOF'
[campaign]
name = "slurm-small"
seed = 11
regimes = ["quadruped", "hexapod"]
initial_distances = [0.0, 1.0]
runs_per_trial = 2
[budget]
unit = "steps"
per_run = 24000
[scaffold]
failure_generations = 20
EOF

# The reference first, alone on the machine (it times how long the campaign takes).
reference_run "$TMP" "$TMP/small.toml"

# The bundle made from this build, unpacked as on shared storage: the main job is its copy of
# chainlab.sbatch, submitted without --chainlab.
(cd "$SOURCE" && NO_BUILD=1 BUILD_DIR="$BUILD_DIR" deploy/bundle/make-bundle.sh "$TMP") >"$TMP/make-bundle.log" 2>&1 ||
  fail "make-bundle.sh failed: $(tail -n 5 "$TMP/make-bundle.log")"
mkdir -p "$TMP/opt"
tar -xzf "$TMP"/chainlab-*.tar.gz -C "$TMP/opt"
BUNDLE_ROOT=$(ls -d "$TMP"/opt/chainlab-*)
SBATCH_SCRIPT=$BUNDLE_ROOT/deploy/slurm/chainlab.sbatch
[ -x "$SBATCH_SCRIPT" ] || fail "the bundle holds no executable deploy/slurm/chainlab.sbatch"
log "bundle $(basename "$BUNDLE_ROOT") unpacked: the job is $SBATCH_SCRIPT"

# ---------------------------------------------------------------------------------------------
# The network.
log "creating namespaces ${NAMESPACES[*]}"
for ns in "${NAMESPACES[@]}"; do
  ip netns add "$ns" 2>"$TMP/netns-add.err" || fail "ip netns add $ns: $(cat "$TMP/netns-add.err")"
  CREATED_NS+=("$ns")
  ip -n "$ns" link set lo up
done
netns_bridge "$NS_BR" "$CTLD_IP/24"
netns_connect "$NS_BR" "$NS_N1" vn1 10.78.0.1
netns_connect "$NS_BR" "$NS_N2" vn2 10.78.0.2

# ---------------------------------------------------------------------------------------------
# munge and Slurm.
mkdir -p "$TMP/munge" "$TMP/munge-socket" "$TMP/state" "$TMP/spool/n1" "$TMP/spool/n2" "$TMP/log"
chmod 700 "$TMP/munge"
chmod 755 "$TMP/munge-socket"
mungekey --create --keyfile="$TMP/munge/munge.key" >"$TMP/log/mungekey.log" 2>&1 || fail "mungekey: $(cat "$TMP/log/mungekey.log")"
SLURM_CONF="$TMP/slurm.conf" munged -F --force --socket="$TMP/munge-socket/munge.socket" \
  --key-file="$TMP/munge/munge.key" --log-file="$TMP/log/munged.log" --pid-file="$TMP/munge/munged.pid" \
  --seed-file="$TMP/munge/munged.seed" >"$TMP/log/munged.out" 2>&1 &
MUNGED_PID=$!

cat >"$TMP/slurm.conf" <<EOF
# A two-node test cluster; every path is under $TMP.
ClusterName=cltest$$
SlurmctldHost=ctl($CTLD_IP)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
# cred_expire (default 120 s) is also how long a requeued job waits before it may start again.
AuthInfo=socket=$TMP/munge-socket/munge.socket,cred_expire=10
CredType=cred/munge
StateSaveLocation=$TMP/state
SlurmdSpoolDir=$TMP/spool/%n
SlurmctldPidFile=$TMP/slurmctld.pid
SlurmdPidFile=$TMP/slurmd-%n.pid
SlurmctldLogFile=$TMP/log/slurmctld.log
SlurmdLogFile=$TMP/log/slurmd-%n.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# Schedule every 2 s (default 60 s): a requeued job starts soon after its cred_expire delay.
SchedulerParameters=sched_interval=2,bf_interval=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
# The master needs about a second to commit; a short KillWait keeps the test short.
KillWait=10
MinJobAge=60
NodeName=n1 NodeAddr=10.78.0.1 CPUs=2 RealMemory=2000 State=UNKNOWN
NodeName=n2 NodeAddr=10.78.0.2 CPUs=2 RealMemory=2000 State=UNKNOWN
PartitionName=test Nodes=n1,n2 Default=YES MaxTime=INFINITE State=UP
EOF
deadline=$(($(date +%s) + 10))
until [ -S "$TMP/munge-socket/munge.socket" ]; do
  alive "$MUNGED_PID" || fail "munged ended: $(tail -n 5 "$TMP/log/munged.out")"
  [ "$(date +%s)" -lt "$deadline" ] || fail "munged did not create its socket within 10 s"
  sleep 0.05
done

# Each daemon in its own UTS namespace (hostname ctl, n1, n2: slurmctld checks SlurmctldHost against
# it, and the workers' ids then name their node); SLURM_CONF marks every process of this cluster.
start_daemon() {  # start_daemon NAMESPACE HOSTNAME LOG COMMAND...
  local ns=$1 host=$2 logf=$3
  shift 3
  nsenter --net="/run/netns/$ns" env SLURM_CONF="$TMP/slurm.conf" \
    unshare --uts sh -c 'hostname "$0" && exec "$@"' "$host" "$@" >"$logf" 2>&1 &
}
start_daemon "$NS_BR" ctl "$TMP/log/slurmctld.out" slurmctld -D -i -f "$TMP/slurm.conf"
CTLD_PID=$!
start_daemon "$NS_N1" n1 "$TMP/log/slurmd-n1.out" slurmd -D -N n1 -f "$TMP/slurm.conf"
N1_PID=$!
start_daemon "$NS_N2" n2 "$TMP/log/slurmd-n2.out" slurmd -D -N n2 -f "$TMP/slurm.conf"
N2_PID=$!
up_start=$(date +%s.%N)
deadline=$(($(date +%s) + CLUSTER_UP_S))
until [ "$(in_ctl sinfo -h -t idle -o %D 2>/dev/null)" = 2 ]; do
  for pid in $CTLD_PID $N1_PID $N2_PID; do alive "$pid" || fail "a Slurm daemon (pid $pid) ended"; done
  [ "$(date +%s)" -lt "$deadline" ] || fail "the nodes are not idle after ${CLUSTER_UP_S}s: $(in_ctl sinfo 2>&1)"
  sleep 0.1
done
log "cluster up in $(elapsed "$up_start") s: slurmctld $CTLD_PID ($NS_BR), slurmd n1 $N1_PID ($NS_N1), n2 $N2_PID ($NS_N2), munged $MUNGED_PID"

# ---------------------------------------------------------------------------------------------
# The job, as a user would submit it (the header's defaults overridden on sbatch's command line).
DB="$TMP/campaign.db"
# Keys (`chainlab keygen`), as a campaign on a cluster network should run; CL_SLURM_CURVE=0 runs the
# job with --insecure instead. A binary without `chainlab keygen` fails the test.
KEY_ARGS=()
if [ "${CL_SLURM_CURVE:-1}" = 1 ]; then
  KEYED=1
  "$CHAINLAB" keygen --help >/dev/null 2>&1 || fail "this chainlab has no 'keygen' command (CL_SLURM_CURVE=0 for plaintext)"
  mkdir -p -m 700 "$TMP/keys/workers"
  for name in master worker stranger; do
    "$CHAINLAB" keygen --out "$TMP/keys/$name" >/dev/null || fail "chainlab keygen ($name) failed"
  done
  cp "$TMP/keys/worker.pub" "$TMP/keys/workers/"
  KEY_ARGS=(--master-key "$TMP/keys/master.key" --allow "$TMP/keys/workers"
    --worker-key "$TMP/keys/worker.key" --server-public "$TMP/keys/master.pub")
else
  KEYED=0
fi
log "keys: $([ "$KEYED" = 1 ] && echo "CurveZMQ (chainlab keygen)" || echo "none: the job runs --insecure (CL_SLURM_CURVE=0)")"
submit() {  # submit [DB [KEY OPTIONS...]]: the command as a user gives it (default: this test's DB and keys)
  local db=${1:-$DB}
  local keys=("${KEY_ARGS[@]}")
  [ $# -lt 2 ] || keys=("${@:2}")
  in_ctl sbatch --parsable -J "$JOB_NAME" -D "$TMP" -o "$TMP/job-%j.out" --ntasks=4 --mem-per-cpu=100M --time=30 \
    "$SBATCH_SCRIPT" --db "$db" --config "$TMP/small.toml" --requeue-at-timeout \
    --verify adopted --log-file "$TMP/master.log" --lease-seconds 60 --prefetch 2 "${keys[@]}"
}

# Waits up to $2 s for job $1 to leave the running states; sets FINAL_STATE.
wait_job_end() {
  local deadline
  deadline=$(($(date +%s) + $2))
  while :; do
    FINAL_STATE=$(job_state "$1")
    case "$FINAL_STATE" in PENDING | RUNNING | CONFIGURING | COMPLETING | SUSPENDED | REQUEUED) ;; *) return 0 ;; esac
    [ "$(date +%s)" -lt "$deadline" ] || fail "job $1 is still $FINAL_STATE after $2 s"
    sleep 0.2
  done
}

# The hosts (n1, n2) of the workers that have evaluations in the database.
worker_hosts() { sql "$DB" "select distinct substr(worker_id, 1, instr(worker_id, ':') - 1) from workers where evaluations > 0 order by 1" | tr '\n' ' '; }

# The creating step, once (README, "Running on a cluster"): the job itself never creates a campaign.
"$CHAINLAB" create --db "$DB" --config "$TMP/small.toml" >/dev/null || fail "chainlab create failed"
JOB1=$(submit) || fail "sbatch failed"
log "job $JOB1 submitted (sbatch $(basename "$SBATCH_SCRIPT"))"
OUT1="$TMP/job-$JOB1.out"
job_start=$(date +%s.%N)
wait_for_line "$OUT1" 'workers connect to tcp://10\.78\.0\.1:[0-9]+' 60
log "job $JOB1: $(grep -Eo 'master bound .*' "$OUT1")"
# Without --chainlab, the bundle's own (the job found it from the script it was submitted as).
grep -qF "chainlab: $BUNDLE_ROOT/bin/chainlab (chainlab " "$OUT1" ||
  fail "job $JOB1 does not run the bundle's chainlab: $(grep -F 'chainlab: ' "$OUT1" | head -n 1)"
grep -qF "; bundle $(basename "$BUNDLE_ROOT"))" "$OUT1" || fail "job $JOB1's chainlab does not name its bundle"
if [ "$KEYED" = 1 ]; then
  grep -q 'authentication: CurveZMQ' "$OUT1" || fail "the job did not use the keys"
  if grep -q 'WARNING: no CurveZMQ keys' "$OUT1"; then fail "the job warns about keys it was given"; fi
else
  grep -q 'WARNING: no CurveZMQ keys' "$OUT1" || fail "the job did not warn about running without keys"
fi

# Mid-run: evaluations from workers on both nodes, and the campaign not done.
deadline=$(($(date +%s) + FIRST_JOB_PROGRESS_S))
until [ -f "$DB" ] && [ "$(worker_hosts 2>/dev/null)" = "n1 n2 " ]; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "no evaluations from workers on both nodes after ${FIRST_JOB_PROGRESS_S}s (hosts: $(worker_hosts 2>/dev/null))"
  [ "$(job_state "$JOB1")" = RUNNING ] || fail "job $JOB1 is $(job_state "$JOB1") before the cancel"
  sleep 0.2
done
sleep 2
# The master runs in the batch shell (srun would SIGKILL it on SIGTERM), the workers as one step laid
# out around it: one task on n1 (the other is the master's), two on n2.
grep -q 'worker tasks per node: n1 x1, n2 x2' "$OUT1" || fail "the workers' layout is not n1 x1, n2 x2: $(grep 'worker tasks' "$OUT1")"
steps=$(in_ctl squeue -h -s -j "$JOB1" -o %j | sort | tr '\n' ' ')
case "$steps" in *chainlab-master*) fail "the master runs as a Slurm step ($steps), not in the batch shell" ;; esac
case "$steps" in *chainlab-workers*) ;; *) fail "no chainlab-workers step in job $JOB1 (steps: $steps)" ;; esac
master_pid=$(grep -Eo 'master started \(pid [0-9]+\)' "$OUT1" | grep -Eo '[0-9]+' || true)
cmdline() { tr '\0' ' ' <"/proc/$1/cmdline" 2>/dev/null || true; }
[ -n "$master_pid" ] && [[ "$(cmdline "$master_pid")" == *" master "* ]] || fail "no master process at the pid the job logged ($master_pid)"
master_parent=$(sed -E 's/^.*\) . ([0-9]+) .*$/\1/' "/proc/$master_pid/stat")
[[ "$(cmdline "$master_parent")" == *slurm_script* ]] || fail "the master's parent is not the batch shell: $(cmdline "$master_parent")"
log "job $JOB1: master pid $master_pid in the batch shell; steps: $steps"

done_before=$(sql "$DB" "select count(*) from runs where status = 'done'")
evals_before=$(sql "$DB" "select sum(evaluations) from runs")
[ "$done_before" -lt 8 ] || fail "the campaign was complete before the cancel: nothing was tested"
log "job $JOB1 running $(elapsed "$job_start") s: $evals_before evaluations, $done_before of 8 runs done, workers on: $(worker_hosts)"

cancel_time=$(date +%s.%N)
in_ctl scancel "$JOB1"
log "scancel $JOB1"
wait_job_end "$JOB1" "$JOB_END_S"
log "job $JOB1 ended $(elapsed "$cancel_time") s after scancel: $FINAL_STATE"
[ "$FINAL_STATE" = CANCELLED ] || fail "job $JOB1 ended $FINAL_STATE, not CANCELLED"
wait_for_line "$OUT1" 'master ended with status 130' 10
grep -q 'campaign interrupted; everything is committed' "$OUT1" || fail "the batch script did not report the interruption"
evals_after=$(sql "$DB" "select sum(evaluations) from runs")
done_after=$(sql "$DB" "select count(*) from runs where status = 'done'")
log "committed: $evals_after evaluations, $done_after of 8 runs done"
[ "$evals_after" -ge "$evals_before" ] || fail "evaluations went down across the cancel ($evals_before -> $evals_after)"
stray=$(job_pids | tr '\n' ' ')
[ -z "$stray" ] || log "note: job processes still ending after the cancel: $stray"

# ---------------------------------------------------------------------------------------------
# The same command again: the master resumes, the campaign completes.
JOB2=$(submit) || fail "sbatch (resubmission) failed"
OUT2="$TMP/job-$JOB2.out"
log "job $JOB2 submitted (the same command)"
# Mid-run, the time-limit warning (SIGUSR1 to the batch shell, as --signal=B:USR1@300 sends it):
# with --requeue-at-timeout the job stops its master and requeues itself.
wait_for_line "$OUT2" 'workers connect to' 60
deadline=$(($(date +%s) + 60))
until [ "$(sql "$DB" "select sum(evaluations) from runs")" -gt $((evals_after + 40)) ]; do
  [ "$(date +%s)" -lt "$deadline" ] || fail "job $JOB2 made no progress within 60 s"
  sleep 0.2
done
[ "$(sql "$DB" "select count(*) from runs where status = 'done'")" -lt 8 ] || fail "job $JOB2 completed before the time-limit signal"
usr1_time=$(date +%s.%N)
in_ctl scancel --batch --signal=USR1 "$JOB2"
log "job $JOB2: SIGUSR1 to the batch shell (time limit near) at $(sql "$DB" "select sum(evaluations) from runs") evaluations"
wait_for_line "$OUT2" 'requeueing job' 30
wait_for_line "$OUT2" 'restart 1\)' 120
log "job $JOB2 requeued itself and restarted $(elapsed "$usr1_time") s after SIGUSR1"
wait_job_end "$JOB2" "$SECOND_JOB_S"
log "job $JOB2 ended: $FINAL_STATE, $(elapsed "$cancel_time") s after the cancel"
[ "$FINAL_STATE" = COMPLETED ] || fail "job $JOB2 ended $FINAL_STATE, not COMPLETED"
[ "$(grep -c 'resuming campaign' "$OUT2")" -eq 2 ] || fail "job $JOB2's master did not resume the database in both of its runs"
grep -q 'campaign complete' "$OUT2" || fail "job $JOB2 did not report the campaign complete"
# The master options reached the master (the default --verify, so that the lineage is the reference's;
# --log-file proves the passing): the script names them, and the master's log is in the file too.
grep -q "master options: --verify adopted --log-file $TMP/master.log --lease-seconds 60 --prefetch 2" "$OUT2" ||
  fail "job $JOB2 did not name the master options"
grep -q 'verify adopted' "$TMP/master.log" || fail "--log-file $TMP/master.log lacks the master's listening line"
grep -q 'campaign complete' "$TMP/master.log" || fail "--log-file $TMP/master.log lacks the master's log"
# At the end the workers get SIGTERM (scancel --signal to their step) and leave cleanly, not killed.
if grep -Eq 'Killed|did not stop within' "$OUT2"; then fail "job $JOB2's workers were killed instead of stopping"; fi

status_text=$("$CHAINLAB" status --db "$DB")
echo "$status_text" | sed 's/^/    /'
grep -q "8 of 8 runs done" <<<"$status_text" || fail "chainlab status does not say '8 of 8 runs done'"
HASH=$("$CHAINLAB" status --db "$DB" --lineage-hash)
log "lineage hash: slurm $HASH, reference $REF_HASH"
[ "$HASH" = "$REF_HASH" ] || fail "the lineage hash differs from the local reference"
[ "$(worker_hosts)" = "n1 n2 " ] || fail "evaluations are not from workers on both nodes: $(worker_hosts)"
log "workers (worker_id | evaluations):"
sql "$DB" "select worker_id, evaluations from workers order by worker_id" | sed 's/^/    /'

# No process of either job outlives it (steps end with their job; give the step daemons a moment).
deadline=$(($(date +%s) + 15))
while :; do
  stray=$(job_pids | tr '\n' ' ')
  [ -n "$stray" ] || break
  [ "$(date +%s)" -lt "$deadline" ] || fail "processes of the jobs outlive them: $stray"
  sleep 0.2
done

# ---------------------------------------------------------------------------------------------
# Workers the master refuses (their key is not on the allow-list): they exit 3, and the job must stop
# its master and fail with a clear message within seconds, not wait for its time limit.
if [ "$KEYED" = 1 ]; then
  "$CHAINLAB" create --db "$TMP/refused.db" --config "$TMP/small.toml" >/dev/null || fail "chainlab create failed"
  JOB3=$(submit "$TMP/refused.db" --master-key "$TMP/keys/master.key" --allow "$TMP/keys/workers" \
    --worker-key "$TMP/keys/stranger.key" --server-public "$TMP/keys/master.pub") || fail "sbatch (refused workers) failed"
  OUT3="$TMP/job-$JOB3.out"
  log "job $JOB3 submitted: workers with a key not on the allow-list"
  refused_start=$(date +%s.%N)
  wait_job_end "$JOB3" "$JOB_END_S"
  log "job $JOB3 ended $(elapsed "$refused_start") s after submission: $FINAL_STATE"
  [ "$FINAL_STATE" = FAILED ] || fail "job $JOB3 (refused workers) ended $FINAL_STATE, not FAILED"
  grep -q 'every worker exited (worker step status 3)' "$OUT3" || fail "job $JOB3 did not say that every worker exited with status 3"
  grep -q 'master ended with status 130' "$OUT3" || fail "job $JOB3 did not stop its master cleanly (130)"
  grep -q 'the master refused' "$OUT3" || fail "job $JOB3's message does not name the refusal"
  if grep -q 'did not stop within' "$OUT3"; then fail "job $JOB3's master had to be killed"; fi
fi

# ---------------------------------------------------------------------------------------------
# A master outside the cluster, workers-only job inside it: the master in the controller's namespace
# (10.78.0.254, reached from the nodes' namespaces only), the job connects to it.
ODB="$TMP/outside.db"
outside_keys=()
worker_keys=()
if [ "$KEYED" = 1 ]; then
  outside_keys=(--curve-key "$TMP/keys/master.key" --allow "$TMP/keys/workers")
  worker_keys=(--curve-key "$TMP/keys/worker.key" --server-public "$TMP/keys/master.pub")
else
  outside_keys=(--insecure)
fi
nsenter --net="/run/netns/$NS_BR" "$CHAINLAB" master --db "$ODB" --create --config "$TMP/small.toml" \
  --bind "tcp://$CTLD_IP:*" --endpoint-file "$TMP/outside.endpoint" "${outside_keys[@]}" -q \
  --log-file "$TMP/outside-master.log" >"$TMP/outside-master.out" 2>&1 &
OUTSIDE_MASTER_PID=$!
deadline=$(($(date +%s) + 30))
until [ -s "$TMP/outside.endpoint" ]; do
  alive "$OUTSIDE_MASTER_PID" || fail "the outside master ended: $(tail -n 5 "$TMP/outside-master.out")"
  [ "$(date +%s)" -lt "$deadline" ] || fail "the outside master did not bind within 30 s"
  sleep 0.1
done
OUTSIDE_ENDPOINT=$(cat "$TMP/outside.endpoint")
log "master outside the cluster (pid $OUTSIDE_MASTER_PID) bound $OUTSIDE_ENDPOINT"
JOB4=$(in_ctl sbatch --parsable -J "$JOB_NAME-workers" -D "$TMP" -o "$TMP/job-%j.out" --ntasks=4 --mem-per-cpu=100M \
  --time=30 "$WORKERS_SCRIPT" --connect "$OUTSIDE_ENDPOINT" --chainlab "$CHAINLAB" "${worker_keys[@]}") ||
  fail "sbatch (workers-only job) failed"
OUT4="$TMP/job-$JOB4.out"
workers_start=$(date +%s.%N)
log "job $JOB4 submitted (sbatch $(basename "$WORKERS_SCRIPT") --connect $OUTSIDE_ENDPOINT)"
wait_job_end "$JOB4" "$SECOND_JOB_S"
log "job $JOB4 ended $(elapsed "$workers_start") s after submission: $FINAL_STATE"
[ "$FINAL_STATE" = COMPLETED ] || fail "the workers-only job $JOB4 ended $FINAL_STATE, not COMPLETED"
grep -q 'campaign complete: every worker exited' "$OUT4" || fail "job $JOB4 did not say the campaign completed"
for _ in $(seq 1 100); do alive "$OUTSIDE_MASTER_PID" || break; sleep 0.1; done
if alive "$OUTSIDE_MASTER_PID"; then fail "the outside master still runs after its workers' job ended"; fi
outside_rc=0
wait "$OUTSIDE_MASTER_PID" || outside_rc=$?
OUTSIDE_MASTER_PID=""
[ "$outside_rc" = 0 ] || fail "the outside master exited $outside_rc, not 0: $(tail -n 5 "$TMP/outside-master.out")"
grep -q 'campaign complete' "$TMP/outside-master.log" || fail "the master's --log-file lacks 'campaign complete'"
OHASH=$("$CHAINLAB" status --db "$ODB" --lineage-hash)
log "lineage hash: master outside + workers-only job $OHASH, reference $REF_HASH"
[ "$OHASH" = "$REF_HASH" ] || fail "the workers-only job's lineage hash differs from the local reference"
ohosts=$(sql "$ODB" "select distinct substr(worker_id, 1, instr(worker_id, ':') - 1) from workers where evaluations > 0 order by 1" | tr '\n' ' ')
[ "$ohosts" = "n1 n2 " ] || fail "the outside master's evaluations are not from workers on both nodes: $ohosts"

# ---------------------------------------------------------------------------------------------
# Workers-only job with no master to answer (the outside master has ended): every worker gives up
# after --give-up-after (exit 5), and the job must end FAILED saying so, not wait for its time limit.
JOB5=$(in_ctl sbatch --parsable -J "$JOB_NAME-giveup" -D "$TMP" -o "$TMP/job-%j.out" --ntasks=2 --mem-per-cpu=100M \
  --time=30 "$WORKERS_SCRIPT" --connect "$OUTSIDE_ENDPOINT" --chainlab "$CHAINLAB" --give-up-after 5s \
  "${worker_keys[@]}") || fail "sbatch (workers-only job, no master) failed"
OUT5="$TMP/job-$JOB5.out"
giveup_start=$(date +%s.%N)
wait_job_end "$JOB5" "$JOB_END_S"
log "job $JOB5 (no master, --give-up-after 5s) ended $(elapsed "$giveup_start") s after submission: $FINAL_STATE"
[ "$FINAL_STATE" = FAILED ] || fail "the workers-only job with no master ended $FINAL_STATE, not FAILED"
grep -q 'the workers gave up (worker step status 5): no master answered at' "$OUT5" ||
  fail "job $JOB5 did not say that the workers gave up: $(tail -n 5 "$OUT5")"
if grep -q 'campaign complete' "$OUT5"; then fail "job $JOB5 claims the campaign complete"; fi

# A job on a database that was never created: refused at once (exit 2, FAILED), naming the creating
# step, and nothing written beside the path (not even the lock file).
JOB6=$(submit "$TMP/never-created.db") || fail "sbatch (missing database) failed"
wait_job_end "$JOB6" "$JOB_END_S"
[ "$FINAL_STATE" = FAILED ] || fail "the job on a missing database ended $FINAL_STATE, not FAILED"
grep -q "no database at $TMP/never-created.db: the job never creates a campaign" "$TMP/job-$JOB6.out" ||
  fail "job $JOB6 did not name the missing database: $(tail -n 3 "$TMP/job-$JOB6.out")"
grep -q "chainlab create --db $TMP/never-created.db" "$TMP/job-$JOB6.out" || fail "job $JOB6 did not name the creating step"
ls "$TMP"/never-created.db* >/dev/null 2>&1 && fail "the job on a missing database left files: $(ls "$TMP"/never-created.db*)"
log "job $JOB6 on a missing database: FAILED at once, nothing written"

teardown
[ ${#LEFT[@]} -eq 0 ] || fail "cleanup left behind: ${LEFT[*]}"
log "cleanup: no process, namespace or file left (run took $(elapsed "$HARNESS_T0") s)"
echo "slurm campaign: PASS (hash $HASH)"
