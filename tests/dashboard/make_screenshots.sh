#!/usr/bin/env bash
# Remakes docs/dashboard-*.png: runs the dashboard's browser test (test_dashboard_browser.py) on the
# demo campaign (about a minute on 2 cores), saving a screenshot of each view into docs/.
# Usage: tests/dashboard/make_screenshots.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/../../.."
BUILD=${1:-build}
CHAINLAB_BINARY=$BUILD/cli/chainlab CHAINLAB_BROWSER_CONFIG=demo CHAINLAB_SCREENSHOT_DIR=$PWD/docs \
  /usr/bin/python3 -m unittest discover -s tests/dashboard -p test_dashboard_browser.py -v
