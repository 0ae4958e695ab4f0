# Network-namespace helpers shared by the shell integration tests (netns/, slurm/). Source it after
# lib/harness.sh. Nothing is ever created in the root namespace: a bridge lives in a namespace of its
# own, and each veth pair is made there with its other end moved straight into the host's namespace.
#
#   netns_bridge NS [ADDRESS/PREFIX]   br0 in namespace NS (which must exist), up, with an address
#                                      if given (for a daemon that lives in the bridge namespace)
#   netns_connect BRIDGE_NS NS VETH ADDRESS
#                                      a veth pair: VETH on BRIDGE_NS's br0, eth0 with ADDRESS/24
#                                      in NS, both up
#   netns_teardown                     deletes the namespaces in CREATED_NS (the ones this test made),
#                                      then appends "netns:NS" to LEFT for any of NAMESPACES still there
#   skip WHY...                        prints "SKIP: WHY" and exits 77 (ctest's SKIP_RETURN_CODE)
#   netns_require TOOL...              skips unless run as root with `ip netns` and every TOOL

netns_bridge() {
  ip -n "$1" link add br0 type bridge
  [ -z "${2:-}" ] || ip -n "$1" addr add "$2" dev br0
  ip -n "$1" link set br0 up
}

netns_connect() {
  local bridge_ns=$1 ns=$2 bridge_end=$3 address=$4
  ip -n "$bridge_ns" link add "$bridge_end" type veth peer name eth0 netns "$ns"
  ip -n "$bridge_ns" link set "$bridge_end" master br0
  ip -n "$bridge_ns" link set "$bridge_end" up
  ip -n "$ns" addr add "$address/24" dev eth0
  ip -n "$ns" link set eth0 up
}

netns_teardown() {
  local ns
  for ns in "${CREATED_NS[@]}"; do ip netns delete "$ns" 2>/dev/null || true; done
  for ns in "${NAMESPACES[@]}"; do
    if ip netns list 2>/dev/null | grep -qw -- "$ns"; then LEFT+=("netns:$ns"); fi
  done
}

skip() {
  echo "SKIP: $*"
  exit 77
}

netns_require() {
  [ "$(id -u)" -eq 0 ] || skip "needs root (network namespaces)"
  command -v ip >/dev/null 2>&1 || skip "ip (iproute2) is not installed"
  ip netns list >/dev/null 2>&1 || skip "ip netns is unavailable"
  local tool
  for tool in "$@"; do
    command -v "$tool" >/dev/null 2>&1 || skip "$tool is not installed"
  done
}
