#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine: install what is missing, build, run every
# test (unit, integration and slow) under ctest. Exit status: ctest's.
# Usage: deploy/run-tests.sh [extra ctest arguments, e.g. -LE slow]
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/build.sh
BUILD_DIR=${BUILD_DIR:-build}
cd "$BUILD_DIR"
ctest --output-on-failure --timeout 600 -j "${JOBS:-$(nproc)}" "$@"
