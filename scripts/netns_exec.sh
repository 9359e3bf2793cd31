#!/usr/bin/env bash
# The launcher of scripts/run_netns.sh for run_scenario.sh --launcher: runs PROGRAM in the
# network namespace of ROLE (plant, logger or a vehicle name), $UVMS_NETNS_PREFIX-ROLE.
# Usage: netns_exec.sh ROLE PROGRAM ARGS...
role="$1"; shift
exec ip netns exec "${UVMS_NETNS_PREFIX:?set by run_netns.sh}-$role" "$@"
