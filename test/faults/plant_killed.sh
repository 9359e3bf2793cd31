#!/usr/bin/env bash
# The plant killed with SIGKILL mid-run (team_2uvms, lockstep, the shipped
# sim.lockstep.tick_timeout_s): every controller notices that no SIM_TICK comes, says so on
# stderr and in a SIM_EVENT PLANT_LOST, and exits 4; run_scenario.sh names the plant and the
# controllers' exits; when it returns none of the processes it started is alive (by pid), and
# the log recorded so far reads (uvms_log2csv).
# Usage: plant_killed.sh SOURCE BUILD TMP
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
setup "$@"
start_run "$run" "$src/config/scenarios/team_2uvms.yaml" --duration 60
plant=$(pid_of "$run" uvms_plant) || exit 1
wait_for_log "$run" 300000 || exit 1
kill -KILL "$plant"
echo "killed uvms_plant (pid $plant) with SIGKILL"
wait "$run_pid"; run_rc=$?
echo "run_scenario.sh exited with code $run_rc:"
grep -h 'run_scenario.sh: error' "$run.log" | sed 's/^/  /'
fail=0
[ "$run_rc" -eq 137 ] || { echo "FAIL: expected exit code 137 (the plant's SIGKILL)"; fail=1; }
grep -q "uvms_plant (pid $plant) was killed by signal SIGKILL" "$run.log" ||
  { echo "FAIL: run_scenario.sh does not name the killed plant"; fail=1; }
timeout=$("$build/plant_sim/uvms_plant" --config "$src/config/scenarios/team_2uvms.yaml" --print-config |
  /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["sim"]["lockstep"]["tick_timeout_s"])')
for v in UVMS0 UVMS1; do
  line=$(grep -h "uvms_ctrl\[$v\]: error: no SIM_TICK for" "$run/logs/$v.log")
  echo "$v: $line"
  [ -n "$line" ] || { echo "FAIL: $v's log does not say that the ticks stopped"; fail=1; }
  grep -q "uvms_ctrl --vehicle $v (pid [0-9]*) exited with code 4" "$run.log" ||
    { echo "FAIL: $v did not exit with code 4 on its own"; fail=1; }
done
all_dead "$run" || fail=1
"$build/tools/uvms_log2csv" "$run/run.lcm" "$run/csv" > "$tmp/log2csv.log" 2>&1 ||
  { echo "FAIL: uvms_log2csv cannot read the log:"; tail -n 5 "$tmp/log2csv.log"; exit 1; }
/usr/bin/python3 - "$run" "$here" "$timeout" <<'PY' || fail=1
import sys
run, here, timeout = sys.argv[1], sys.argv[2], float(sys.argv[3])
sys.path.insert(0, here)
from faults import table, log_events, events, t
fails = []
truth = table(run, 'SIM_TRUTH')
log = log_events(run + '/run.lcm')
w_tick = max(w for ch, w, p in log if ch == 'SIM_TICK')
for v in ('UVMS0', 'UVMS1'):
    ev = [w for ch, w, p in log if ch == 'SIM_EVENT' and b'PLANT_LOST' in p and v.encode() in p]
    if len(ev) != 1:
        fails.append('%d PLANT_LOST events from %s, expected 1' % (len(ev), v)); continue
    print('%s: PLANT_LOST %.3f s after the last SIM_TICK (sim.lockstep.tick_timeout_s %.1f s)'
          % (v, ev[0] - w_tick, timeout))
    if not timeout <= ev[0] - w_tick < timeout + 2.0:
        fails.append('%s noticed after %.3f s, limit %.1f s' % (v, ev[0] - w_tick, timeout))
print('log: %d SIM_TRUTH rows up to t = %.2f s' % (len(truth), t(truth[-1])))
if len(truth) < 100: fails.append('only %d SIM_TRUTH rows before the kill' % len(truth))
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
exit "$fail"
