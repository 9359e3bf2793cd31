#!/usr/bin/env bash
# Makes UDP multicast work on this host for the LCM bus, staying on loopback.
# - lo gets the MULTICAST flag.
# - Where no interface route covers multicast (a machine with only a loopback interface),
#   224.0.0.0/4 is routed to lo: LCM's UDP multicast needs a route (README, "Build and test").
# - With --test-group G (as ./run_tests.sh does), group G/32 is routed to lo so that the
#   tests' group memberships (and IGMP) stay on loopback even where eth0 has a default route.
# - net.core.rmem_max is raised to 4 MiB (never lowered) so that lcm-logger can have a 4 MiB
#   receive buffer (run_scenario.sh asks for it): a logger descheduled for a moment under load
#   then loses nothing of a lockstep run at full speed (docs/RELIABILITY.md).
# Idempotent. Needs root (or sudo) to change anything; prints what it would do otherwise.
set -euo pipefail
test_group=""
while [ $# -gt 0 ]; do
  case "$1" in
    --test-group) test_group="$2"; shift 2 ;;
    *) echo "setup_multicast.sh: error: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if sudo -n true 2>/dev/null; then SUDO="sudo -n"; else
    if ! ip route get 239.255.76.67 >/dev/null 2>&1; then
      echo "setup_multicast.sh: error: no route for multicast and not root; run as root:" >&2
      echo "  sudo ip route add 224.0.0.0/4 dev lo" >&2
      exit 1
    fi
    echo "setup_multicast.sh: not root; multicast already has a route, leaving routes as they are"
    exit 0
  fi
fi
command -v ip >/dev/null || { echo "setup_multicast.sh: error: 'ip' not found (package iproute2)" >&2; exit 1; }
$SUDO ip link set lo multicast on || true
if ! ip route get 239.255.76.67 >/dev/null 2>&1; then
  $SUDO ip route add 224.0.0.0/4 dev lo
  echo "setup_multicast.sh: added route 224.0.0.0/4 dev lo"
fi
if [ -n "$test_group" ]; then
  $SUDO ip route replace "${test_group}/32" dev lo
fi
rmem=$(cat /proc/sys/net/core/rmem_max 2>/dev/null || echo 0)
if [ "$rmem" -lt 4194304 ]; then
  if $SUDO sysctl -q -w net.core.rmem_max=4194304 2>/dev/null; then
    echo "setup_multicast.sh: net.core.rmem_max raised from $rmem to 4194304"
  else
    echo "setup_multicast.sh: note: cannot raise net.core.rmem_max ($rmem); lcm-logger keeps a smaller receive buffer"
  fi
fi
echo "setup_multicast.sh: $(ip route get "${test_group:-239.255.76.67}" | head -1)"
