#!/usr/bin/env bash
# Remakes docs/dashboard-*.png: runs the dashboard's browser test (test_dashboard_browser.py) on the
# demo campaign (about a minute on 2 cores), saving a screenshot of each view into docs/, then the
# variants test (test_dashboard_variants.py, 1-2 minutes), of whose pictures docs/ keeps the
# Variants view of the grown campaign (dashboard-variants.png).
# Usage: tests/dashboard/make_screenshots.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:-build}
CHAINLAB_BINARY=$BUILD/cli/chainlab CHAINLAB_BROWSER_CONFIG=demo CHAINLAB_SCREENSHOT_DIR=$PWD/docs \
  /usr/bin/python3 -m unittest discover -s tests/dashboard -p test_dashboard_browser.py -v
shots=$(mktemp -d)
trap 'rm -rf "$shots"' EXIT
CHAINLAB_BINARY=$BUILD/cli/chainlab CHAINLAB_SCREENSHOT_DIR=$shots \
  /usr/bin/python3 -m unittest discover -s tests/dashboard -p test_dashboard_variants.py -v
cp "$shots/dashboard-variants-grown.png" docs/dashboard-variants.png  # four variants, three runs each
