#!/usr/bin/env bash
# Across hosts (issue 8, item 4): the paper scenario with the plant, each controller and the
# logger in a network namespace of its own, linked by veth pairs to a bridge in its own namespace,
# LCM over UDP multicast with ttl=1 (scripts/run_netns.sh), must meet the same claims as on
# loopback (test/scenario/goal_claims.sh: goal reached and held, no collision, clearance > 0,
# every follower inside its envelope). Needs root; without it the test is skipped (exit 77).
# Usage: netns_goal_claims.sh SOURCE BUILD TMP SCENARIO
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIP: network namespaces need root (ip netns); run as root, as CI does"
  exit 77
fi
export UVMS_RUN_SCENARIO="$1/scripts/run_netns.sh"
exec "$1/test/scenario/goal_claims.sh" "$@"
