#!/usr/bin/env bash
# Installs every Debian package that chainlab's build, tests, benchmarks and analysis need.
# Idempotent: packages already present are left alone; apt is only called when one is missing.
# Run as root on Debian 12 (bookworm). Usage: deploy/install-deps.sh
set -euo pipefail

PACKAGES=(
  # build
  build-essential cmake pkg-config git
  # benchmarks, the network-namespace test and process inspection
  bc iproute2 iptables procps
  # simulation and maths
  libode-dev libeigen3-dev
  # messaging and storage
  libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler libsqlite3-dev sqlite3
  # well-kept helpers: argument parsing, JSON, logging, config files
  libcli11-dev nlohmann-json3-dev libspdlog-dev libtomlplusplus-dev
  # tests and benchmarks
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  # analysis and figures
  python3 python3-numpy python3-scipy python3-matplotlib
  # cluster launchers and their tests (deploy/slurm, deploy/ssh, deploy/systemd): a Slurm cluster
  # brought up by hand (slurmctld, slurmd, munged), sshd instances on loopback, systemd-analyze;
  # util-linux for flock, nsenter and unshare
  slurm-wlm munge openssh-server openssh-client systemd util-linux
)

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

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
