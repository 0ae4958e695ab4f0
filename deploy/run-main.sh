#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: install what is missing, build, install, run.
# Until the campaign runner exists (issue 3) the main job is one evaluation of the scripted lift.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/build.sh
PREFIX=${PREFIX:-/usr/local}
"$PREFIX/bin/chainlab" eval --scripted lift
