#!/usr/bin/env bash
# The paper's claims for one scenario, in lockstep through the real processes on loopback, checked
# on the run by tools/uvms_claims.py (also used by bench/nav_grades.sh):
# the object reaches the goal (position error < 5 cm, orientation < 0.05 rad at the end of the
# run) and stays there over the final 30 s (one period of the paper's current), it never
# collides, the team's covering ball keeps clearance > 0 the whole way, and every follower's
# estimation error stays inside its envelope (max |e|/rho < 1).
# With onboard navigation (sensors.nav.source: onboard) the 5 cm / 0.05 rad are judged in truth
# and widened, at each instant, by no more than the leader's own error of the object pose at that
# moment (its <V>_CTRL x_object against SIM_TRUTH: what no controller can see, since the leader
# steers the object where its own navigation says the goal is).
# Usage: goal_claims.sh SOURCE BUILD TMP SCENARIO [--reach-only] [RUN_SCENARIO_OPTIONS...]
# (SCENARIO: a file of config/scenarios, without .yaml; the options go to run_scenario.sh, e.g.
# --realtime). --reach-only (real time over a lossy bus, faults label; team_8uvms): the claims are only
# that the team reaches the goal (median error over the final 10 s within 5 cm / 0.05 rad),
# without collision and with clearance > 0; the others are printed.
# $UVMS_RUN_SCENARIO: the launcher (default scripts/run_scenario.sh; test/faults_hosts gives
# scripts/run_netns.sh, the same claims with every process in a network namespace of its own).
set -u
src="$1"; build="$2"; tmp="$3"; scenario="$4"; shift 4
reach_only=0; [ "${1:-}" = --reach-only ] && { reach_only=1; shift; }
rm -rf "$tmp"; mkdir -p "$tmp"
"${UVMS_RUN_SCENARIO:-$src/scripts/run_scenario.sh}" "$src/config/scenarios/$scenario.yaml" --out "$tmp/run" --no-video \
  --build-dir "$build" "$@" > "$tmp/run.log" 2>&1 || { echo "FAIL: run failed:"; tail -n 20 "$tmp/run.log"; exit 1; }
grep -h 'lossy bus: dropped' "$tmp/run/logs/"*.log
flag=(); [ "$reach_only" = 1 ] && flag=(--reach-only)
exec /usr/bin/python3 "$src/tools/uvms_claims.py" "$tmp/run" "${flag[@]}"  # the claims, checked
