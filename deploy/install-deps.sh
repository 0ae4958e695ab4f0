#!/usr/bin/env bash
# Installs every Debian package that chainlab's build, tests, benchmarks and analysis need (with
# --main: only what the main job needs, deploy/run-main.sh: building chainlab, running a campaign,
# its report and its dashboard).
# Idempotent: packages already present are left alone; apt is only called when one is missing.
# Run as root on Debian 12 (bookworm). Usage: deploy/install-deps.sh [--main]
set -euo pipefail

MAIN_PACKAGES=(
  # build
  build-essential cmake pkg-config git
  # simulation and maths
  libode-dev libeigen3-dev
  # messaging and storage
  libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler libsqlite3-dev sqlite3
  # well-kept helpers: argument parsing, JSON, logging, config files, HTTP (chainlab dashboard)
  libcli11-dev nlohmann-json3-dev libspdlog-dev libtomlplusplus-dev libcpp-httplib-dev
  # the dashboard's 3D replay: three.js, served by the dashboard itself
  libjs-three
  # analysis and figures
  python3 python3-numpy python3-scipy python3-matplotlib
)
TEST_PACKAGES=(
  # tests and benchmarks
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  # the benchmarks' and shell tests' arithmetic and timing, the network-namespace tests (ip,
  # iptables) and process inspection (ps)
  bc time iproute2 iptables procps
  # the dashboard's browser tests: headless Chromium over its DevTools protocol, screenshots read
  chromium python3-websocket python3-pil
  # the master's --metrics scraped and parsed as Prometheus reads it (tests/cli/test_metrics_scrape.py)
  python3-prometheus-client
  # cluster launchers and their tests (deploy/slurm, deploy/ssh, deploy/systemd): a Slurm cluster
  # brought up by hand (slurmctld, slurmd, munged), sshd instances on loopback, systemd-analyze;
  # util-linux for flock, nsenter and unshare
  slurm-wlm munge openssh-server openssh-client systemd util-linux
  # the container image and its test (deploy/container): podman with Debian's runc (the runtime
  # that works on machines like this one: deploy/container/README.md), buildah as the other builder
  podman buildah runc
)

PACKAGES=("${MAIN_PACKAGES[@]}")
case "${1:-}" in
  --main) ;;
  "") PACKAGES+=("${TEST_PACKAGES[@]}") ;;
  *) echo "usage: deploy/install-deps.sh [--main]" >&2; exit 2 ;;
esac

missing=()
for p in "${PACKAGES[@]}"; do
  # dpkg-query prints "install ok installed" only for a package that is fully installed.
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages: ${missing[*]}" >&2
  echo "install-deps: run this script as root (or install them with apt-get)" >&2
  exit 1
fi

# Installing openssh-server, munge and slurm-wlm would start sshd (port 22, every interface),
# munged, slurmctld and slurmd on this machine; chainlab's tests start instances of their own by
# hand and use none of these. A policy-rc.d answering 101 ("action forbidden") keeps invoke-rc.d
# and deb-systemd-invoke from starting any service during the install. It is removed afterwards
# (trap, on any exit), and only if this script made it: an existing one is left alone, and then
# decides. Debian still enables the units for the next boot; `systemctl disable ssh munge slurmd
# slurmctld` if this machine should not run them.
readonly POLICY_RC=/usr/sbin/policy-rc.d
if [ -e "$POLICY_RC" ] || [ -L "$POLICY_RC" ]; then
  echo "install-deps: $POLICY_RC exists: left as it is (it decides whether the install starts daemons)"
else
  trap 'rm -f -- "$POLICY_RC"' EXIT
  trap 'exit 130' INT TERM HUP
  printf '#!/bin/sh\n# Made by chainlab deploy/install-deps.sh for its apt-get install, removed after it.\nexit 101\n' >"$POLICY_RC"
  chmod 755 "$POLICY_RC"
  echo "install-deps: no daemon starts during the install ($POLICY_RC, removed afterwards)"
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
