#!/usr/bin/env bash
# Makes the relocatable bundle: one tarball that runs the same chainlab bits on any x86-64 Linux,
# whatever its distribution and libraries (deploy/bundle/README.md).
#
#   deploy/bundle/make-bundle.sh [OUT_DIR]        (environment: BUILD_DIR, default build; JOBS)
#
# Builds the `chainlab` executable and the static launcher in BUILD_DIR (configuring it if needed,
# tests off; NO_BUILD=1: they are built already, as under ctest), then lays out
#   chainlab-VERSION-COMMIT-x86_64/
#     BUNDLE                 its name, the Debian release and glibc it was made from (--version prints it)
#     bin/chainlab           the launcher (static): execs lib/ld-linux-x86-64.so.2 on lib/chainlab
#     lib/chainlab           the program
#     lib/*.so*              every shared library it loads (ldd), glibc's loader, libc and libm included
#     share/chainlab/        the analysis scripts, the dashboard's page, store/fig4.sql (as installed)
#     share/javascript/three three.js for the dashboard (Debian's libjs-three), if installed here
#     deploy/slurm, deploy/ssh, deploy/systemd   the cluster launchers and their guides, which run
#                            this bundle's bin/chainlab (deploy/bundle/README.md, "The launchers")
# and writes OUT_DIR/chainlab-VERSION-COMMIT-x86_64.tar.gz (default OUT_DIR: BUILD_DIR). Prints its path.
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
OUT_DIR=${1:-$BUILD_DIR}

readonly LAUNCHER_DIRS=(slurm ssh systemd)  # deploy/'s folders the bundle carries
die() { echo "make-bundle: error: $*" >&2; exit 2; }
command -v ldd >/dev/null || die "ldd is missing (Debian's libc-bin)"

if [ "${NO_BUILD:-0}" != 1 ]; then
  if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
    cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DCHAINLAB_BUILD_TESTS=OFF -DCHAINLAB_BUILD_BENCH=OFF
  fi
  cmake --build "$BUILD_DIR" -j "$JOBS" --target chainlab chainlab-launcher
fi
PROGRAM="$BUILD_DIR/cli/chainlab"
LAUNCHER="$BUILD_DIR/deploy/bundle/chainlab-launcher"
[ -x "$PROGRAM" ] || die "no chainlab executable in $BUILD_DIR"
[ -x "$LAUNCHER" ] || die "no launcher in $BUILD_DIR/deploy/bundle"

# (awk reads all the input: `head -n 1` would close the pipe early, and the writer's SIGPIPE fails
# the pipeline under pipefail, silently, when it had more to write.)
VERSION=$(CHAINLAB_NATIVE_LIBM=1 "$PROGRAM" --version | awk 'NR == 1 { print $2 }')
COMMIT=$(git rev-parse --short=7 HEAD 2>/dev/null || echo unknown)
git diff --quiet HEAD 2>/dev/null || COMMIT="$COMMIT-dirty"
NAME="chainlab-$VERSION-$COMMIT-$(uname -m)"
STAGE=$(mktemp -d "${TMPDIR:-/tmp}/chainlab-bundle.XXXXXX")
trap 'rm -rf -- "$STAGE"' EXIT
ROOT="$STAGE/$NAME"
mkdir -p "$ROOT/bin" "$ROOT/lib" "$ROOT/share"

cp "$LAUNCHER" "$ROOT/bin/chainlab"
cp "$PROGRAM" "$ROOT/lib/chainlab"
# Every library the program loads, as the loader resolves them here, and the loader itself.
LOADER=""
while read -r line; do
  case "$line" in
    *"=> not found"*) die "ldd: $line" ;;
    *"=> /"*) lib=$(sed -E 's/^.*=> ([^ ]+) .*$/\1/' <<<"$line"); cp -L "$lib" "$ROOT/lib/$(basename "$lib")" ;;
    /*ld-linux*) LOADER=$(awk '{ print $1 }' <<<"$line") ;;
  esac
done < <(ldd "$PROGRAM")
[ -n "$LOADER" ] || die "ldd names no loader for $PROGRAM"
cp -L "$LOADER" "$ROOT/lib/ld-linux-x86-64.so.2"

# The installed files (share/chainlab/...), from the build's own install rules.
cmake --install "$BUILD_DIR" --prefix "$STAGE/install" >/dev/null
cp -a "$STAGE/install/share/chainlab" "$ROOT/share/"
if [ -f /usr/share/javascript/three/three.min.js ]; then
  mkdir -p "$ROOT/share/javascript/three/examples/js/controls"
  cp -L /usr/share/javascript/three/three.min.js "$ROOT/share/javascript/three/"
  cp -L /usr/share/javascript/three/examples/js/controls/OrbitControls.js "$ROOT/share/javascript/three/examples/js/controls/"
fi

GLIBC=$(ldd --version | awk 'NR == 1 { print $NF }')
DEBIAN=$(cat /etc/debian_version 2>/dev/null || echo "not Debian")
echo "$NAME (Debian $DEBIAN libraries, glibc $GLIBC)" >"$ROOT/BUNDLE"
cp deploy/bundle/README.md "$ROOT/README.md"
# The launchers, as they are in the source (their modes kept: the scripts are executable).
mkdir -p "$ROOT/deploy"
for launcher in "${LAUNCHER_DIRS[@]}"; do cp -a "deploy/$launcher" "$ROOT/deploy/"; done

mkdir -p "$OUT_DIR"
TARBALL="$(cd "$OUT_DIR" && pwd)/$NAME.tar.gz"
tar -C "$STAGE" --owner=0 --group=0 -czf "$TARBALL" "$NAME"
echo "make-bundle: $TARBALL ($(du -h "$TARBALL" | cut -f1), $(ls "$ROOT/lib" | wc -l) files in lib/)"
