#!/usr/bin/env bash
# ODE's own build against Debian's (issue 39; README, "ODE's build"): the same ODE (Debian's source
# package of the installed libode-dev, fetched with `apt-get source` through a deb-src list made from
# this machine's own apt sources, in a folder of its own: the machine's apt setup is not changed),
# configured as debian/rules configures it (double precision, the system's libccd, libccd colliders)
# but built with -O3, without Debian's hardening flags (-fstack-protector-strong, _FORTIFY_SOURCE,
# -z now) and as a static library; no instruction set beyond the baseline x86-64, so the numerics can
# stay the same. chainlab's evaluation_bench and chainlab itself are built against it in a build
# folder of their own; then ROUNDS alternating rounds of evaluation_bench (Debian's libode, then the
# own build), the median ratio own/Debian per benchmark, both builds' numerics fingerprints and both
# builds' lineage hash of the small campaign (tests/integration/small.toml).
# With LTO=1 ODE and the benchmark are also built with link-time optimisation (-flto).
# Usage: bench/ode_build.sh [BUILD_DIR] [ROUNDS]   (default build, 5; environment: WORK, LTO, JOBS)
# Needs root for `apt-get update` of the private list (or a WORK that already holds the source).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=$(realpath "${1:-build}")
ROUNDS=${2:-5}
WORK=${WORK:-/tmp/chainlab-ode-build}
JOBS=${JOBS:-$(nproc)}
LTO=${LTO:-0}
FLAGS="-O3 -fPIE"
SUFFIX=""  # the LTO build's folders are apart from the plain one's
LINK="-lccd"
CMAKE_LTO=()
if [ "$LTO" = 1 ]; then
  FLAGS="$FLAGS -flto=auto"
  SUFFIX=-lto
  LINK="-flto=auto -lccd"
  CMAKE_LTO=(-DCMAKE_INTERPROCEDURAL_OPTIMIZATION=ON)
fi
VERSION=$(dpkg-query -W -f='${source:Version}' libode-dev)  # Debian's libode, e.g. 2:0.16.2-1
UPSTREAM=${VERSION#*:}
UPSTREAM=${UPSTREAM%-*}
mkdir -p "$WORK"
echo "ode_build: ODE $VERSION (Debian's libode-dev), flags '$FLAGS', static; work folder $WORK" >&2

# 1. The source: a private apt list of deb-src entries, made from the machine's deb entries.
SRC="$WORK/ode-$UPSTREAM"
if [ ! -d "$SRC" ]; then
  apt_dir="$WORK/apt"
  mkdir -p "$apt_dir/sources.list.d" "$apt_dir/lists/partial"
  found=0
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -e "$f" ] || continue
    sed 's/^Types:.*/Types: deb-src/' "$f" >"$apt_dir/sources.list.d/$(basename "$f")"
    found=1
  done
  if [ -f /etc/apt/sources.list ]; then
    grep -E '^deb ' /etc/apt/sources.list | sed 's/^deb /deb-src /' >"$apt_dir/sources.list" || true
    [ -s "$apt_dir/sources.list" ] && found=1
  fi
  [ -f "$apt_dir/sources.list" ] || : >"$apt_dir/sources.list"
  [ "$found" = 1 ] || { echo "ode_build: no apt sources on this machine to make a deb-src list from" >&2; exit 2; }
  APT=(-o "Dir::Etc::SourceParts=$apt_dir/sources.list.d" -o "Dir::Etc::SourceList=$apt_dir/sources.list"
       -o "Dir::State::Lists=$apt_dir/lists")
  apt-get -qq "${APT[@]}" update
  (cd "$WORK" && apt-get -qq "${APT[@]}" source "ode=$VERSION")
fi
[ -d "$SRC" ] || { echo "ode_build: apt-get source gave no $SRC" >&2; exit 1; }

# 2. ODE, configured as debian/rules does, built with FLAGS, installed into $WORK/prefix.
PREFIX="$WORK/prefix$SUFFIX"
if [ ! -f "$PREFIX/lib/libode.a" ]; then
  (cd "$SRC" && make -s distclean >/dev/null 2>&1 || true)
  (cd "$SRC" && ./configure -q --enable-double-precision --with-libccd=system --enable-libccd \
     --disable-shared --enable-static --with-drawstuff=none --disable-demos --prefix="$PREFIX" \
     CFLAGS="$FLAGS" CXXFLAGS="$FLAGS" AR=gcc-ar RANLIB=gcc-ranlib NM=gcc-nm &&
   make -s -j "$JOBS" && make -s install) >"$WORK/ode-make.log" 2>&1 ||
    { echo "ode_build: building ODE failed: $WORK/ode-make.log" >&2; exit 1; }
fi

# 3. chainlab against it (libccd after libode: a static library's own dependency).
OWN="$WORK/chainlab$SUFFIX"
PKG_CONFIG_PATH="$PREFIX/lib/pkgconfig" cmake -S "$ROOT" -B "$OWN" -DCMAKE_BUILD_TYPE=Release \
  -DCHAINLAB_BUILD_TESTS=OFF -DCHAINLAB_BUILD_BENCH=ON -DCMAKE_CXX_STANDARD_LIBRARIES="$LINK" \
  "${CMAKE_LTO[@]}" >"$WORK/cmake.log" 2>&1
cmake --build "$OWN" -j "$JOBS" --target evaluation_bench chainlab >"$WORK/chainlab-make.log" 2>&1 ||
  { echo "ode_build: building chainlab against it failed: $WORK/chainlab-make.log" >&2; exit 1; }
if ldd "$OWN/bench/evaluation_bench" | grep -q libode; then
  echo "ode_build: $OWN/bench/evaluation_bench still loads a libode.so" >&2; exit 1
fi
ldd "$BUILD/bench/evaluation_bench" | grep -q libode ||
  { echo "ode_build: $BUILD/bench/evaluation_bench does not load Debian's libode.so" >&2; exit 1; }

# 4. The same numerics? Both fingerprints and both small-campaign lineage hashes.
for kind in debian own; do
  bin="$OWN/cli/chainlab"
  [ $kind = debian ] && bin="$BUILD/cli/chainlab"
  db="$WORK/small-$kind.db"
  rm -f "$db" "$db-wal" "$db-shm"
  "$bin" run --config "$ROOT/tests/integration/small.toml" --db "$db" -j "$JOBS" -q >/dev/null 2>&1
  printf '%-7s %s, small lineage hash %s\n' "$kind" "$("$bin" --version | grep '^numerics fingerprint')" \
    "$("$bin" status --db "$db" --lineage-hash 2>/dev/null)"
done

# 5. ROUNDS alternating rounds.
FILTER='BM_Evaluate/hexapod:[01]/steps:1000|BM_ScriptedWalk/hexapod:[01]'
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for round in $(seq "$ROUNDS"); do
  "$BUILD/bench/evaluation_bench" --benchmark_filter="$FILTER" --benchmark_format=csv 2>/dev/null >"$tmp/debian.$round.csv"
  "$OWN/bench/evaluation_bench" --benchmark_filter="$FILTER" --benchmark_format=csv 2>/dev/null >"$tmp/own.$round.csv"
done
python3 bench/bench_rounds.py "$tmp" "$ROUNDS" debian own
