#!/usr/bin/env bash
# The container image (deploy/container/) built by its one command and run for real with podman.
#
#   container_test.sh /path/to/build/cli/chainlab
#
# 1. makes the bundle from this build and the image from it (deploy/container/build-image.sh, with
#    --save: the OCI archive Apptainer takes), in a podman store of the test's own (vfs, under its
#    temp dir: the machine's images are left alone), with deploy/container/containers.conf;
# 2. removes the image and loads it back from the OCI archive, so that what runs is the archive;
# 3. `--version` in the image: it names the bundle and glibc's libm choice pinned, and the numerics
#    fingerprint is the build's;
# 4. makes the CurveZMQ keys with `chainlab keygen` in the image, as deploy/container/README.md says;
# 5. runs the small campaign in three containers, a master and two workers (one evaluator each, with
#    the keys), on one network namespace the test made (loopback only): every container exits 0,
#    the workers by --exit-when-complete, and the lineage hash (`status --lineage-hash` in the image)
#    is the build's own local run's;
# 6. removes its containers, image, store and namespace on any exit (CL_CONTAINER_KEEP=1 keeps the
#    temp dir).
# Needs root (podman as the machines run it). Skips (exit 77) only where no container can run here:
# no namespaces can be made, or no cgroup filesystem is mounted.
set -euo pipefail
TEST_NAME=container
source "$(dirname "$0")/../lib/harness.sh"
export PATH=$PATH:/usr/sbin:/sbin

[ $# -ge 1 ] || { echo "usage: $0 /path/to/chainlab" >&2; exit 2; }
CHAINLAB=$(readlink -f "$1")
[ -x "$CHAINLAB" ] || { echo "$0: $1 is not an executable" >&2; exit 2; }
SOURCE=$(readlink -f "$(dirname "$0")/../../..")
BUILD_DIR=$(dirname "$(dirname "$CHAINLAB")")  # BUILD/cli/chainlab
require_root "podman as root, as deploy/container/README.md runs it"
require_tools podman ip tar sqlite3 bc timeout unshare
readonly REFERENCE_DEADLINE_S=180 CAMPAIGN_DEADLINE_S=300 LISTEN_DEADLINE_S=60 PORT=5555
readonly SKIP=77  # ctest's SKIP_RETURN_CODE (tests/integration/container/CMakeLists.txt)

# Where podman genuinely cannot run, say why and skip; anything else that fails is a failure.
if ! why=$(unshare --mount --pid --net --ipc --uts --fork true 2>&1); then
  echo "SKIP: this machine cannot make the namespaces a container needs (unshare: $why)"
  exit "$SKIP"
fi
if [ -z "$(ls -A /sys/fs/cgroup 2>/dev/null)" ]; then
  echo "SKIP: no cgroup filesystem is mounted at /sys/fs/cgroup: runc cannot make a container's cgroup"
  exit "$SKIP"
fi

TMP="" NETNS="" CONTAINERS=() IMAGE="" LEFT=()
PODMAN=()
cleanup() {
  local rc=$? c
  set +e
  trap - EXIT INT TERM
  for c in "${CONTAINERS[@]}"; do
    [ "$rc" -eq 0 ] || "${PODMAN[@]}" logs "$c" >"$TMP/$c.log" 2>&1
    "${PODMAN[@]}" rm -f -t 5 "$c" >/dev/null 2>&1
  done
  [ "$rc" -eq 0 ] || show_logs "$TMP" "$TMP"/*.log
  [ -z "$IMAGE" ] || "${PODMAN[@]}" rmi -f "$IMAGE" >/dev/null 2>&1
  [ -z "$NETNS" ] || ip netns delete "$NETNS" 2>/dev/null || LEFT+=("netns:$NETNS")
  remove_tmp "$TMP" "${CL_CONTAINER_KEEP:-0}"
  [ ${#LEFT[@]} -eq 0 ] || echo "cleanup: left behind: ${LEFT[*]}" >&2
  exit "$rc"
}
trap cleanup EXIT
trap 'log "interrupted: cleaning up"; exit 130' INT TERM
TMP=$(mktemp -d /tmp/cl-container-$$.XXXXXX)

# podman as deploy/container/README.md runs it on a machine like this one: its containers.conf
# (runc, cgroupfs, no default ulimits) and the vfs storage driver; here with a store, run root and
# state of the test's own, so that nothing of the machine's podman is read or changed.
export CONTAINERS_CONF=$SOURCE/deploy/container/containers.conf
PODMAN=(podman --root "$TMP/storage" --runroot "$TMP/runroot" --tmpdir "$TMP/libpod" --storage-driver vfs
  --events-backend file)
IMAGE=chainlab-test:$$

# ---------------------------------------------------------------------------------------------
# 1. The bundle and the image, by the one command.
log "making the bundle from $BUILD_DIR"
(cd "$SOURCE" && NO_BUILD=1 BUILD_DIR="$BUILD_DIR" deploy/bundle/make-bundle.sh "$TMP") >"$TMP/make-bundle.log" 2>&1 ||
  fail "make-bundle.sh failed: $(tail -n 5 "$TMP/make-bundle.log")"
TARBALL=$(ls "$TMP"/chainlab-*.tar.gz)
NAME=$(basename "$TARBALL" .tar.gz)
log "building the image $IMAGE from $NAME"
start=$(date +%s.%N)
built=$(ENGINE_OPTIONS="${PODMAN[*]:1}" "$SOURCE/deploy/container/build-image.sh" --bundle "$TARBALL" --tag "$IMAGE" \
  --save "$TMP/image.tar" 2>"$TMP/build-image.log") || fail "build-image.sh failed: $(tail -n 5 "$TMP/build-image.log")"
[ "$(tail -n 1 <<<"$built")" = "$IMAGE" ] || fail "build-image.sh printed '$built', not the image's name $IMAGE"
log "image built in $(elapsed "$start") s; OCI archive $(du -h "$TMP/image.tar" | cut -f1)"
tar -tf "$TMP/image.tar" | grep -qx 'index.json' || fail "the saved archive has no index.json: not an OCI archive"

# 2. What runs is the archive: the image removed and loaded back from it.
"${PODMAN[@]}" rmi "$IMAGE" >/dev/null || fail "cannot remove the image before loading it back"
"${PODMAN[@]}" load -i "$TMP/image.tar" >"$TMP/load.log" 2>&1 || fail "podman load of the OCI archive failed"
"${PODMAN[@]}" image exists "$IMAGE" || fail "the OCI archive did not load as $IMAGE: $(cat "$TMP/load.log")"

# Runs the image once (podman run --rm) with ARGS... after `--`, podman options before it.
in_image() {
  local opts=()
  while [ "$1" != -- ]; do opts+=("$1"); shift; done
  shift
  timeout -k 10 120 "${PODMAN[@]}" run --rm "${opts[@]}" "$IMAGE" "$@" 2>>"$TMP/in-image.log"
}

# ---------------------------------------------------------------------------------------------
# 3. --version: the bundle, the pin, the build's numerics.
version=$(in_image --network none -- --version) || fail "--version failed in the image: $(tail -n 3 "$TMP/in-image.log")"
echo "$version" | sed 's/^/    /'
grep -q "^bundle $NAME (Debian .* libraries, glibc [0-9.]*): its own loader and libraries" <<<"$version" ||
  fail "--version in the image does not name the bundle $NAME"
grep -q "libm choice pinned to the baseline code" <<<"$version" || fail "chainlab in the image is not pinned"
IMAGE_NUMERICS=$(sed -n 's/^numerics fingerprint \([0-9a-f]*\).*$/\1/p' <<<"$version")
BUILD_NUMERICS=$("$CHAINLAB" --version | sed -n 's/^numerics fingerprint \([0-9a-f]*\).*$/\1/p')
[ -n "$BUILD_NUMERICS" ] && [ "$IMAGE_NUMERICS" = "$BUILD_NUMERICS" ] ||
  fail "the image computes numerics fingerprint '$IMAGE_NUMERICS', the build '$BUILD_NUMERICS'"
[ "$(in_image --network none -- )" = "$version" ] || fail "the image's default command is not --version"

# 4. The keys, made in the image (deploy/container/README.md, "Keys").
mkdir -p "$TMP/keys/workers" "$TMP/work"
in_image --network none -v "$TMP/keys:/keys" -- keygen --out /keys/master >/dev/null || fail "keygen (master) failed in the image"
in_image --network none -v "$TMP/keys:/keys" -- keygen --out /keys/worker >/dev/null || fail "keygen (worker) failed in the image"
cp "$TMP/keys/worker.pub" "$TMP/keys/workers/"
[ "$(stat -c %a "$TMP/keys/master.key")" = 600 ] || fail "keygen in the image wrote master.key with mode $(stat -c %a "$TMP/keys/master.key")"
cp "$SOURCE/tests/integration/small.toml" "$TMP/work/small.toml"

# The build's own answer, outside any container.
reference_run "$TMP" "$SOURCE/tests/integration/small.toml"

# ---------------------------------------------------------------------------------------------
# 5. A master and two workers, each in its own container, on one network namespace made here:
#    loopback only, so no packet leaves it.
NETNS=chainlab-test-$$
ip netns add "$NETNS" || { NETNS=""; fail "ip netns add failed"; }
ip netns exec "$NETNS" ip link set lo up || fail "cannot bring up loopback in $NETNS"
NET=(--network "ns:/run/netns/$NETNS")
start_container() {
  local name=$1
  shift
  CONTAINERS+=("$name")
  "${PODMAN[@]}" run -d --name "$name" "${NET[@]}" "$@" >/dev/null 2>>"$TMP/in-image.log" ||
    fail "podman run of $name failed: $(tail -n 3 "$TMP/in-image.log")"
}
# The creating step, by the image, as deploy/container/README.md gives it (a master never creates one).
"${PODMAN[@]}" run --rm "${NET[@]}" -v "$TMP/work:/work" "$IMAGE" create --db /work/campaign.db --config /work/small.toml \
  >>"$TMP/in-image.log" 2>&1 || fail "chainlab create in the image failed: $(tail -n 3 "$TMP/in-image.log")"
MASTER=cl-$$-master
start_container "$MASTER" -v "$TMP/work:/work" -v "$TMP/keys:/keys:ro" "$IMAGE" \
  master --db /work/campaign.db --bind "tcp://*:$PORT" --endpoint-file /work/endpoint \
  --curve-key /keys/master.key --allow /keys/workers -q
deadline=$(($(date +%s) + LISTEN_DEADLINE_S))
until [ -s "$TMP/work/endpoint" ]; do
  [ "$("${PODMAN[@]}" inspect -f '{{.State.Running}}' "$MASTER")" = true ] || fail "the master's container ended before it listened"
  [ "$(date +%s)" -lt "$deadline" ] || fail "the master did not listen within ${LISTEN_DEADLINE_S}s"
  sleep 0.2
done
log "master listening ($(cat "$TMP/work/endpoint") in its container)"
campaign_start=$(date +%s.%N)
for w in 1 2; do
  start_container "cl-$$-worker-$w" -v "$TMP/keys:/keys:ro" "$IMAGE" \
    worker --connect "tcp://127.0.0.1:$PORT" -j 1 --exit-when-complete --curve-key /keys/worker.key --server-public /keys/master.pub
done

# Every container ends by itself: the master when the campaign is complete, the workers when it
# tells them so.
for c in "${CONTAINERS[@]}"; do
  status=$(timeout -k 5 "$CAMPAIGN_DEADLINE_S" "${PODMAN[@]}" wait "$c") || fail "$c did not end within ${CAMPAIGN_DEADLINE_S}s"
  [ "$status" = 0 ] || fail "$c exited $status"
done
log "campaign in containers: $(elapsed "$campaign_start") s, master and both workers exited 0"

HASH=$(in_image --network none -v "$TMP/work:/work" -- status --db /work/campaign.db --lineage-hash) ||
  fail "status --lineage-hash failed in the image"
log "lineage hash: containers $HASH, build $REF_HASH"
[ "$HASH" = "$REF_HASH" ] || fail "the campaign in containers has another lineage hash than the build's"
evaluated=$(sql "$TMP/work/campaign.db" "select count(*) from workers where evaluations > 0")
[ "$evaluated" -ge 2 ] || fail "only $evaluated worker(s) evaluated: not both containers"
echo "container: PASS ($NAME, numerics $IMAGE_NUMERICS, hash $HASH, $evaluated workers)"
