#!/usr/bin/env bash
# The documented key steps and creating steps, run as they stand (docs/security.md, "Where each key
# lives"; the campaign is created once, by hand, docs/exit-codes.md): the blocks that follow the
# lines `<!-- key steps: tests/integration/keys/key_steps_test.sh runs this block as it stands -->`
# and `<!-- creating step: ... -->` in deploy/systemd/README.md and docs/cluster.md, with `chainlab`
# the build's.
#
#   key_steps_test.sh /path/to/chainlab
#
# 1. deploy/systemd/README.md's steps, as root, in a mount namespace of their own over a copy of /etc
#    (and an empty /var/log, which useradd writes to, an empty /var/lib, and a /usr/local/bin
#    holding only the build's chainlab): nothing of this machine's /etc changes. Then: the folders
#    are root:chainlab 750 each, the keys chainlab's (master.key and worker.key 0600); the public
#    keys are copied as the README says; the creating step makes /var/lib/chainlab/campaign.db,
#    chainlab's; the master runs as user chainlab on it as the unit does (no --config) with the
#    example env files' CHAINLAB_MASTER_AUTH, a worker with CHAINLAB_WORKER_AUTH (the paths the steps
#    made), neither warns about a key's mode, the master accepts the worker's key and records its
#    evaluations; user nobody cannot read master.key.
# 2. docs/cluster.md's shared-storage steps, with /shared/cl a temp folder: both folders mode 700,
#    both keys 0600, worker.pub in workers/; its creating step (with the bundle's chainlab there the
#    build's) makes runs/paper.db holding the campaign 'paper'.
# Needs root (useradd, chown, another user's processes); fails, never skips, without it.
set -euo pipefail
TEST_NAME=keys
source "$(dirname "$0")/../lib/harness.sh"
export PATH=$PATH:/usr/sbin:/sbin

[ $# -ge 1 ] || { echo "usage: $0 /path/to/chainlab" >&2; exit 2; }
CHAINLAB=$(readlink -f "$1")
[ -x "$CHAINLAB" ] || { echo "$0: $1 is not an executable" >&2; exit 2; }
SOURCE=$(readlink -f "$(dirname "$0")/../../..")
readonly KEY_MARKER='<!-- key steps: tests/integration/keys/key_steps_test.sh runs this block as it stands -->'
readonly CREATE_MARKER='<!-- creating step: tests/integration/keys/key_steps_test.sh runs this block as it stands -->'
readonly JOIN_DEADLINE_S=60

# The indented block after marker $2 in file $1, its four spaces of indent removed.
documented_steps() {
  awk -v marker="$2" '
    $0 == marker { found = 1; next }
    found && /^    / { in_block = 1; print substr($0, 5); next }
    found && in_block && !/^    / && $0 != "" { exit }
    found && !in_block && $0 != "" { exit }' "$1"
}

# ---------------------------------------------------------------------------------------------
# Inside the private mount namespace (this script again, with CL_KEYS_INSIDE set).
if [ "${CL_KEYS_INSIDE:-}" = 1 ]; then
  TMP=$CL_KEYS_TMP
  MASTER_PID="" WORKER_PID=""
  trap 'rc=$?; set +e; stop_pid "$WORKER_PID" 10; stop_pid "$MASTER_PID" 10; exit $rc' EXIT
  cp -a /etc "$TMP/etc"
  mount --bind "$TMP/etc" /etc
  mkdir -p "$TMP/varlog"
  mount --bind "$TMP/varlog" /var/log
  # The creating step's /var/lib/chainlab and /usr/local/bin/chainlab, here only.
  mkdir -p "$TMP/varlib"
  mount --bind "$TMP/varlib" /var/lib
  mount --bind "$TMP/bin" /usr/local/bin
  getent passwd chainlab >/dev/null && fail "a user chainlab exists already in the copy of /etc: the steps would not be tested"

  documented_steps "$SOURCE/deploy/systemd/README.md" "$KEY_MARKER" >"$TMP/systemd-steps.sh"
  [ -s "$TMP/systemd-steps.sh" ] || fail "no key steps block in deploy/systemd/README.md"
  log "deploy/systemd/README.md's steps:"; sed 's/^/    /' "$TMP/systemd-steps.sh"
  PATH="$TMP/bin:$PATH" bash -euo pipefail "$TMP/systemd-steps.sh" >"$TMP/systemd-steps.log" 2>&1 ||
    fail "the documented steps failed: $(tail -n 5 "$TMP/systemd-steps.log")"

  for d in /etc/chainlab /etc/chainlab/keys /etc/chainlab/keys/workers; do
    [ "$(stat -c '%U:%G %a' "$d")" = "root:chainlab 750" ] || fail "$d is $(stat -c '%U:%G %a' "$d"), not root:chainlab 750"
  done
  for k in master worker; do
    [ "$(stat -c '%U %a' "/etc/chainlab/keys/$k.key")" = "chainlab 600" ] ||
      fail "$k.key is $(stat -c '%U %a' "/etc/chainlab/keys/$k.key"), not chainlab's 600"
    [ "$(stat -c '%U %a' "/etc/chainlab/keys/$k.pub")" = "chainlab 644" ] || fail "$k.pub is not chainlab's 644"
  done
  # The copy the README describes (here the master's and the worker's machine are one).
  install -m 644 /etc/chainlab/keys/worker.pub /etc/chainlab/keys/workers/lab1.pub
  if setpriv --reuid=nobody --regid=nogroup --clear-groups cat /etc/chainlab/keys/master.key >/dev/null 2>&1; then
    fail "user nobody can read master.key"
  fi

  # The creating step (after the keys: it needs user chainlab), as root.
  documented_steps "$SOURCE/deploy/systemd/README.md" "$CREATE_MARKER" >"$TMP/systemd-create.sh"
  [ -s "$TMP/systemd-create.sh" ] || fail "no creating step block in deploy/systemd/README.md"
  log "deploy/systemd/README.md's creating step:"; sed 's/^/    /' "$TMP/systemd-create.sh"
  bash -euo pipefail "$TMP/systemd-create.sh" >"$TMP/systemd-create.log" 2>&1 ||
    fail "the documented creating step failed: $(tail -n 5 "$TMP/systemd-create.log")"
  DB=/var/lib/chainlab/campaign.db
  [ "$(stat -c '%U:%G %a' /var/lib/chainlab)" = "chainlab:chainlab 750" ] ||
    fail "/var/lib/chainlab is $(stat -c '%U:%G %a' /var/lib/chainlab), not chainlab:chainlab 750"
  [ "$(stat -c %U "$DB")" = chainlab ] || fail "$DB is $(stat -c %U "$DB")'s, not chainlab's"
  [ "$(sql "$DB" "select name from campaign")" = paper ] || fail "$DB does not hold the campaign 'paper'"

  # The env files' key options, word-split as systemd splits $VAR.
  env_value() { sed -n "s/^$1=//p" "$SOURCE/deploy/systemd/$2"; }
  read -ra MASTER_AUTH <<<"$(env_value CHAINLAB_MASTER_AUTH master.env.example)"
  read -ra WORKER_AUTH <<<"$(env_value CHAINLAB_WORKER_AUTH worker.env.example)"
  [ "${MASTER_AUTH[0]:-}" = --curve-key ] && [ "${WORKER_AUTH[0]:-}" = --curve-key ] ||
    fail "the example env files do not give --curve-key: ${MASTER_AUTH[*]} / ${WORKER_AUTH[*]}"
  mkdir -p "$TMP/state" && chown chainlab:chainlab "$TMP/state" && chmod 755 "$TMP"
  as_chainlab() { setpriv --reuid=chainlab --regid=chainlab --init-groups "$@"; }
  # As chainlab-master.service starts it: the database the creating step made, no --config.
  as_chainlab "$CHAINLAB" master --db "$DB" \
    --bind 'tcp://127.0.0.1:*' --endpoint-file "$TMP/state/endpoint" -q "${MASTER_AUTH[@]}" >"$TMP/master.log" 2>&1 &
  MASTER_PID=$!
  deadline=$(($(date +%s) + JOIN_DEADLINE_S))
  until [ -s "$TMP/state/endpoint" ]; do
    alive "$MASTER_PID" || fail "the master (as chainlab) ended: $(tail -n 5 "$TMP/master.log")"
    [ "$(date +%s)" -lt "$deadline" ] || fail "the master did not listen within ${JOIN_DEADLINE_S}s"
    sleep 0.1
  done
  as_chainlab "$CHAINLAB" worker --connect "$(cat "$TMP/state/endpoint")" -j 1 "${WORKER_AUTH[@]}" >"$TMP/worker.log" 2>&1 &
  WORKER_PID=$!
  until [ "$(sql "$DB" "select count(*) from workers where evaluations > 0" 2>/dev/null || echo 0)" -ge 1 ]; do
    alive "$WORKER_PID" || fail "the worker (as chainlab) ended: $(tail -n 5 "$TMP/worker.log")"
    [ "$(date +%s)" -lt "$deadline" ] || fail "no evaluation from the worker within ${JOIN_DEADLINE_S}s"
    sleep 0.2
  done
  grep -q 'accepted CURVE key' "$TMP/master.log" || fail "the master did not log accepting the worker's key"
  if grep -h 'readable by' "$TMP/master.log" "$TMP/worker.log"; then fail "a key's mode was warned about"; fi
  stop_pid "$WORKER_PID" 30
  stop_pid "$MASTER_PID" 30
  log "systemd steps: folders root:chainlab 750, keys chainlab's 0600, master and worker as chainlab: joined, no warning"
  exit 0
fi

# ---------------------------------------------------------------------------------------------
require_root "useradd and chown in a private copy of /etc, processes as another user"
require_tools unshare mount setpriv useradd install sqlite3 bc getent
TMP="" LEFT=()
trap 'rc=$?; set +e; [ "$rc" -eq 0 ] || show_logs "$TMP" "$TMP"/*.log; remove_tmp "$TMP" "${CL_KEYS_KEEP:-0}"; exit $rc' EXIT
TMP=$(mktemp -d /tmp/cl-keys-$$.XXXXXX)
mkdir -p "$TMP/bin"
ln -s "$CHAINLAB" "$TMP/bin/chainlab"
passwd_before=$(md5sum /etc/passwd /etc/group)

# 1. The systemd steps, in their own mount namespace (it ends with the script: nothing to unmount).
CL_KEYS_INSIDE=1 CL_KEYS_TMP=$TMP unshare --mount --propagation private "$0" "$CHAINLAB" ||
  fail "the systemd key steps failed"
[ "$(md5sum /etc/passwd /etc/group)" = "$passwd_before" ] || fail "this machine's /etc/passwd or /etc/group changed"

# 2. The shared-storage steps of docs/cluster.md, with /shared/cl a temp folder.
documented_steps "$SOURCE/docs/cluster.md" "$KEY_MARKER" | sed "s|/shared/cl|$TMP/shared/cl|g" >"$TMP/cluster-steps.sh"
[ -s "$TMP/cluster-steps.sh" ] || fail "no key steps block in docs/cluster.md"
mkdir -p "$TMP/shared/cl"
(umask 022 && PATH="$TMP/bin:$PATH" bash -euo pipefail "$TMP/cluster-steps.sh") >"$TMP/cluster-steps.log" 2>&1 ||
  fail "docs/cluster.md's key steps failed: $(tail -n 5 "$TMP/cluster-steps.log")"
K=$TMP/shared/cl/keys
[ "$(stat -c %a "$K") $(stat -c %a "$K/workers")" = "700 700" ] ||
  fail "keys/ and keys/workers/ are $(stat -c %a "$K") and $(stat -c %a "$K/workers"), not 700 both"
[ "$(stat -c %a "$K/master.key") $(stat -c %a "$K/worker.key")" = "600 600" ] || fail "the secret keys are not 0600"
cmp -s "$K/worker.pub" "$K/workers/worker.pub" || fail "worker.pub is not in keys/workers/"
log "docs/cluster.md steps: keys/ and keys/workers/ 700, secret keys 600"

# Its creating step, with the unpacked bundle's chainlab (/shared/cl/chainlab/bin/chainlab) the build's.
documented_steps "$SOURCE/docs/cluster.md" "$CREATE_MARKER" | sed "s|/shared/cl|$TMP/shared/cl|g" >"$TMP/cluster-create.sh"
[ -s "$TMP/cluster-create.sh" ] || fail "no creating step block in docs/cluster.md"
mkdir -p "$TMP/shared/cl/chainlab/bin"
ln -s "$CHAINLAB" "$TMP/shared/cl/chainlab/bin/chainlab"
(PATH="$TMP/bin:$PATH" bash -euo pipefail "$TMP/cluster-create.sh") >"$TMP/cluster-create.log" 2>&1 ||
  fail "docs/cluster.md's creating step failed: $(tail -n 5 "$TMP/cluster-create.log")"
[ "$(sql "$TMP/shared/cl/runs/paper.db" "select name from campaign")" = paper ] ||
  fail "docs/cluster.md's creating step did not make runs/paper.db with the campaign 'paper'"
log "docs/cluster.md creating step: runs/paper.db holds the campaign 'paper'"
echo "key steps: PASS"
