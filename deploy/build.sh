#!/usr/bin/env bash
# Installs what is missing (deploy/install-deps.sh), configures and builds chainlab in ./build, and
# installs the `chainlab` executable under PREFIX (default /usr/local, whose bin/ is on the PATH).
# BUILD_WHAT=main builds only the chainlab executable (no tests, no benchmarks: deploy/run-main.sh);
# the default, all, builds everything.
# Usage: deploy/build.sh            (environment: PREFIX, BUILD_DIR, JOBS, BUILD_WHAT)
# It takes no arguments: anything but -h/--help is refused (exit 2) before anything is installed.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
  echo "usage: [PREFIX=DIR] [BUILD_DIR=DIR] [JOBS=N] [BUILD_WHAT=main|all] deploy/build.sh" >&2
  echo "  BUILD_WHAT=main: the chainlab executable and the packages it needs only (deploy/install-deps.sh --main)" >&2
  echo "  BUILD_WHAT=all (the default): everything, the tests and benchmarks and their packages too" >&2
}
if [ $# -gt 0 ]; then
  case "$1" in
    -h | --help) usage; exit 0 ;;
    *) usage; echo "build: error: unknown argument '$1' (it takes none: the settings are environment variables)" >&2; exit 2 ;;
  esac
fi

PREFIX=${PREFIX:-/usr/local}
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}

case "${BUILD_WHAT:-all}" in
  main)
    deploy/install-deps.sh --main
    cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DCHAINLAB_BUILD_TESTS=OFF -DCHAINLAB_BUILD_BENCH=OFF
    cmake --build "$BUILD_DIR" -j "$JOBS" --target chainlab
    ;;
  all)
    deploy/install-deps.sh
    cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DCHAINLAB_BUILD_TESTS=ON -DCHAINLAB_BUILD_BENCH=ON
    cmake --build "$BUILD_DIR" -j "$JOBS"
    ;;
  *) echo "build: BUILD_WHAT must be main or all" >&2; exit 2 ;;
esac
cmake --install "$BUILD_DIR" --prefix "$PREFIX"
echo "build: chainlab installed as $PREFIX/bin/chainlab"
