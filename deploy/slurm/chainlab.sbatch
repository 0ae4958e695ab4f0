#!/usr/bin/env bash
# A chainlab campaign on a Slurm allocation: the master in this batch shell on the first node, one
# worker on every other task (one evaluator per allocated CPU), the database where the user says.
# The job never creates a campaign: create it once, on the login node, before the first submission,
#   chainlab create --db /shared/PATH.db --config paper
# (a missing database fails the job with exit 2, nothing written). Resubmit the same command to
# resume: the master picks the campaign up from its database. Guide: deploy/slurm/README.md.
#
# usage:
#   sbatch [SBATCH OPTIONS] deploy/slurm/chainlab.sbatch --db /shared/PATH.db [--config demo|trials|variants|paper|FILE.toml]
#          [--port P] [--master-addr ADDR] [--chainlab BIN] [--requeue-at-timeout]
#          [--verify none|adopted|all] [--speculation auto|K] [--confirm-machines 1|2|auto] [--log-file MASTER.log]
#          [--metrics HOST:PORT] [--lease-seconds S] [--prefetch N] [--heartbeat-ms MS] [--worker-timeout-ms MS]
#          [--master-key MASTER.key --allow DIR_OR_FILE --worker-key WORKER.key --server-public MASTER.pub]
# usage.
#
# Needs Slurm 20.11 or later (the workers' step uses `srun --exact`); the script checks srun's version.
#
# Without the four key options the master runs with --insecure on the cluster network (this script
# says so loudly in the job's output); with them it authenticates every worker (CurveZMQ). The key
# options' former names, --curve-secret (the master's) and --curve-key (the workers'), are accepted.
#
# --config, if given, must describe the campaign in --db (the master checks it). --verify,
# --speculation, --confirm-machines, --log-file, --metrics, --lease-seconds, --prefetch,
# --heartbeat-ms and --worker-timeout-ms are the master's own options (`chainlab master --help`),
# passed to it as given (it checks them: a bad value ends it before it listens, with its error in
# the job's output). Without --confirm-machines a one-node job passes --confirm-machines 1.
#
# --chainlab defaults to the bundle's bin/chainlab when this script is the one in an unpacked bundle
# (deploy/bundle/README.md), else to chainlab on the PATH.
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
# Five minutes before the time limit the batch shell gets SIGUSR1: the script then stops the master
# (it commits with time to spare instead of racing KillWait at the limit) and, with
# --requeue-at-timeout, requeues the job. Without that option the job then ends; resubmit to go on.
#SBATCH --signal=B:USR1@300
set -uo pipefail

# --------------------------------------------------------------------------------------------
# Tunables, each with its reason.
readonly MIN_SLURM=20.11      # `srun --exact` (the workers' step leaves the master's CPUs alone) is 20.11's
readonly ENDPOINT_WAIT_S=300  # opening (or creating) a large database before binding: minutes at most
readonly WORKER_STOP_S=30     # workers finish the evaluation in hand: one evaluation, ~seconds
readonly MASTER_STOP_S=60     # the master commits and exits within a second or two; a large database
                              # may take longer. Then SIGKILL (Slurm's KillWait may come first)
readonly WORKERS_GONE_S=5     # a scancel may end the workers' step before this shell hears of it
readonly POLL_S=1             # how often the waiting loop looks at the master and the workers

log() { TZ=UTC0 printf '[chainlab.sbatch %(%FT%TZ)T] %s\n' -1 "$*"; }
die() {
  log "error: $*" >&2
  exit 2
}
# The lines between the `# usage:` and `# usage.` markers of the header.
usage() { sed -n '/^# usage:$/,/^# usage\.$/{/^# usage[:.]$/d;s/^# \{0,1\}//;p}' "$0" >&2; }

# The next two functions are also in chainlab-workers.sbatch: sbatch runs a copy of the script alone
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
DB="" CONFIG="" PORT=0 MASTER_ADDR="" CHAINLAB="" REQUEUE_AT_TIMEOUT=0
MASTER_KEY="" ALLOW="" WORKER_KEY="" SERVER_PUBLIC=""
MASTER_OPTIONS=()  # the master's own options, as given
CONFIRM_GIVEN=0
while [ $# -gt 0 ]; do
  case "$1" in
    --db) DB=${2:-}; shift 2 ;;
    --config) CONFIG=${2:-}; shift 2 ;;
    --port) PORT=${2:-}; shift 2 ;;
    --master-addr) MASTER_ADDR=${2:-}; shift 2 ;;
    --chainlab) CHAINLAB=${2:-}; shift 2 ;;
    --requeue-at-timeout) REQUEUE_AT_TIMEOUT=1; shift ;;
    --verify | --speculation | --confirm-machines | --log-file | --metrics | --lease-seconds | --prefetch | --heartbeat-ms | --worker-timeout-ms)
      [ $# -ge 2 ] && [ -n "$2" ] || { usage; die "$1 needs a value"; }
      [ "$1" != --confirm-machines ] || CONFIRM_GIVEN=1
      MASTER_OPTIONS+=("$1" "$2"); shift 2 ;;
    --master-key | --curve-secret) MASTER_KEY=${2:-}; shift 2 ;;
    --allow) ALLOW=${2:-}; shift 2 ;;
    --worker-key | --curve-key) WORKER_KEY=${2:-}; shift 2 ;;
    --server-public) SERVER_PUBLIC=${2:-}; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) usage; die "unknown argument '$1'" ;;
  esac
done
[ -n "$DB" ] || { usage; die "--db PATH is required (a path on storage that the first node of every job can reach)"; }
[ -n "${SLURM_JOB_ID:-}" ] || die "not inside a Slurm job: submit this script with sbatch"
command -v srun >/dev/null 2>&1 || die "srun is not on the PATH of the batch node"
check_slurm_version
[ -n "$CHAINLAB" ] || CHAINLAB=$(default_chainlab)
CHAINLAB_PATH=$(command -v "$CHAINLAB") || die "chainlab binary '$CHAINLAB' not found (give --chainlab /path/to/chainlab)"
DB_DIR=$(dirname -- "$DB")
[ -d "$DB_DIR" ] && [ -w "$DB_DIR" ] || die "the database's folder '$DB_DIR' does not exist or is not writable from $(hostname)"
# Before the lock file beside it: a missing database leaves nothing behind (the master would refuse it too).
[ -e "$DB" ] || die "no database at $DB: the job never creates a campaign; if this is the right path, create it once" \
  "with '$CHAINLAB create --db $DB --config demo|trials|variants|paper|FILE' and submit again"
NTASKS=${SLURM_NTASKS:-1}
[ "$NTASKS" -ge 2 ] || die "the allocation has $NTASKS task(s): one is the master, so ask for at least 2 (--ntasks)"
CPUS_PER_TASK=${SLURM_CPUS_PER_TASK:-1}
case "$PORT" in '' | *[!0-9]*) die "--port must be a number (0: any free port)" ;; esac

# --------------------------------------------------------------------------------------------
# Authentication: all four key options, or none of them (then --insecure, loudly).
keys_given=0
for v in "$MASTER_KEY" "$ALLOW" "$WORKER_KEY" "$SERVER_PUBLIC"; do [ -z "$v" ] || keys_given=$((keys_given + 1)); done
MASTER_AUTH=() WORKER_AUTH=()
if [ "$keys_given" -eq 4 ]; then
  for f in "$MASTER_KEY" "$WORKER_KEY" "$SERVER_PUBLIC"; do [ -r "$f" ] || die "key file '$f' is not readable"; done
  [ -e "$ALLOW" ] || die "--allow '$ALLOW' does not exist (a folder of *.pub or a file of keys)"
  MASTER_AUTH=(--curve-key "$MASTER_KEY" --allow "$ALLOW")
  WORKER_AUTH=(--curve-key "$WORKER_KEY" --server-public "$SERVER_PUBLIC")
  log "authentication: CurveZMQ (master key $MASTER_KEY, workers allowed by $ALLOW)"
elif [ "$keys_given" -eq 0 ]; then
  MASTER_AUTH=(--insecure)
  log "WARNING: ************************************************************************"
  log "WARNING: no CurveZMQ keys given: the master listens on the cluster network WITHOUT"
  log "WARNING: authentication (--insecure). Anyone who can reach its port can join as a worker"
  log "WARNING: and send results. Give --master-key/--allow/--worker-key/--server-public"
  log "WARNING: (made with 'chainlab keygen') on any network you do not fully trust."
  log "WARNING: ************************************************************************"
else
  die "give all four of --master-key, --allow, --worker-key, --server-public, or none of them"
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

# In a job given memory per node (--mem), a step without a memory request of its own takes all of
# it, leaving none to any other step (an `srun --jobid` to look at the node): the workers' step asks
# for it per CPU instead. With --mem-per-cpu (the default above) steps inherit it.
STEP_MEM=()
if [ -n "${SLURM_MEM_PER_NODE:-}" ] && [ -z "${SLURM_MEM_PER_CPU:-}" ]; then
  STEP_MEM=(--mem-per-cpu=$((SLURM_MEM_PER_NODE / ${SLURM_CPUS_ON_NODE:-1}))M)
fi

# The workers' task layout: the allocation's own (SLURM_TASKS_PER_NODE, e.g. "2(x3),1" over the
# nodes of SLURM_JOB_NODELIST) minus one task on the master's node. That task's CPUs stay with the
# master, which runs in this batch shell (whose cgroup spans the job's CPUs on this node) and uses
# them; no worker step is placed on them. Given to srun as an arbitrary distribution (SLURM_HOSTFILE,
# one line per task).
HOSTFILE=$RUN_DIR/worker-hosts
worker_layout() {
  local nodes=() counts=() items=() item n reps node i=0 master_left=1
  mapfile -t nodes < <(scontrol show hostnames "${SLURM_JOB_NODELIST:-$MASTER_NODE}" 2>/dev/null)
  [ ${#nodes[@]} -gt 0 ] || nodes=("$MASTER_NODE")
  IFS=, read -ra items <<<"${SLURM_TASKS_PER_NODE:-$NTASKS}"
  for item in "${items[@]}"; do
    n=${item%%(*}
    reps=1
    case "$item" in *'(x'*) reps=${item##*(x}; reps=${reps%)} ;; esac
    for ((; reps > 0; reps--)); do counts+=("$n"); done
  done
  [ ${#counts[@]} -eq ${#nodes[@]} ] || return 1
  : >"$HOSTFILE"
  for node in "${nodes[@]}"; do
    n=${counts[i]}
    i=$((i + 1))
    if [ "$master_left" = 1 ] && [ "$node" = "$MASTER_NODE" ]; then n=$((n - 1)); master_left=0; fi
    for ((; n > 0; n--)); do echo "$node" >>"$HOSTFILE"; done
  done
  [ "$master_left" = 0 ] && [ "$(wc -l <"$HOSTFILE")" -eq $((NTASKS - 1)) ]
}
WORKER_LAYOUT=() LAYOUT_ENV=()
if worker_layout; then
  WORKER_LAYOUT=(--distribution=arbitrary) LAYOUT_ENV=("SLURM_HOSTFILE=$HOSTFILE")
  log "worker tasks per node: $(sort "$HOSTFILE" | uniq -c | awk '{ printf "%s%s x%s", sep, $2, $1; sep = ", " }')"
else
  rm -f -- "$HOSTFILE"
  log "note: cannot read the task layout (SLURM_TASKS_PER_NODE=${SLURM_TASKS_PER_NODE:-}); Slurm places the workers"
fi

log "job $SLURM_JOB_ID (restart ${SLURM_RESTART_COUNT:-0}) on ${SLURM_JOB_NODELIST:-?}: $NTASKS tasks x $CPUS_PER_TASK CPU(s)"
log "database $DB, config ${CONFIG:-(stored in the database)}, master on $MASTER_NODE ($MASTER_ADDR)"
log "chainlab: $CHAINLAB_PATH ($("$CHAINLAB_PATH" --version 2>/dev/null | awk 'NR == 1 { v = $0 } /^bundle / { b = "; " $1 " " $2 } END { print v b }'))"
[ ${#MASTER_OPTIONS[@]} -eq 0 ] || log "master options: ${MASTER_OPTIONS[*]}"

# --------------------------------------------------------------------------------------------
# Signals. scancel, preemption and the time limit send SIGTERM to every process of the job (this
# shell, the master and the srun of the workers), and SIGKILL KillWait seconds later. The master
# runs in this shell, not under srun: srun answers SIGTERM by SIGKILLing its step's tasks
# (src/srun/signals.c), which could catch a master mid-commit. This shell sends the master SIGTERM
# too (harmless twice; what stops it on SIGUSR1) and waits for it, at most MASTER_STOP_S.
MASTER_PID="" WORKER_STEP="" STOPPING=0 STOP_DEADLINE=0 TIMEOUT_SIGNAL=0 WORKERS_GONE=0
alive() { [ -n "$1" ] && kill -0 "$1" 2>/dev/null; }
# Sends SIGTERM to the tasks of this job's step named $1 (srun --job-name) and to nothing else.
# `kill` on the srun would not do: srun answers SIGTERM by killing its tasks instead of letting
# them finish. Falls back to signalling srun $2.
signal_step() {
  local step
  step=$(squeue -h -s -j "$SLURM_JOB_ID" -o '%i %j' 2>/dev/null | awk -v name="$1" '$2 == name { print $1; exit }')
  if [ -n "$step" ] && scancel --signal=TERM "$step" 2>/dev/null; then return 0; fi
  alive "$2" && kill -TERM "$2" 2>/dev/null
}
# Asks the master to stop (it commits, exits 130); the waiting loop SIGKILLs it at STOP_DEADLINE.
on_stop() {
  if [ "$STOPPING" = 0 ]; then
    STOPPING=1
    STOP_DEADLINE=$(($(date +%s) + MASTER_STOP_S))
  fi
  log "$1: stopping the master (it commits) and the workers"
  if alive "$MASTER_PID"; then kill -TERM "$MASTER_PID" 2>/dev/null; fi
}
trap 'on_stop SIGTERM' TERM
trap 'on_stop SIGINT' INT
trap 'TIMEOUT_SIGNAL=1; on_stop "SIGUSR1 (time limit near)"' USR1

# Sleeps $1 seconds; a trapped signal ends the sleep at once (`wait` returns early, sleep is ended).
pause() {
  sleep "$1" &
  local sleeper=$!
  wait "$sleeper" 2>/dev/null
  kill "$sleeper" 2>/dev/null
  wait "$sleeper" 2>/dev/null
}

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

# Stops the master (SIGTERM, then SIGKILL by PID after MASTER_STOP_S); its status in WAITED_RC.
stop_master() {
  alive "$MASTER_PID" || { wait "$MASTER_PID" 2>/dev/null; WAITED_RC=$?; return 0; }
  kill -TERM "$MASTER_PID" 2>/dev/null
  wait_bounded "$MASTER_PID" "$MASTER_STOP_S"
  if alive "$MASTER_PID"; then
    log "the master (pid $MASTER_PID) did not stop within ${MASTER_STOP_S}s of SIGTERM: SIGKILL"
    kill -KILL "$MASTER_PID" 2>/dev/null
    wait_bounded "$MASTER_PID" 5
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
  if [ "$WORKERS_GONE" = 1 ] && [ "$rc" -ne 0 ]; then
    log "error: every worker exited (worker step status $WORKERS_RC) while the campaign was not done;" \
      "the master was stopped (status $rc; what it finished is committed). A status of 3: the master" \
      "refused the workers (their public key not in --allow, or another chainlab version): see above."
    exit 1
  fi
  if [ "$rc" -eq 0 ]; then
    log "campaign complete: '$CHAINLAB_PATH status --db $DB' for the summary"
  elif [ "$rc" -eq 130 ]; then
    log "campaign interrupted; everything is committed. Resubmit the same command to resume."
    if [ "$TIMEOUT_SIGNAL" = 1 ] && [ "$REQUEUE_AT_TIMEOUT" = 1 ]; then
      log "requeueing job $SLURM_JOB_ID (--requeue-at-timeout)"
      scontrol requeue "$SLURM_JOB_ID" || log "scontrol requeue failed: resubmit by hand"
    fi
  elif [ "$rc" -eq 2 ]; then
    log "the master refused to start (exit status 2: a bad option, config or key, or no database at $DB;" \
      "nothing was written; docs/exit-codes.md): see its error above. A new campaign is created once with" \
      "'$CHAINLAB_PATH create --db $DB --config CONFIG' before the first submission."
  elif [ "$rc" -eq 6 ]; then
    log "the master refused a damaged database (exit status 6; nothing was written to it): see its error above"
  else
    log "the master failed (exit status $rc): see its messages above"
  fi
  exit "$rc"
}

# --------------------------------------------------------------------------------------------
# The master, in this shell on the first node. It writes its bound endpoint to ENDPOINT_FILE.
CONFIG_ARG=()
[ -z "$CONFIG" ] || CONFIG_ARG=(--config "$CONFIG")
# On one node every worker is of the master's machine: it confirms itself (docs/verification.md).
# On more, `auto` (the config's default) makes two machines confirm once a worker of another node
# connects.
CONFIRM_ARG=()
[ "${SLURM_JOB_NUM_NODES:-1}" != 1 ] || [ "$CONFIRM_GIVEN" = 1 ] || CONFIRM_ARG=(--confirm-machines 1)
"$CHAINLAB_PATH" master --db "$DB" "${CONFIG_ARG[@]}" --bind "tcp://*:$BIND_PORT" --endpoint-file "$ENDPOINT_FILE" \
  "${MASTER_AUTH[@]}" "${CONFIRM_ARG[@]}" "${MASTER_OPTIONS[@]}" -q &
MASTER_PID=$!
log "master started (pid $MASTER_PID)"

waited=0
until [ -s "$ENDPOINT_FILE" ]; do
  if ! alive "$MASTER_PID"; then
    wait "$MASTER_PID"
    rc=$?
    [ "$STOPPING" = 1 ] || log "the master ended before listening"
    finish "$rc"
  fi
  [ "$waited" -lt $((ENDPOINT_WAIT_S * 10)) ] || { log "the master did not listen within ${ENDPOINT_WAIT_S}s"; stop_master; finish 1; }
  [ "$STOPPING" = 0 ] || { stop_master; finish "$WAITED_RC"; }
  sleep 0.1
  waited=$((waited + 1))
done
BOUND=$(cat "$ENDPOINT_FILE")
BOUND_PORT=${BOUND##*:}
ENDPOINT="tcp://$MASTER_ADDR:$BOUND_PORT"
log "master bound $BOUND; workers connect to $ENDPOINT"

# --------------------------------------------------------------------------------------------
# The workers: every other task, each a supervisor with one evaluator per CPU of its task. They
# do not inherit the database lock (fd 9): only this shell and the master hold it.
if [ "$STOPPING" = 0 ]; then
  env "${LAYOUT_ENV[@]}" srun --ntasks=$((NTASKS - 1)) --cpus-per-task="$CPUS_PER_TASK" --exact \
    "${WORKER_LAYOUT[@]}" "${STEP_MEM[@]}" --kill-on-bad-exit=0 --job-name=chainlab-workers \
    "$CHAINLAB_PATH" worker --connect "$ENDPOINT" -j "$CPUS_PER_TASK" "${WORKER_AUTH[@]}" 9>&- &
  WORKER_STEP=$!
  log "worker step started: $((NTASKS - 1)) worker(s) x $CPUS_PER_TASK evaluator(s) (srun pid $WORKER_STEP)"
fi

# --------------------------------------------------------------------------------------------
# Until the master ends: complete (0), stopped by a signal (130) or failed. Each turn sleeps
# POLL_S (a trapped signal cuts it short). Bounded in time: while running by the job's time limit
# (Slurm stops the job), once stopping by MASTER_STOP_S (then SIGKILL by PID), and once every
# worker has gone by WORKERS_GONE_S + MASTER_STOP_S.
WORKERS_RC="" master_rc=""
while alive "$MASTER_PID"; do
  if [ "$STOPPING" = 1 ] && [ "$(date +%s)" -ge "$STOP_DEADLINE" ]; then
    log "the master (pid $MASTER_PID) did not stop within ${MASTER_STOP_S}s of SIGTERM: SIGKILL"
    kill -KILL "$MASTER_PID" 2>/dev/null
    wait_bounded "$MASTER_PID" 5
    master_rc=$WAITED_RC
    break
  fi
  if [ "$STOPPING" = 0 ] && [ -n "$WORKER_STEP" ] && ! alive "$WORKER_STEP"; then
    wait "$WORKER_STEP" 2>/dev/null
    WORKERS_RC=$?
    # A scancel may end the workers' step a moment before this shell's own SIGTERM arrives.
    for ((i = 0; i < WORKERS_GONE_S && STOPPING == 0; i++)); do pause 1; done
    if [ "$STOPPING" = 0 ] && alive "$MASTER_PID"; then
      WORKERS_GONE=1
      log "every worker exited (worker step status $WORKERS_RC): stopping the master"
      on_stop "no workers left"
    fi
    continue
  fi
  pause "$POLL_S"
done
if [ -z "$master_rc" ]; then
  wait "$MASTER_PID" 2>/dev/null
  master_rc=$?
fi
log "master ended with status $master_rc"
finish "$master_rc"
