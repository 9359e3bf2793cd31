#!/usr/bin/env bash
# Runs a scenario as if across the hosts of a LAN: the plant, each controller and the logger in
# a network namespace of its own, each with one veth link to a bridge that lives in a namespace
# of its own too (the host's network, where other tests use loopback, is not touched), one
# subnet 10.213.0.0/24, a multicast route 224.0.0.0/4 on the link, and LCM over UDP multicast
# with ttl=1. The processes and the exports are those of scripts/run_scenario.sh (which this
# script calls with --launcher); everything it creates is removed on exit (trap), also on
# Ctrl-C or failure.
#
# Usage: scripts/run_netns.sh CONFIG --out DIR [--port P] [--bus-key FILE|new|none]
#                             [--allow-sources] [run_scenario.sh options...]
#   --port P   UDP port of the multicast group 239.255.76.67 (default 17840)
#   --bus-key  the authenticated bus (docs/SECURITY.md), on by default across hosts: `new`
#              (default) a fresh key DIR/bus.key for the run, FILE a key of your own, `none` off
#   --allow-sources  also give every process the per-channel allowlist of source addresses of
#              this LAN (SIM_TICK and the sensors from the plant's host, <V>_CMD from V's)
# UVMS_NETNS_EXTRA="NAME..." adds hosts NAME (no process of the run; e.g. an intruder for the
# security tests) after the others; UVMS_NETNS_PREFIX names the namespaces (default uvms<PID>).
# Needs root (ip netns). Exit code: that of run_scenario.sh; 2 bad arguments; 3 not root or the
# namespaces cannot be set up.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

config="" port=17840 pass=() bus_key=new allow_sources=0
while [ $# -gt 0 ]; do
  case "$1" in
    --port) port="$2"; shift 2 ;;
    --bus-key) bus_key="$2"; shift 2 ;;
    --allow-sources) allow_sources=1; shift ;;
    --lcm-url|--launcher) echo "run_netns.sh: error: $1 is set by this script" >&2; exit 2 ;;
    -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --out|--speed|--duration|--build-dir) pass+=("$1" "$2"); shift 2 ;;
    -*) pass+=("$1"); shift ;;
    *) if [ -z "$config" ]; then config="$1"; shift; else
         echo "run_netns.sh: error: unexpected argument '$1'" >&2; exit 2; fi ;;
  esac
done
[ -n "$config" ] || { echo "run_netns.sh: error: give a scenario file" >&2; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "run_netns.sh: error: network namespaces need root" >&2; exit 3; }
command -v ip >/dev/null || { echo "run_netns.sh: error: 'ip' not found (package iproute2); run scripts/install_deps.sh" >&2; exit 3; }
build="$(cd "$here/.." && pwd)/build"
for ((i = 0; i < ${#pass[@]}; i++)); do [ "${pass[$i]}" = --build-dir ] && build="${pass[$((i + 1))]}"; done
mapfile -t vehicles < <("$build/plant_sim/uvms_plant" --config "$config" --list-vehicles | awk '{print $1}')
[ ${#vehicles[@]} -gt 0 ] || { echo "run_netns.sh: error: no vehicles in $config (see uvms_plant --check)" >&2; exit 2; }

prefix="${UVMS_NETNS_PREFIX:-uvms$$}"
export UVMS_NETNS_PREFIX="$prefix"
bridge="$prefix-br"
read -r -a extra <<< "${UVMS_NETNS_EXTRA:-}"
nodes=(logger plant "${vehicles[@]}" "${extra[@]}")
created=()
teardown() {
  for ns in "${created[@]}"; do ip netns del "$ns" 2>/dev/null; done
}
trap teardown EXIT
trap 'exit 130' INT TERM
setup() {
  ip netns add "$bridge" && created+=("$bridge") || return 1
  ip -n "$bridge" link set lo up || return 1
  ip -n "$bridge" link add br0 type bridge || return 1
  # No IGMP snooping: the bridge floods multicast to every port (a switch without querier).
  ip -n "$bridge" link set br0 type bridge mcast_snooping 0 || return 1
  ip -n "$bridge" link set br0 up || return 1
  local i=0 ns
  for n in "${nodes[@]}"; do
    i=$((i + 1)); ns="$prefix-$n"
    ip netns add "$ns" && created+=("$ns") || return 1
    ip -n "$bridge" link add "p$i" type veth peer name eth0 netns "$ns" || return 1
    ip -n "$bridge" link set "p$i" master br0 up || return 1
    ip -n "$ns" link set lo up || return 1
    ip -n "$ns" addr add "10.213.0.$i/24" dev eth0 || return 1
    ip -n "$ns" link set eth0 up || return 1
    ip -n "$ns" route add 224.0.0.0/4 dev eth0 || return 1
  done
}
if ! setup; then
  echo "run_netns.sh: error: cannot set up the network namespaces (see above)" >&2
  exit 3
fi
echo "run_netns.sh: ${#nodes[@]} hosts (${nodes[*]}) on bridge br0 in netns $bridge, 10.213.0.0/24" >&2
# Security (docs/SECURITY.md): the run's key, and with --allow-sources the addresses each
# channel may come from (host i is 10.213.0.i in the order of `nodes`).
sec=()
[ "$bus_key" = none ] || sec+=(--bus-key "$bus_key")
if [ "$allow_sources" -eq 1 ]; then
  p=10.213.0.2 spec="SIM_TICK=$p;SIM_MODEM_GEOMETRY=$p" i=2
  for v in "${vehicles[@]}"; do
    i=$((i + 1)); h="10.213.0.$i"
    spec+=";${v}_CMD=$h;${v}_MODEM_TX=$h;${v}_NAV=$p,$h"
    for c in FT JOINTS IMU DVL DEPTH AHRS USBL MODEM_RX; do spec+=";${v}_$c=$p"; done
  done
  sec+=(--bus-allow-sources "$spec")
fi
"$here/run_scenario.sh" "$config" "${pass[@]}" --lcm-url "udpm://239.255.76.67:$port?ttl=1" \
  --launcher "$here/netns_exec.sh" "${sec[@]}"
rc=$?
# What crossed the bridge: per host, the packets its port received from it and sent to it.
i=0
for n in "${nodes[@]}"; do
  i=$((i + 1))
  read -r rx tx < <(ip -n "$bridge" -j -s link show "p$i" |
    /usr/bin/python3 -c 'import json,sys; s=json.load(sys.stdin)[0]["stats64"]; print(s["rx"]["packets"], s["tx"]["packets"])')
  echo "run_netns.sh: $n (10.213.0.$i): $rx packets sent onto the bridge, $tx received from it" >&2
done
exit $rc
