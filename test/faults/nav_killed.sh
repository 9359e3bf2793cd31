#!/usr/bin/env bash
# Onboard navigation: a vehicle's uvms_nav killed with SIGKILL mid-run, in lockstep
# (team_2uvms_onboard, UVMS1, on_lost: abort): its controller gets no <V>_NAV any more and stops
# answering, so the plant declares UVMS1 lost within sim.lockstep.lost_limit_s (1 s here),
# publishes VEHICLE_LOST and exits 5; run_scenario.sh names the killed uvms_nav; the log so far
# is intact; no process of the run is left.
# Usage: nav_killed.sh SOURCE BUILD TMP
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
setup "$@"
limit=1.0
cfg=$(scenario_with nav_killed team_2uvms_onboard \
  "sim: {duration_s: 60.0, lockstep: {lost_limit_s: $limit, on_lost: abort}}")
start_run "$run" "$cfg"
victim=$(pid_of "$run" "uvms_nav --vehicle UVMS1") || exit 1
wait_for_log "$run" 300000 || exit 1           # about 6 s of simulated time
kill -KILL "$victim"
echo "killed uvms_nav --vehicle UVMS1 (pid $victim) with SIGKILL"
wait "$run_pid"; run_rc=$?
echo "run_scenario.sh exited with code $run_rc"
grep -h 'run_scenario.sh: error' "$run.log"
all_dead "$run" || exit 1
"$build/tools/uvms_log2csv" "$run/run.lcm" "$run/csv" > "$tmp/log2csv.log" 2>&1 ||
  { echo "FAIL: uvms_log2csv cannot read the log:"; tail -n 5 "$tmp/log2csv.log"; exit 1; }
exec /usr/bin/python3 - "$run" "$run.log" "$run_rc" "$victim" "$here" <<'PY'
import sys
run, run_log, run_rc, victim, here = sys.argv[1:]
sys.path.insert(0, here)
from faults import table, events, t
fails = []
def check(ok, text):
    if not ok: fails.append(text)
text = open(run_log).read()
check('uvms_nav --vehicle UVMS1 (pid %s) was killed by signal SIGKILL' % victim in text,
      'run_scenario.sh does not name the killed uvms_nav')
check(int(run_rc) == 5, 'run_scenario.sh exited %s, expected 5 (the plant: a vehicle was lost)' % run_rc)
lost = events(run, 'VEHICLE_LOST', 'UVMS1')
check(len(lost) == 1, '%d VEHICLE_LOST events for UVMS1, expected 1' % len(lost))
nav = table(run, 'UVMS1_NAV')
truth = table(run, 'SIM_TRUTH')
if lost and nav:
    t_nav, t_lost = t(nav[-1]), t(lost[0])
    print('last UVMS1_NAV at t = %.1f s, VEHICLE_LOST at t = %.1f s, SIM_TRUTH to %.2f s (%d rows)'
          % (t_nav, t_lost, t(truth[-1]), len(truth)))
    check(0.0 < t_lost - t_nav <= 0.1 + 1e-6, 'lost %.2f s after the last NAV, expected the next tick' % (t_lost - t_nav))
    check(abs(t(truth[-1]) - t_lost) < 0.1 + 1e-6, 'the run went on after the loss')
    check(len(truth) >= 30 * t_nav - 1, 'SIM_TRUTH lost rows before the loss')
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
