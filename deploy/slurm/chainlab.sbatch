#!/usr/bin/env bash
# A chainlab campaign on a Slurm allocation: the master on the first task, one worker on every other
# task (one evaluator per allocated CPU), the database where the user says. Resubmit the same command
# to resume: the master picks the campaign up from its database. Guide: deploy/slurm/README.md.
#
#   sbatch [SBATCH OPTIONS] deploy/slurm/chainlab.sbatch --db /shared/PATH.db --config paper|demo|FILE.toml
#          [--port P] [--master-addr ADDR] [--chainlab BIN] [--requeue-at-timeout]
#          [--curve-secret MASTER.key --allow DIR_OR_FILE --curve-key WORKER.key --server-public MASTER.pub]
#
# Without the four key options the master runs with --insecure on the cluster network (this script
# says so loudly in the job's output); with them it authenticates every worker (CurveZMQ).
#
# The defaults below are a starting point; sbatch's command-line options override them.
#SBATCH --job-name=chainlab
#SBATCH --ntasks=16
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=1G
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=chainlab-%x-%j.out
# Slurm runs at most one job of this name and user at a time: a second submission waits instead of
# opening the same database with a second master.
#SBATCH --dependency=singleton
# Five minutes before the time limit the batch shell gets SIGUSR1 (used by --requeue-at-timeout).
#SBATCH --signal=B:USR1@300
set -uo pipefail

# --------------------------------------------------------------------------------------------
# Tunables, each with its reason.
readonly ENDPOINT_WAIT_S=300  # opening (or creating) a large database before binding: minutes at most
readonly WORKER_STOP_S=30     # workers finish the evaluation in hand: one evaluation, ~seconds
readonly MASTER_STOP_S=60     # the master commits and exits within a second or two; KillWait is longer

log() { printf '[chainlab.sbatch %(%F %T)T] %s\n' -1 "$*"; }
die() {
  log "error: $*" >&2
  exit 2
}
usage() { sed -n '5,9p' "$0" | sed 's/^# \{0,1\}//' >&2; }

# --------------------------------------------------------------------------------------------
# Arguments.
DB="" CONFIG="" PORT=0 MASTER_ADDR="" CHAINLAB=chainlab REQUEUE_AT_TIMEOUT=0
CURVE_SECRET="" ALLOW="" CURVE_KEY="" SERVER_PUBLIC=""
while [ $# -gt 0 ]; do
  case "$1" in
    --db) DB=${2:-}; shift 2 ;;
    --config) CONFIG=${2:-}; shift 2 ;;
    --port) PORT=${2:-}; shift 2 ;;
    --master-addr) MASTER_ADDR=${2:-}; shift 2 ;;
    --chainlab) CHAINLAB=${2:-}; shift 2 ;;
    --requeue-at-timeout) REQUEUE_AT_TIMEOUT=1; shift ;;
    --curve-secret) CURVE_SECRET=${2:-}; shift 2 ;;
    --allow) ALLOW=${2:-}; shift 2 ;;
    --curve-key) CURVE_KEY=${2:-}; shift 2 ;;
    --server-public) SERVER_PUBLIC=${2:-}; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage; die "unknown argument '$1'" ;;
  esac
done
[ -n "$DB" ] || { usage; die "--db PATH is required (a path on storage that the first node of every job can reach)"; }
[ -n "${SLURM_JOB_ID:-}" ] || die "not inside a Slurm job: submit this script with sbatch"
command -v srun >/dev/null 2>&1 || die "srun is not on the PATH of the batch node"
CHAINLAB_PATH=$(command -v "$CHAINLAB") || die "chainlab binary '$CHAINLAB' not found (give --chainlab /path/to/chainlab)"
DB_DIR=$(dirname -- "$DB")
[ -d "$DB_DIR" ] && [ -w "$DB_DIR" ] || die "the database's folder '$DB_DIR' does not exist or is not writable from $(hostname)"
NTASKS=${SLURM_NTASKS:-1}
[ "$NTASKS" -ge 2 ] || die "the allocation has $NTASKS task(s): one is the master, so ask for at least 2 (--ntasks)"
CPUS_PER_TASK=${SLURM_CPUS_PER_TASK:-1}
case "$PORT" in '' | *[!0-9]*) die "--port must be a number (0: any free port)" ;; esac

# --------------------------------------------------------------------------------------------
# Authentication: all four key options, or none of them (then --insecure, loudly).
keys_given=0
for v in "$CURVE_SECRET" "$ALLOW" "$CURVE_KEY" "$SERVER_PUBLIC"; do [ -z "$v" ] || keys_given=$((keys_given + 1)); done
MASTER_AUTH=() WORKER_AUTH=()
if [ "$keys_given" -eq 4 ]; then
  for f in "$CURVE_SECRET" "$CURVE_KEY" "$SERVER_PUBLIC"; do [ -r "$f" ] || die "key file '$f' is not readable"; done
  [ -e "$ALLOW" ] || die "--allow '$ALLOW' does not exist (a folder of *.pub or a file of keys)"
  MASTER_AUTH=(--curve-secret "$CURVE_SECRET" --allow "$ALLOW")
  WORKER_AUTH=(--curve-key "$CURVE_KEY" --server-public "$SERVER_PUBLIC")
  log "authentication: CurveZMQ (master key $CURVE_SECRET, workers allowed by $ALLOW)"
elif [ "$keys_given" -eq 0 ]; then
  MASTER_AUTH=(--insecure)
  log "WARNING: ************************************************************************"
  log "WARNING: no CurveZMQ keys given: the master listens on the cluster network WITHOUT"
  log "WARNING: authentication (--insecure). Anyone who can reach its port can join as a worker"
  log "WARNING: and send results. Give --curve-secret/--allow/--curve-key/--server-public"
  log "WARNING: (made with 'chainlab keygen') on any network you do not fully trust."
  log "WARNING: ************************************************************************"
else
  die "give all four of --curve-secret, --allow, --curve-key, --server-public, or none of them"
fi

# --------------------------------------------------------------------------------------------
# One job per database at a time (in addition to --dependency=singleton, which only covers jobs of
# the same name and user): a lock file beside the database, held by this shell until it exits.
exec 9>>"$DB.lock" || die "cannot open the lock file $DB.lock"
flock -n 9 || die "another job holds $DB.lock: one master per database"

# The master runs on this node (the batch script runs on the allocation's first node). Workers reach
# it at the node's address as Slurm knows it (NodeAddr), unless --master-addr says otherwise.
MASTER_NODE=${SLURMD_NODENAME:-$(hostname -s)}
if [ -z "$MASTER_ADDR" ]; then
  MASTER_ADDR=$(scontrol show node -o "$MASTER_NODE" 2>/dev/null | grep -o 'NodeAddr=[^ ]*' | cut -d= -f2)
  [ -n "$MASTER_ADDR" ] || MASTER_ADDR=$MASTER_NODE
fi
RUN_DIR=$(mktemp -d "${TMPDIR:-/tmp}/chainlab-$SLURM_JOB_ID.XXXXXX") || die "cannot make a temp dir"
ENDPOINT_FILE=$RUN_DIR/endpoint
BIND_PORT=$PORT
[ "$PORT" != 0 ] || BIND_PORT='*'  # ZeroMQ's spelling of "any free port"

# A job given memory per node (--mem) would hand all of it to the first step, and the workers' step
# would wait forever: split it per CPU instead. With --mem-per-cpu (the default above) steps inherit it.
STEP_MEM=()
if [ -n "${SLURM_MEM_PER_NODE:-}" ] && [ -z "${SLURM_MEM_PER_CPU:-}" ]; then
  STEP_MEM=(--mem-per-cpu=$((SLURM_MEM_PER_NODE / ${SLURM_CPUS_ON_NODE:-1}))M)
fi

log "job $SLURM_JOB_ID (restart ${SLURM_RESTART_COUNT:-0}) on ${SLURM_JOB_NODELIST:-?}: $NTASKS tasks x $CPUS_PER_TASK CPU(s)"
log "database $DB, config ${CONFIG:-(stored in the database)}, master on $MASTER_NODE ($MASTER_ADDR)"

# --------------------------------------------------------------------------------------------
# Signals. scancel, preemption and the time limit send SIGTERM to every process of the job (the
# master included, which commits and exits 130) and SIGKILL KillWait seconds later. This shell
# sends SIGTERM to the master's step as well (harmless twice; what stops the master on SIGUSR1) and
# waits for the master before it exits.
MASTER_STEP="" WORKER_STEP="" STOPPING=0 TIMEOUT_SIGNAL=0
alive() { [ -n "$1" ] && kill -0 "$1" 2>/dev/null; }
# Sends SIGTERM to the tasks of this job's step named $1 (srun --job-name) and to nothing else.
# `kill` on the srun would not do: srun answers SIGTERM by cancelling the whole step, which kills
# its tasks after a moment instead of letting them finish. Falls back to signalling srun $2.
signal_step() {
  local step
  step=$(squeue -h -s -j "$SLURM_JOB_ID" -o '%i %j' 2>/dev/null | awk -v name="$1" '$2 == name { print $1; exit }')
  if [ -n "$step" ] && scancel --signal=TERM "$step" 2>/dev/null; then return 0; fi
  alive "$2" && kill -TERM "$2" 2>/dev/null
}
on_stop() {
  STOPPING=1
  log "$1: stopping the master (it commits) and the workers"
  if alive "$MASTER_STEP"; then signal_step chainlab-master "$MASTER_STEP"; fi
}
trap 'on_stop SIGTERM' TERM
trap 'on_stop SIGINT' INT
trap 'TIMEOUT_SIGNAL=1; on_stop "SIGUSR1 (time limit near)"' USR1

# Waits up to $2 seconds for background process $1; its exit status in WAITED_RC (or 255 if it runs on).
wait_bounded() {
  local pid=$1 limit=$2 i=0
  WAITED_RC=255
  while alive "$pid" && [ "$i" -lt $((limit * 10)) ]; do
    sleep 0.1
    i=$((i + 1))
  done
  if ! alive "$pid"; then
    wait "$pid" 2>/dev/null
    WAITED_RC=$?
  fi
}

stop_workers() {
  alive "$WORKER_STEP" || return 0
  log "stopping the workers (SIGTERM; each finishes the evaluation in hand)"
  signal_step chainlab-workers "$WORKER_STEP"
  wait_bounded "$WORKER_STEP" "$WORKER_STOP_S"
  if alive "$WORKER_STEP"; then
    log "the workers did not stop within ${WORKER_STOP_S}s: cancelling their step"
    kill -TERM "$WORKER_STEP" 2>/dev/null
    wait_bounded "$WORKER_STEP" "$WORKER_STOP_S"
  fi
}

finish() {
  local rc=$1
  stop_workers
  rm -rf -- "$RUN_DIR"
  if [ "$rc" -eq 0 ]; then
    log "campaign complete: '$CHAINLAB_PATH status --db $DB' for the summary"
  elif [ "$rc" -eq 130 ]; then
    log "campaign interrupted; everything is committed. Resubmit the same command to resume."
    if [ "$TIMEOUT_SIGNAL" = 1 ] && [ "$REQUEUE_AT_TIMEOUT" = 1 ]; then
      log "requeueing job $SLURM_JOB_ID (--requeue-at-timeout)"
      scontrol requeue "$SLURM_JOB_ID" || log "scontrol requeue failed: resubmit by hand"
    fi
  else
    log "the master failed (exit status $rc): see its messages above"
  fi
  exit "$rc"
}

# --------------------------------------------------------------------------------------------
# The master: one task, one CPU, on this node. It writes its bound endpoint to ENDPOINT_FILE.
CONFIG_ARG=()
[ -z "$CONFIG" ] || CONFIG_ARG=(--config "$CONFIG")
srun --nodes=1 --ntasks=1 --cpus-per-task=1 --exact "${STEP_MEM[@]}" --nodelist="$MASTER_NODE" \
  --kill-on-bad-exit=0 --job-name=chainlab-master \
  "$CHAINLAB_PATH" master --db "$DB" "${CONFIG_ARG[@]}" --bind "tcp://*:$BIND_PORT" --endpoint-file "$ENDPOINT_FILE" \
  "${MASTER_AUTH[@]}" -q &
MASTER_STEP=$!
log "master step started (srun pid $MASTER_STEP)"

waited=0
until [ -s "$ENDPOINT_FILE" ]; do
  if ! alive "$MASTER_STEP"; then
    wait "$MASTER_STEP"
    rc=$?
    [ "$STOPPING" = 1 ] || log "the master ended before listening"
    finish "$rc"
  fi
  [ "$waited" -lt $((ENDPOINT_WAIT_S * 10)) ] || { log "the master did not listen within ${ENDPOINT_WAIT_S}s"; on_stop timeout; wait_bounded "$MASTER_STEP" "$MASTER_STOP_S"; finish 1; }
  [ "$STOPPING" = 0 ] || { wait_bounded "$MASTER_STEP" "$MASTER_STOP_S"; finish "$WAITED_RC"; }
  sleep 0.1
  waited=$((waited + 1))
done
BOUND=$(cat "$ENDPOINT_FILE")
BOUND_PORT=${BOUND##*:}
ENDPOINT="tcp://$MASTER_ADDR:$BOUND_PORT"
log "master bound $BOUND; workers connect to $ENDPOINT"

# --------------------------------------------------------------------------------------------
# The workers: every other task, each a supervisor with one evaluator per CPU of its task.
if [ "$STOPPING" = 0 ]; then
  srun --ntasks=$((NTASKS - 1)) --cpus-per-task="$CPUS_PER_TASK" --exact "${STEP_MEM[@]}" \
    --kill-on-bad-exit=0 --job-name=chainlab-workers \
    "$CHAINLAB_PATH" worker --connect "$ENDPOINT" -j "$CPUS_PER_TASK" "${WORKER_AUTH[@]}" &
  WORKER_STEP=$!
  log "worker step started: $((NTASKS - 1)) worker(s) x $CPUS_PER_TASK evaluator(s) (srun pid $WORKER_STEP)"
fi

# --------------------------------------------------------------------------------------------
# Until the master ends: complete (0), stopped by a signal (130) or failed. `wait` returns early
# when a trapped signal arrives; the loop then goes on waiting for the master to commit.
rc=0
while :; do
  wait "$MASTER_STEP"
  rc=$?
  alive "$MASTER_STEP" || break
done
# A `wait` cut short by a trapped signal returns 128+signal even if the master ended meanwhile;
# asking again returns the status bash recorded for it (127 if that `wait` already had it).
wait "$MASTER_STEP" 2>/dev/null
again=$?
[ "$again" -eq 127 ] || rc=$again
master_rc=$rc
log "master step ended with status $master_rc"
finish "$master_rc"
