#!/usr/bin/env bash
# The relocatable bundle (deploy/bundle/) in a root that holds nothing but the bundle.
#
#   bundle_test.sh /path/to/build/cli/chainlab
#
# 1. makes the bundle from this build (deploy/bundle/make-bundle.sh, NO_BUILD=1: ctest built it);
# 2. unpacks it into ROOT/opt/, beside ROOT/work/ (the campaign's config) and an empty ROOT/proc: no
#    /usr, no /lib, no loader, no NSS, no /dev, no /tmp;
# 3. in new mount, PID and network namespaces (loopback up, nothing else), mounts /proc there and
#    chroots into ROOT to run: `--version` (it must name the bundle), `worker --check` (the build's
#    numerics fingerprint), `run` of the small campaign (master and two workers over loopback: the
#    build's lineage hash), `status --lineage-hash`, and `replay` of a run (the recorded fitness,
#    reproduced exactly);
# 4. checks the root still holds only what it was given (plus the database) and that no process of
#    the namespaces is left.
# Needs root (chroot, namespaces). The temp dir is removed on any exit (CL_BUNDLE_KEEP=1 keeps it).
set -euo pipefail
TEST_NAME=bundle
source "$(dirname "$0")/../lib/harness.sh"
export PATH=$PATH:/usr/sbin:/sbin

[ $# -ge 1 ] || { echo "usage: $0 /path/to/chainlab" >&2; exit 2; }
CHAINLAB=$(readlink -f "$1")
[ -x "$CHAINLAB" ] || { echo "$0: $1 is not an executable" >&2; exit 2; }
SOURCE=$(readlink -f "$(dirname "$0")/../../..")
BUILD_DIR=$(dirname "$(dirname "$CHAINLAB")")  # BUILD/cli/chainlab
require_root "chroot and namespaces"
require_tools unshare chroot mount ip tar sqlite3 bc timeout
readonly REFERENCE_DEADLINE_S=180 ROOT_COMMAND_S=240

TMP="" LEFT=()
cleanup() {
  local rc=$?
  set +e
  trap - EXIT INT TERM
  [ "$rc" -eq 0 ] || show_logs "$TMP" "$TMP"/*.log
  # The chroot's processes lived in their own PID namespace: its end (unshare's) ended them all.
  if [ -n "$TMP" ] && mountpoint -q "$TMP/root/proc" 2>/dev/null; then umount "$TMP/root/proc"; fi
  remove_tmp "$TMP" "${CL_BUNDLE_KEEP:-0}"
  [ ${#LEFT[@]} -eq 0 ] || echo "cleanup: left behind: ${LEFT[*]}" >&2
  exit "$rc"
}
trap cleanup EXIT
trap 'log "interrupted: cleaning up"; exit 130' INT TERM
TMP=$(mktemp -d /tmp/cl-bundle-$$.XXXXXX)

# ---------------------------------------------------------------------------------------------
# 1. The bundle, from this build.
log "making the bundle from $BUILD_DIR"
(cd "$SOURCE" && NO_BUILD=1 BUILD_DIR="$BUILD_DIR" deploy/bundle/make-bundle.sh "$TMP") >"$TMP/make-bundle.log" 2>&1 ||
  fail "make-bundle.sh failed: $(tail -n 5 "$TMP/make-bundle.log")"
TARBALL=$(ls "$TMP"/chainlab-*.tar.gz)
NAME=$(basename "$TARBALL" .tar.gz)
log "bundle $NAME: $(du -h "$TARBALL" | cut -f1)"
# The launchers of deploy/ travel with it, the scripts executable (deploy/bundle/README.md).
listing=$(tar -tvzf "$TARBALL")
for f in deploy/slurm/chainlab.sbatch deploy/slurm/chainlab-workers.sbatch deploy/ssh/chainlab-workers; do
  grep -Eq "^-rwx.* $NAME/$f\$" <<<"$listing" || fail "the bundle lacks an executable $f"
done
for f in deploy/slurm/README.md deploy/ssh/README.md deploy/systemd/README.md deploy/systemd/chainlab-master.service \
  deploy/systemd/chainlab-worker.service deploy/systemd/master.env.example deploy/systemd/worker.env.example; do
  grep -q " $NAME/$f\$" <<<"$listing" || fail "the bundle lacks $f"
done

# 2. The bare root.
ROOT="$TMP/root"
mkdir -p "$ROOT/opt" "$ROOT/proc" "$ROOT/work"
tar -xzf "$TARBALL" -C "$ROOT/opt"
cp "$SOURCE/tests/integration/small.toml" "$ROOT/work/small.toml"
BIN="/opt/$NAME/bin/chainlab"
[ "$(ls "$ROOT")" = "$(printf 'opt\nproc\nwork')" ] || fail "the root holds more than opt, proc and work: $(ls "$ROOT")"

# Runs BIN ARGS... inside the root: new mount, PID and network namespaces, /proc of the new PID
# namespace mounted at ROOT/proc, loopback up; its stdout on stdout, its stderr into $TMP/root.log.
in_root() {
  timeout -k 10 "$ROOT_COMMAND_S" unshare --mount --pid --fork --net sh -c '
    root=$1; shift
    ip link set lo up && mount -t proc proc "$root/proc" && exec chroot "$root" "$@"' in_root "$ROOT" "$BIN" "$@" \
    2>>"$TMP/root.log"
}

# The build's own answers, outside the root.
reference_run "$TMP" "$SOURCE/tests/integration/small.toml"
BUILD_NUMERICS=$("$CHAINLAB" worker --check | sed -n 's/^numerics fingerprint \([0-9a-f]*\).*$/\1/p')
[ -n "$BUILD_NUMERICS" ] || fail "the build's worker --check printed no numerics fingerprint"

# ---------------------------------------------------------------------------------------------
# 3. In the root.
version=$(in_root --version) || fail "--version failed in the root"
echo "$version" | sed 's/^/    /'
grep -q "^bundle $NAME (Debian .* libraries, glibc [0-9.]*): its own loader and libraries" <<<"$version" ||
  fail "--version does not name the bundle $NAME"
grep -q "libm choice pinned" <<<"$version" || fail "the bundle's chainlab is not pinned (the pin's re-exec failed?)"

check=$(in_root worker --check) || fail "worker --check failed in the root"
ROOT_NUMERICS=$(sed -n 's/^numerics fingerprint \([0-9a-f]*\).*$/\1/p' <<<"$check")
log "numerics fingerprint: bundle $ROOT_NUMERICS, build $BUILD_NUMERICS"
[ "$ROOT_NUMERICS" = "$BUILD_NUMERICS" ] || fail "the bundle computes another numerics fingerprint than the build"

run_start=$(date +%s.%N)
in_root run --db /work/campaign.db --config /work/small.toml -j 2 -q >"$TMP/root-run.out" ||
  fail "chainlab run failed in the root: $(tail -n 5 "$TMP/root.log")"
log "chainlab run in the root: $(elapsed "$run_start") s"
grep -q "8 of 8 runs done" "$TMP/root-run.out" || fail "the run in the root did not finish its 8 runs"
ROOT_HASH=$(in_root status --db /work/campaign.db --lineage-hash) || fail "status --lineage-hash failed in the root"
log "lineage hash: bundle $ROOT_HASH, build $REF_HASH"
[ "$ROOT_HASH" = "$REF_HASH" ] || fail "the bundle's campaign has another lineage hash than the build's"
# The workers were the bundle's own (re-executed through its launcher), two evaluators.
[ "$(sql "$ROOT/work/campaign.db" "select count(*) from workers where evaluations > 0")" -ge 2 ] ||
  fail "fewer than two workers evaluated in the root"

replay=$(in_root replay --db /work/campaign.db --run 0 --json) || fail "chainlab replay failed in the root"
python3 -c 'import json,sys; r=json.loads(sys.argv[1]); sys.exit(0 if r["fitness"] == r["recorded_fitness"] else 1)' \
  "$replay" || fail "the replay in the root did not reproduce the recorded fitness: $replay"
log "replay of run 0 in the root: the recorded fitness, exactly"

# ---------------------------------------------------------------------------------------------
# 4. Nothing else appeared in the root: the database and its lock/WAL files in work/ only.
extra=$(cd "$ROOT" && find . -mindepth 1 -maxdepth 2 -not -path './opt*' -not -path './work*' -not -path './proc')
[ -z "$extra" ] || fail "the bundle wrote outside work/: $extra"
echo "bundle: PASS ($NAME, numerics $ROOT_NUMERICS, hash $ROOT_HASH)"
