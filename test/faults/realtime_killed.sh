#!/usr/bin/env bash
# A follower's uvms_ctrl SIGKILLed in a real-time run (team_2uvms, speed 1, UVMS1, ~2.5 s in):
#   - run_scenario.sh names it within 1 s of the kill ("uvms_ctrl --vehicle UVMS1 (pid P) died:
#     killed by signal SIGKILL, at wall time ...": the test takes the time of the kill and the
#     epoch the line gives, and the time it saw the line);
#   - the plant honours sim.lockstep.on_lost in real time: it declares UVMS1 lost after
#     lost_limit_s (1 s here) of unanswered ticks (SIM_EVENT VEHICLE_LOST), and
#     MODE abort:    ends the run and exits 5; run_scenario.sh exits 5;
#     MODE failsafe: zero thrust, the arm holding its joints, the run goes on; a controller the
#                    test starts again for UVMS1 rejoins (VEHICLE_REJOINED, FAILSAFE_CLEARED);
#                    the run ends at its duration; run_scenario.sh exits 137 (the killed one).
# Both: the log reads to its end (uvms_log2csv), SIM_TRUTH without a gap up to the end of the
# run; no process of the run is left. LCM port 17920 (abort) / 17921 (failsafe).
# Usage: realtime_killed.sh SOURCE BUILD TMP MODE
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
setup "$@"
mode="$4"
limit=1.0 duration=12
port=17920; [ "$mode" = failsafe ] && port=17921
url="udpm://239.255.76.67:$port?ttl=0"
cfg=$(scenario_with killed team_2uvms \
  "sim: {duration_s: $duration, lockstep: {lost_limit_s: $limit, on_lost: $mode, rejoin: true}}")
start_run "$run" "$cfg" --realtime --lcm-url "$url" --no-plots
victim=$(pid_of "$run" "uvms_ctrl --vehicle UVMS1") || exit 1
pid_of "$run" uvms_plant > /dev/null || exit 1
wait_for_log "$run" 110000 || exit 1           # about 2.5 s of a real-time team_2uvms run
t_kill=$(date +%s.%N)
kill -KILL "$victim"
echo "killed uvms_ctrl --vehicle UVMS1 (pid $victim) with SIGKILL at epoch ${t_kill:0:14}"
line="uvms_ctrl --vehicle UVMS1 (pid $victim) died: killed by signal SIGKILL"
t_seen=""
for _ in $(seq 1 100); do
  if grep -qF "$line" "$run.log"; then t_seen=$(date +%s.%N); break; fi
  sleep 0.02
done
restarted_rc=none
if [ "$mode" = failsafe ]; then
  wait_for_text "$run/logs/plant.log" "VEHICLE_LOST UVMS1" || exit 1
  sleep 1.5   # the failsafe holds for a while before the new controller comes
  "$build/vehicle_ctrl/uvms_ctrl" --config "$run/belief.json" --vehicle UVMS1 --lcm-url "$url" \
    > "$tmp/restarted.log" 2>&1 &
  restarted=$!
fi
wait "$run_pid"; run_rc=$?
if [ "$mode" = failsafe ]; then wait "$restarted"; restarted_rc=$?; fi
echo "run_scenario.sh exited with code $run_rc; the restarted controller with $restarted_rc"
grep -h '^run_scenario.sh: .*died' "$run.log"
all_dead "$run" || exit 1
"$build/tools/uvms_log2csv" "$run/run.lcm" "$run/csv" > "$tmp/log2csv.log" 2>&1 ||
  { echo "FAIL: uvms_log2csv cannot read the log:"; tail -n 5 "$tmp/log2csv.log"; exit 1; }
exec /usr/bin/python3 - "$run" "$run.log" "$mode" "$limit" "$run_rc" "$restarted_rc" "$victim" "$here" \
  "$t_kill" "${t_seen:-none}" "$duration" <<'PY'
import math, re, sys
run, run_log, mode, limit, run_rc, restarted_rc, victim, here, t_kill, t_seen, duration = sys.argv[1:]
limit = float(limit); run_rc = int(run_rc); t_kill = float(t_kill); duration = float(duration)
sys.path.insert(0, here)
from faults import table, log_events, events, t
fails = []
def check(ok, text):
    if not ok: fails.append(text)

# Named within 1 s of the kill.
text = open(run_log).read()
m = re.search(r'uvms_ctrl --vehicle UVMS1 \(pid %s\) died: killed by signal SIGKILL, at wall time \S+ \(epoch ([0-9.]+)\)' % victim, text)
check(m is not None, 'run_scenario.sh did not say at once that UVMS1\'s controller died')
if m:
    said = float(m.group(1)) - t_kill
    seen = float(t_seen) - t_kill if t_seen != 'none' else float('inf')
    print('kill -> "died" line: %.3f s (its own time stamp), seen by the test %.3f s after the kill' % (said, seen))
    check(said < 1.0 and seen < 1.0, 'the dead controller was named %.3f s / %.3f s after the kill (limit 1 s)' % (said, seen))
check('uvms_ctrl --vehicle UVMS1 (pid %s) was killed by signal SIGKILL' % victim in text,
      'run_scenario.sh does not name the killed follower at the end')

lost = events(run, 'VEHICLE_LOST', 'UVMS1')
check(len(lost) == 1, '%d VEHICLE_LOST events for UVMS1, expected 1' % len(lost))
log = log_events(run + '/run.lcm')
w_lost = [w for ch, w, p in log if ch == 'SIM_EVENT' and b'VEHICLE_LOST' in p]
w_last = [w for ch, w, p in log if ch == 'UVMS1_CMD' and (not w_lost or w < w_lost[0])]
if w_lost and w_last:
    silence = w_lost[0] - w_last[-1]
    print('VEHICLE_LOST at t = %.2f s, %.3f s of wall time after UVMS1\'s last command (limit %.1f s)'
          % (t(lost[0]), silence, limit))
    check(limit <= silence < limit + 0.5, 'declared lost after %.3f s of silence, limit %.1f s' % (silence, limit))

truth = table(run, 'SIM_TRUTH')
times = [t(x) for x in truth]
gap = max(b - a for a, b in zip(times, times[1:]))
check(gap < 0.05, 'SIM_TRUTH has a gap of %.3f s' % gap)
print('log: %d SIM_TRUTH rows from 0 to %.2f s, largest gap %.3f s' % (len(truth), times[-1], gap))
if mode == 'abort':
    check(run_rc == 5, 'run_scenario.sh exited %d, expected 5 (the plant: a controller was lost)' % run_rc)
    check('uvms_plant (pid' in text and 'exited with code 5' in text, 'run_scenario.sh does not report the plant\'s exit 5')
    if lost:
        check(abs(times[-1] - t(lost[0])) < 0.1 + 1e-6, 'the run went on to %.2f s after the loss at %.2f s' % (times[-1], t(lost[0])))
    check(not events(run, 'VEHICLE_REJOINED'), 'a rejoin under on_lost: abort')
else:
    check(run_rc == 137, 'run_scenario.sh exited %d, expected 137 (the killed follower)' % run_rc)
    check(restarted_rc == '0', 'the restarted controller exited %s, expected 0 (end tick)' % restarted_rc)
    check(abs(times[-1] - duration) < 0.1, 'the run ended at %.2f s, expected %.0f s' % (times[-1], duration))
    fs = events(run, 'FAILSAFE', 'UVMS1')
    rj = events(run, 'VEHICLE_REJOINED', 'UVMS1')
    cl = events(run, 'FAILSAFE_CLEARED', 'UVMS1')
    check(len(fs) == 1 and len(rj) == 1 and len(cl) == 1,
          '%d FAILSAFE, %d VEHICLE_REJOINED, %d FAILSAFE_CLEARED for UVMS1, expected 1 each' % (len(fs), len(rj), len(cl)))
    if fs and rj and cl:
        t_fs, t_rj, t_cl = t(fs[0]), t(rj[0]), t(cl[0])
        hold = [x for x in truth if t_fs + 0.5 <= t(x) <= t_cl]
        max_thrust = max([abs(float(x['thrust_1_%d' % j])) for x in hold for j in range(8)] or [float('nan')])
        print('FAILSAFE at t = %.2f s, rejoined at %.2f s, cleared at %.2f s; max |thrust| of UVMS1 in the failsafe %.2e N (%d samples)'
              % (t_fs, t_rj, t_cl, max_thrust, len(hold)))
        check(len(hold) >= 30, 'the failsafe lasted only %d truth samples after the thrusters\' lag' % len(hold))
        check(max_thrust < 0.01, 'UVMS1 thrust %.3f N during the failsafe, expected 0' % max_thrust)
        after = [int(c['tick']) for c in table(run, 'UVMS1_CMD') if t(c) >= t_cl and int(c['tick']) >= 0]
        check(len(set(after)) >= 0.8 * (duration - t_cl) / 0.1,
              'after the rejoin UVMS1 answered %d ticks of %d' % (len(set(after)), round((duration - t_cl) / 0.1)))
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
