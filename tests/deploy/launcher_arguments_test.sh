#!/usr/bin/env bash
# The launchers' own checks, before they do anything (deploy/): each refuses what it does not know.
#   1. deploy/build.sh takes no arguments: --help prints its usage (exit 0); anything else, an empty
#      argument too, is refused with exit 2 naming it, before anything is installed or configured (its
#      BUILD_DIR, pointed at a fresh path, is not created). deploy/install-deps.sh and
#      deploy/container/build-image.sh refuse an unknown argument the same way.
#   2. deploy/slurm/chainlab.sbatch and chainlab-workers.sbatch need Slurm 20.11: with an srun that
#      says it is 20.02 they end with exit 2 naming the version; 20.11 and 22.05 (Debian's spelling,
#      "slurm-wlm 22.05.8") pass the check and the script goes on to its next one (a database folder
#      that does not exist, or a missing --connect). srun and scontrol here are stand-ins that print a
#      version (fault injection: no old Slurm is installed); the real ones run in tests/integration/slurm.
#   3. Without --chainlab, chainlab.sbatch runs the bundle's bin/chainlab when the job's Command
#      (scontrol show job) is the copy of the script in an unpacked bundle, else chainlab on the PATH.
#
#   launcher_arguments_test.sh
set -euo pipefail
TEST_NAME=launchers
source "$(dirname "$0")/../integration/lib/harness.sh"
SOURCE=$(readlink -f "$(dirname "$0")/../..")

TMP=""
trap 'rc=$?; [ -z "$TMP" ] || rm -rf -- "$TMP"; exit $rc' EXIT
TMP=$(mktemp -d /tmp/cl-launchers-$$.XXXXXX)

# expect_exit CODE PATTERN COMMAND...: COMMAND exits CODE and its stderr matches the ERE PATTERN.
expect_exit() {
  local want=$1 pattern=$2 rc=0
  shift 2
  "$@" >"$TMP/out" 2>"$TMP/err" </dev/null || rc=$?
  [ "$rc" -eq "$want" ] || fail "$* exited $rc, not $want: $(cat "$TMP/err")"
  grep -Eq -- "$pattern" "$TMP/err" || fail "$*: stderr lacks /$pattern/: $(cat "$TMP/err")"
}

# ---------------------------------------------------------------------------------------------
# 1. build.sh, install-deps.sh, build-image.sh.
export BUILD_DIR=$TMP/never-built PREFIX=$TMP/never-installed
"$SOURCE/deploy/build.sh" --help 2>"$TMP/err" || fail "build.sh --help exited non-zero"
grep -q 'BUILD_WHAT=main' "$TMP/err" || fail "build.sh --help does not describe BUILD_WHAT"
expect_exit 2 "unknown argument '--main'" "$SOURCE/deploy/build.sh" --main
expect_exit 2 "unknown argument ''" "$SOURCE/deploy/build.sh" ""
expect_exit 2 "unknown argument '--prefix'" "$SOURCE/deploy/build.sh" --prefix /opt
[ ! -e "$BUILD_DIR" ] && [ ! -e "$PREFIX" ] || fail "a refused build.sh configured or installed something"
expect_exit 2 'usage: deploy/install-deps.sh \[--main\]' "$SOURCE/deploy/install-deps.sh" --tests
expect_exit 2 "unknown argument '--push'" "$SOURCE/deploy/container/build-image.sh" --push
expect_exit 2 "--tag needs a value" "$SOURCE/deploy/container/build-image.sh" --tag
unset BUILD_DIR PREFIX
log "build.sh, install-deps.sh, build-image.sh: unknown arguments refused, nothing built"

# ---------------------------------------------------------------------------------------------
# 2. The Slurm version. Stand-ins for srun and scontrol on the PATH, answering as VERSION_TEXT says.
mkdir -p "$TMP/bin"
cat >"$TMP/bin/srun" <<'STUB'
#!/bin/sh
[ "$1" = --version ] && { echo "$VERSION_TEXT"; exit 0; }
echo "srun stand-in: only --version" >&2; exit 1
STUB
cat >"$TMP/bin/scontrol" <<'STUB'
#!/bin/sh
[ "$1 $2" = "show job" ] && { echo "JobId=$SLURM_JOB_ID JobName=t Command=$JOB_COMMAND WorkDir=/tmp"; exit 0; }
exit 1
STUB
chmod +x "$TMP/bin/srun" "$TMP/bin/scontrol"
SBATCH=$SOURCE/deploy/slurm/chainlab.sbatch WORKERS=$SOURCE/deploy/slurm/chainlab-workers.sbatch
in_job() { env PATH="$TMP/bin:/usr/bin:/bin" SLURM_JOB_ID=1 SLURM_NTASKS=2 JOB_COMMAND="${JOB_COMMAND:-}" VERSION_TEXT="$1" bash "${@:2}"; }
missing_db=$TMP/no-such-folder/c.db
expect_exit 2 'Slurm 20.02.7 is too old: this script needs 20.11 or later' in_job "slurm 20.02.7" "$SBATCH" --db "$missing_db" --chainlab /bin/true
expect_exit 2 'Slurm 19.05.5 is too old' in_job "slurm 19.05.5" "$WORKERS" --connect tcp://127.0.0.1:5555 --chainlab /bin/true
for v in "slurm 20.11.0" "slurm-wlm 22.05.8" "slurm 24.05.1"; do
  expect_exit 2 "the database's folder '$TMP/no-such-folder' does not exist" in_job "$v" "$SBATCH" --db "$missing_db" --chainlab /bin/true
done
expect_exit 2 "the database's folder" in_job "not a version" "$SBATCH" --db "$missing_db" --chainlab /bin/true
grep -q "cannot read srun's version" "$TMP/out" || fail "an unreadable srun version is not noted"
log "Slurm version: 19.05 and 20.02 refused, 20.11, 22.05 (slurm-wlm) and 24.05 pass, an unreadable one is noted"

# ---------------------------------------------------------------------------------------------
# 3. The chainlab of a job submitted from a bundle. A bundle's shape (BUNDLE, bin/chainlab, its
#    deploy/slurm/) with a stand-in program; without it, chainlab on the PATH (none here).
ROOT=$TMP/opt/chainlab-9.9.9-abcdef0-x86_64
mkdir -p "$ROOT/bin" "$ROOT/deploy/slurm"
echo "chainlab-9.9.9-abcdef0-x86_64 (test)" >"$ROOT/BUNDLE"
printf '#!/bin/sh\necho "chainlab 9.9.9"\n' >"$ROOT/bin/chainlab"
chmod +x "$ROOT/bin/chainlab"
cp "$SBATCH" "$ROOT/deploy/slurm/chainlab.sbatch"
JOB_COMMAND=$ROOT/deploy/slurm/chainlab.sbatch expect_exit 2 "the database's folder" in_job "slurm 22.05.8" "$SBATCH" --db "$missing_db"
JOB_COMMAND=$SBATCH expect_exit 2 "chainlab binary 'chainlab' not found" in_job "slurm 22.05.8" "$SBATCH" --db "$missing_db"
JOB_COMMAND="" expect_exit 2 "chainlab binary 'chainlab' not found" in_job "slurm 22.05.8" "$SBATCH" --db "$missing_db"
log "without --chainlab: the bundle's bin/chainlab from a bundle's script, chainlab on the PATH otherwise"
echo "launcher arguments: PASS"
