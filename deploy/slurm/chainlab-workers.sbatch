#!/usr/bin/env bash
# chainlab workers on a Slurm allocation for a master that runs elsewhere (a lab machine, another
# job): one worker on every task (one evaluator per allocated CPU), no master and no database here.
# The job ends COMPLETED when the master says the campaign is complete (the workers run with
# --exit-when-complete); FAILED, with the reason as its last line, when the workers were refused,
# could not start, or gave up because no master answered for --give-up-after (default below); or at
# scancel or its time limit. Submit it again to add more.
# Guide: deploy/slurm/README.md ("Workers for a master elsewhere").
#
# usage:
#   sbatch [SBATCH OPTIONS] deploy/slurm/chainlab-workers.sbatch --connect tcp://HOST:PORT
#          [--chainlab BIN] [--requeue-at-timeout] [--give-up-after DURATION|none]
#          [--curve-key WORKER.key --server-public MASTER.pub]
# usage.
#
# Needs Slurm 20.11 or later (`srun --exact`); the script checks srun's version. --chainlab defaults
# to the bundle's bin/chainlab when this script is the one in an unpacked bundle, else to chainlab on
# the PATH.
#
# Without the two key options the workers talk plaintext to the master (this script says so loudly
# in the job's output): only on a network you trust, and the master must have been started with
# --insecure. With them the master is authenticated by its public key, and admits the workers only
# if WORKER.pub is on its allow-list.
#
# The defaults below are a starting point; sbatch's command-line options override them.
#SBATCH --job-name=chainlab-workers
#SBATCH --ntasks=16
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=1G
#SBATCH --time=24:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=chainlab-%x-%j.out
# Five minutes before the time limit the batch shell gets SIGUSR1: the workers then finish the
# evaluation in hand and leave (the master leases it again otherwise, after a timeout) and, with
# --requeue-at-timeout, the job requeues itself.
#SBATCH --signal=B:USR1@300
set -uo pipefail

# --------------------------------------------------------------------------------------------
# Tunables, each with its reason.
readonly MIN_SLURM=20.11   # `srun --exact` (each worker gets only its task's CPUs) is 20.11's
readonly WORKER_STOP_S=30  # workers finish the evaluation in hand: one evaluation, ~seconds
readonly POLL_S=1          # how often the waiting loop looks at the workers' step
readonly LAST_TASKS_S=120  # after the first worker ends (the campaign complete), srun ends the others
                           # this much later: a worker that was reconnecting missed the master's word
readonly GIVE_UP_AFTER_DEFAULT=30m  # a master's restart takes seconds, its machine's reboot minutes; past
                                    # this, the allocation is given back instead of burnt waiting

log() { TZ=UTC0 printf '[chainlab-workers.sbatch %(%FT%TZ)T] %s\n' -1 "$*"; }
die() {
  log "error: $*" >&2
  exit 2
}
# The lines between the `# usage:` and `# usage.` markers of the header.
usage() { sed -n '/^# usage:$/,/^# usage\.$/{/^# usage[:.]$/d;s/^# \{0,1\}//;p}' "$0" >&2; }

# The next two functions are also in chainlab.sbatch: sbatch runs a copy of the script alone
# (in its spool folder), so a job script can source nothing from beside itself.

# Fails (exit 2) unless srun is Slurm MIN_SLURM or later; an unreadable version is only noted.
check_slurm_version() {
  local have major minor want_major want_minor
  have=$(srun --version 2>/dev/null | awk 'NR == 1 { print $2 }')  # "slurm 22.05.8"
  IFS=. read -r major minor _ <<<"$have"
  IFS=. read -r want_major want_minor <<<"$MIN_SLURM"
  case "$major.$minor" in
    [0-9]*.[0-9]*) ;;
    *) log "note: cannot read srun's version ('$have'); this script needs Slurm $MIN_SLURM or later"; return 0 ;;
  esac
  [ $((10#$major * 100 + 10#$minor)) -ge $((10#$want_major * 100 + 10#$want_minor)) ] ||
    die "Slurm $have is too old: this script needs $MIN_SLURM or later (srun --exact)"
}

# The chainlab this job runs unless --chainlab says: the bundle's bin/chainlab when the script
# submitted is the one in an unpacked bundle (ROOT/deploy/slurm/, beside ROOT/BUNDLE), found from
# the job's Command (scontrol show job: the path given to sbatch); else chainlab on the PATH.
default_chainlab() {
  local command root
  command=$(scontrol show job -o "$SLURM_JOB_ID" 2>/dev/null | grep -o 'Command=[^ ]*' | cut -d= -f2-)
  case "$command" in
    "") echo chainlab; return 0 ;;
    /*) ;;
    *) command=${SLURM_SUBMIT_DIR:-.}/$command ;;
  esac
  root=$(dirname -- "$(dirname -- "$(dirname -- "$command")")")
  if [ -f "$root/BUNDLE" ] && [ -x "$root/bin/chainlab" ]; then echo "$root/bin/chainlab"; else echo chainlab; fi
}

# --------------------------------------------------------------------------------------------
# Arguments.
CONNECT="" CHAINLAB="" REQUEUE_AT_TIMEOUT=0 CURVE_KEY="" SERVER_PUBLIC="" GIVE_UP_AFTER=$GIVE_UP_AFTER_DEFAULT
while [ $# -gt 0 ]; do
  case "$1" in
    --connect) CONNECT=${2:-}; shift 2 ;;
    --chainlab) CHAINLAB=${2:-}; shift 2 ;;
    --requeue-at-timeout) REQUEUE_AT_TIMEOUT=1; shift ;;
    --give-up-after) GIVE_UP_AFTER=${2:-}; shift 2 ;;
    --curve-key) CURVE_KEY=${2:-}; shift 2 ;;
    --server-public) SERVER_PUBLIC=${2:-}; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage; die "unknown argument '$1'" ;;
  esac
done
case "$CONNECT" in
  tcp://?*:[0-9]*) ;;
  *) usage; die "--connect tcp://HOST:PORT is required (the master's address as the cluster's nodes reach it)" ;;
esac
[ -n "${SLURM_JOB_ID:-}" ] || die "not inside a Slurm job: submit this script with sbatch"
command -v srun >/dev/null 2>&1 || die "srun is not on the PATH of the batch node"
check_slurm_version
[ -n "$CHAINLAB" ] || CHAINLAB=$(default_chainlab)
CHAINLAB_PATH=$(command -v "$CHAINLAB") || die "chainlab binary '$CHAINLAB' not found (give --chainlab /path/to/chainlab)"
NTASKS=${SLURM_NTASKS:-1}
CPUS_PER_TASK=${SLURM_CPUS_PER_TASK:-1}

WORKER_AUTH=()
if [ -n "$CURVE_KEY" ] && [ -n "$SERVER_PUBLIC" ]; then
  for f in "$CURVE_KEY" "$SERVER_PUBLIC"; do [ -r "$f" ] || die "key file '$f' is not readable"; done
  WORKER_AUTH=(--curve-key "$CURVE_KEY" --server-public "$SERVER_PUBLIC")
  log "authentication: CurveZMQ (worker key $CURVE_KEY, master $SERVER_PUBLIC)"
elif [ -z "$CURVE_KEY" ] && [ -z "$SERVER_PUBLIC" ]; then
  log "WARNING: no CurveZMQ keys given: the workers talk plaintext to $CONNECT; anyone on the path"
  log "WARNING: can read and alter their traffic, and the master must run --insecure."
else
  die "give both of --curve-key and --server-public, or neither"
fi

# --give-up-after none: wait for the master as long as the job lasts.
GIVE_UP=(--give-up-after "$GIVE_UP_AFTER")
[ "$GIVE_UP_AFTER" != none ] || GIVE_UP=()

# In a job given memory per node (--mem), a step without a memory request of its own takes all of it;
# the workers' step asks for it per CPU instead. With --mem-per-cpu (the default above) steps inherit it.
STEP_MEM=()
if [ -n "${SLURM_MEM_PER_NODE:-}" ] && [ -z "${SLURM_MEM_PER_CPU:-}" ]; then
  STEP_MEM=(--mem-per-cpu=$((SLURM_MEM_PER_NODE / ${SLURM_CPUS_ON_NODE:-1}))M)
fi

log "job $SLURM_JOB_ID (restart ${SLURM_RESTART_COUNT:-0}) on ${SLURM_JOB_NODELIST:-?}: $NTASKS worker(s) x $CPUS_PER_TASK evaluator(s), master $CONNECT, giving up after $GIVE_UP_AFTER without it"

# --------------------------------------------------------------------------------------------
# Signals. scancel, preemption and the time limit send SIGTERM to every process of the job; the
# workers finish the evaluation in hand. srun would answer a SIGTERM of its own by SIGKILLing its
# tasks, so this shell signals the tasks of the step (scancel --signal=TERM JOB.STEP) instead.
WORKER_STEP="" STOPPING=0 TIMEOUT_SIGNAL=0
alive() { [ -n "$1" ] && kill -0 "$1" 2>/dev/null; }
signal_step() {
  local step
  step=$(squeue -h -s -j "$SLURM_JOB_ID" -o '%i %j' 2>/dev/null | awk '$2 == "chainlab-workers" { print $1; exit }')
  if [ -n "$step" ] && scancel --signal=TERM "$step" 2>/dev/null; then return 0; fi
  alive "$WORKER_STEP" && kill -TERM "$WORKER_STEP" 2>/dev/null
}
on_stop() {
  STOPPING=1
  log "$1: stopping the workers (each finishes the evaluation in hand)"
  signal_step
}
trap 'on_stop SIGTERM' TERM
trap 'on_stop SIGINT' INT
trap 'TIMEOUT_SIGNAL=1; on_stop "SIGUSR1 (time limit near)"' USR1

env srun --ntasks="$NTASKS" --cpus-per-task="$CPUS_PER_TASK" --exact "${STEP_MEM[@]}" --kill-on-bad-exit=0 --wait="$LAST_TASKS_S" \
  --job-name=chainlab-workers "$CHAINLAB_PATH" worker --connect "$CONNECT" -j "$CPUS_PER_TASK" --exit-when-complete \
  "${GIVE_UP[@]}" "${WORKER_AUTH[@]}" &
WORKER_STEP=$!
log "worker step started (srun pid $WORKER_STEP)"

# Until the step ends: each turn sleeps POLL_S (a trapped signal cuts the wait short); once stopping,
# at most WORKER_STOP_S, then the step is cancelled.
stop_deadline=""
while alive "$WORKER_STEP"; do
  if [ "$STOPPING" = 1 ]; then
    [ -n "$stop_deadline" ] || stop_deadline=$(($(date +%s) + WORKER_STOP_S))
    if [ "$(date +%s)" -ge "$stop_deadline" ]; then
      log "the workers did not stop within ${WORKER_STOP_S}s: cancelling their step"
      kill -TERM "$WORKER_STEP" 2>/dev/null
      stop_deadline=$(($(date +%s) + WORKER_STOP_S))
    fi
  fi
  sleep "$POLL_S" &
  wait $! 2>/dev/null
done
wait "$WORKER_STEP" 2>/dev/null
rc=$?
if [ "$STOPPING" = 1 ]; then
  log "workers stopped (step status $rc); the master leases what they held again"
  if [ "$TIMEOUT_SIGNAL" = 1 ] && [ "$REQUEUE_AT_TIMEOUT" = 1 ]; then
    log "requeueing job $SLURM_JOB_ID (--requeue-at-timeout)"
    scontrol requeue "$SLURM_JOB_ID" || log "scontrol requeue failed: resubmit by hand"
  fi
  exit 0
fi
# The step's status is its tasks' highest exit status: chainlab worker's (docs/exit-codes.md).
case "$rc" in
  0) log "campaign complete: every worker exited (the master said so)"; exit 0 ;;
  2) log "error: the workers refused their command line (worker step status 2: a bad option or key file); see above"; exit 2 ;;
  3) log "error: the master refused the workers (worker step status 3): their public key is not on its" \
       "allow-list, another chainlab version, or another numerics fingerprint; see above"; exit 1 ;;
  4) log "error: the workers' evaluators could not start (worker step status 4: ODE not usable, or an endpoint" \
       "ZeroMQ cannot use: --connect $CONNECT); see above"; exit 1 ;;
  5) log "error: the workers gave up (worker step status 5): no master answered at $CONNECT for $GIVE_UP_AFTER" \
       "(--give-up-after); start the master, or check --connect, and submit again"; exit 1 ;;
  *) log "error: the workers' step ended with status $rc: see above (srun ends the workers still running" \
       "${LAST_TASKS_S}s after the first one ended; after 'the campaign is complete' that is harmless)"; exit 1 ;;
esac
