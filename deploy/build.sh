#!/usr/bin/env bash
# Installs what is missing (deploy/install-deps.sh), configures and builds chainlab in ./build, and
# installs the `chainlab` executable under PREFIX (default /usr/local, whose bin/ is on the PATH).
# Usage: deploy/build.sh            (environment: PREFIX, BUILD_DIR, JOBS)
set -euo pipefail
cd "$(dirname "$0")/.."

PREFIX=${PREFIX:-/usr/local}
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}

deploy/install-deps.sh
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j "$JOBS"
cmake --install "$BUILD_DIR" --prefix "$PREFIX"
echo "build: chainlab installed as $PREFIX/bin/chainlab"
