#!/usr/bin/env bash
# Builds chainlab's container image from the relocatable bundle: one command, with podman or buildah
# (Debian's packages). Guide: deploy/container/README.md.
#
# usage:
#   deploy/container/build-image.sh [--bundle FILE.tar.gz] [--tag NAME] [--save FILE.tar] [--engine podman|buildah]
#
#   --bundle FILE   a bundle made by deploy/bundle/make-bundle.sh (default: make one from BUILD_DIR)
#   --tag NAME      the image's name (default: chainlab:VERSION-COMMIT, also tagged chainlab:latest)
#   --save FILE     also write the image as an OCI archive (`podman save --format oci-archive`): for
#                   Apptainer (`apptainer build chainlab.sif oci-archive://FILE`) or another machine
#   --engine E      podman or buildah (default: podman if it is on the PATH, else buildah)
#
# Environment: BUILD_DIR, JOBS and NO_BUILD as for make-bundle.sh; ENGINE_OPTIONS, options given to
# the engine before its subcommand (e.g. "--storage-driver vfs", or "--root DIR --runroot DIR" for a
# store of its own). Prints the image's name on its last line. Exit 0, or 2 with the reason.
# usage.
set -euo pipefail
cd "$(dirname "$0")/../.."
readonly IMAGE_NAME=chainlab  # the repository part of the default tag

die() { echo "build-image: error: $*" >&2; exit 2; }
# The lines between the `# usage:` and `# usage.` markers of the header.
usage() { sed -n '/^# usage:$/,/^# usage\.$/{/^# usage[:.]$/d;s/^# \{0,1\}//;p}' "$0" >&2; }

BUNDLE="" TAG="" SAVE="" ENGINE=""
while [ $# -gt 0 ]; do
  case "$1" in
    --bundle | --tag | --save | --engine)
      [ $# -ge 2 ] && [ -n "$2" ] || { usage; die "$1 needs a value"; }
      case "$1" in
        --bundle) BUNDLE=$2 ;;
        --tag) TAG=$2 ;;
        --save) SAVE=$2 ;;
        --engine) ENGINE=$2 ;;
      esac
      shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) usage; die "unknown argument '$1'" ;;
  esac
done
if [ -z "$ENGINE" ]; then
  if command -v podman >/dev/null 2>&1; then ENGINE=podman; else ENGINE=buildah; fi
fi
case "$ENGINE" in podman | buildah) ;; *) die "--engine must be podman or buildah, not '$ENGINE'" ;; esac
command -v "$ENGINE" >/dev/null 2>&1 || die "$ENGINE is not installed (Debian: apt-get install podman, or buildah)"
read -ra ENGINE_OPTS <<<"${ENGINE_OPTIONS:-}"
[ -z "$SAVE" ] || [ -d "$(dirname -- "$SAVE")" ] || die "--save: the folder of '$SAVE' does not exist"

STAGE=$(mktemp -d "${TMPDIR:-/tmp}/chainlab-image.XXXXXX")
trap 'rm -rf -- "$STAGE"' EXIT

# 1. The bundle: the one given, or a new one from this build.
if [ -z "$BUNDLE" ]; then
  deploy/bundle/make-bundle.sh "$STAGE" >"$STAGE/make-bundle.log" 2>&1 ||
    { cat "$STAGE/make-bundle.log" >&2; die "make-bundle.sh failed"; }
  BUNDLE=$(ls "$STAGE"/chainlab-*.tar.gz)
fi
[ -f "$BUNDLE" ] || die "--bundle '$BUNDLE' is not a file"

# 2. The build context (deploy/container/Containerfile says what it holds): the bundle unpacked as
#    /opt/chainlab, whatever its name (its BUNDLE file keeps the name: `chainlab --version`).
CONTEXT=$STAGE/context
mkdir -p "$CONTEXT/unpack" "$CONTEXT/rootfs/opt" "$CONTEXT/rootfs/tmp" "$CONTEXT/rootfs/work"
tar -xzf "$BUNDLE" -C "$CONTEXT/unpack" || die "cannot unpack '$BUNDLE'"
shopt -s nullglob
unpacked=("$CONTEXT"/unpack/chainlab-*)
shopt -u nullglob
[ ${#unpacked[@]} -eq 1 ] && [ -f "${unpacked[0]}/BUNDLE" ] && [ -x "${unpacked[0]}/bin/chainlab" ] ||
  die "'$BUNDLE' is not a chainlab bundle (one folder chainlab-* with BUNDLE and bin/chainlab)"
NAME=$(basename "${unpacked[0]}")  # chainlab-VERSION-COMMIT-ARCH
mv "${unpacked[0]}" "$CONTEXT/rootfs/opt/chainlab"
rmdir "$CONTEXT/unpack"
chmod 1777 "$CONTEXT/rootfs/tmp"
cp deploy/container/Containerfile "$CONTEXT/Containerfile"

if [ -z "$TAG" ]; then
  VERSION_COMMIT=${NAME#chainlab-}
  VERSION_COMMIT=${VERSION_COMMIT%-*}  # without the architecture
  TAGS=("$IMAGE_NAME:$VERSION_COMMIT" "$IMAGE_NAME:latest")
else
  TAGS=("$TAG")
fi

# 3. The image.
tag_args=()
for t in "${TAGS[@]}"; do tag_args+=(--tag "$t"); done
"$ENGINE" "${ENGINE_OPTS[@]}" build --build-arg "BUNDLE=$NAME" "${tag_args[@]}" -f "$CONTEXT/Containerfile" "$CONTEXT" >&2
echo "build-image: ${TAGS[*]} from $NAME" >&2

# 4. The OCI archive, if asked for.
if [ -n "$SAVE" ]; then
  rm -f -- "$SAVE"
  if [ "$ENGINE" = podman ]; then
    podman "${ENGINE_OPTS[@]}" save --format oci-archive -o "$SAVE" "${TAGS[0]}" >&2
  else
    buildah "${ENGINE_OPTS[@]}" push "${TAGS[0]}" "oci-archive:$SAVE:${TAGS[0]}" >&2
  fi
  echo "build-image: wrote $SAVE ($(du -h "$SAVE" | cut -f1), an OCI archive)" >&2
fi
echo "${TAGS[0]}"
