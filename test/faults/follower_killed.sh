#!/usr/bin/env bash
# A follower killed with SIGKILL mid-run, in lockstep (team_2uvms, UVMS1):
#   MODE abort:    the plant declares it lost within sim.lockstep.lost_limit_s (1 s here) at the
#                  first tick it leaves unanswered, publishes SIM_EVENT VEHICLE_LOST and exits 5;
#   MODE failsafe: same, then zero thrust with the arm holding its joints; a controller started
#                  again for UVMS1 rejoins (VEHICLE_REJOINED, FAILSAFE_CLEARED) and answers every
#                  tick from then to the end.
# Both: run_scenario.sh names the killed process; the log so far is intact (uvms_log2csv reads
# it, SIM_TRUTH has every sample up to the end of the run); no process of the run is left.
# Usage: follower_killed.sh SOURCE BUILD TMP MODE
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
setup "$@"
mode="$4"
limit=1.0
# In failsafe the run goes on at full speed after the loss, and the restarted controller must
# say hello before it ends: 180 s simulated leave it 2-3 s of wall time here (10 s at a load
# that makes the run 5x slower); at 60 s a busy machine could end the run before the rejoin.
duration=60.0; [ "$mode" = failsafe ] && duration=180.0
cfg=$(scenario_with killed team_2uvms \
  "sim: {duration_s: $duration, lockstep: {lost_limit_s: $limit, on_lost: $mode, rejoin: true}}")
start_run "$run" "$cfg"
victim=$(pid_of "$run" "uvms_ctrl --vehicle UVMS1") || exit 1
pid_of "$run" uvms_plant > /dev/null || exit 1
wait_for_log "$run" 300000 || exit 1           # about 6 s of simulated time
kill -KILL "$victim"
echo "killed uvms_ctrl --vehicle UVMS1 (pid $victim) with SIGKILL"
restarted_rc=none
if [ "$mode" = failsafe ]; then
  wait_for_text "$run/logs/plant.log" "FAILSAFE UVMS1" || exit 1
  "$build/vehicle_ctrl/uvms_ctrl" --config "$cfg" --vehicle UVMS1 --lcm-url "$(cat "$run/lcm_url.txt")" \
    > "$tmp/restarted.log" 2>&1 &
  restarted=$!
fi
wait "$run_pid"; run_rc=$?
if [ "$mode" = failsafe ]; then wait "$restarted"; restarted_rc=$?; fi
echo "run_scenario.sh exited with code $run_rc; the restarted controller with $restarted_rc"
grep -h 'run_scenario.sh: error' "$run.log"
all_dead "$run" || exit 1
"$build/tools/uvms_log2csv" "$run/run.lcm" "$run/csv" > "$tmp/log2csv.log" 2>&1 ||
  { echo "FAIL: uvms_log2csv cannot read the log:"; tail -n 5 "$tmp/log2csv.log"; exit 1; }
exec /usr/bin/python3 - "$run" "$run.log" "$mode" "$limit" "$run_rc" "$restarted_rc" "$victim" "$here" "$duration" <<'PY'
import math, re, sys
run, run_log, mode, limit, run_rc, restarted_rc, victim, here, duration = sys.argv[1:]
limit = float(limit); run_rc = int(run_rc); duration = float(duration)
sys.path.insert(0, here)
from faults import table, log_events, events, t
fails = []
def check(ok, text):
    if not ok: fails.append(text)
dt = 0.1

# run_scenario.sh names the killed process and the plant's verdict.
text = open(run_log).read()
check('uvms_ctrl --vehicle UVMS1 (pid %s) was killed by signal SIGKILL' % victim in text,
      'run_scenario.sh does not name the killed follower')
if mode == 'abort':
    check(run_rc == 5, 'run_scenario.sh exited %d, expected 5 (the plant: a controller was lost)' % run_rc)
    check('uvms_plant (pid' in text and 'exited with code 5' in text, 'run_scenario.sh does not report the plant\'s exit 5')
else:
    check(run_rc == 137, 'run_scenario.sh exited %d, expected 137 (the killed follower)' % run_rc)
    check(restarted_rc == '0', 'the restarted controller exited %s, expected 0 (end tick)' % restarted_rc)

# Declared lost at the first unanswered tick, after lost_limit_s of silence.
cmds = table(run, 'UVMS1_CMD')
lost = events(run, 'VEHICLE_LOST', 'UVMS1')
check(len(lost) == 1, '%d VEHICLE_LOST events for UVMS1, expected 1' % len(lost))
if not lost or not cmds:
    for f in fails: print('FAIL: ' + f)
    sys.exit(1)
t_lost = t(lost[0])
# The plant names the tick it waited for; the killed controller's last logged answer is the one
# before it, and the loss is declared at that tick's time (the plant did not go on without it).
k_wait = int(re.search(r'did not answer tick (\d+)', lost[0]['text']).group(1))
k_last = max(int(c['tick']) for c in cmds if int(c['tick']) >= 0 and t(c) < t_lost)
check(k_last == k_wait - 1, 'the last logged UVMS1_CMD is tick %d, the plant waited for %d' % (k_last, k_wait))
check(abs(t_lost - k_wait * dt) < 1e-6,
      'VEHICLE_LOST at t = %.3f s, expected the first unanswered tick %.1f s' % (t_lost, k_wait * dt))
log = log_events(run + '/run.lcm')
w_lost = [w for ch, w, p in log if ch == 'SIM_EVENT' and b'VEHICLE_LOST' in p][0]
w_last = max(w for ch, w, p in log if ch == 'UVMS1_CMD' and w < w_lost)
silence = w_lost - w_last
print('killed after tick %d (t = %.1f s); VEHICLE_LOST at t = %.1f s after %.3f s of silence (limit %.1f s)'
      % (k_last, k_last * dt, t_lost, silence, limit))
check(limit <= silence < limit + 1.0, 'declared lost after %.3f s of silence, limit %.1f s' % (silence, limit))

# The log is intact: SIM_TRUTH at 30 Hz from 0 to the end of the run, in order, no gap.
truth = table(run, 'SIM_TRUTH')
times = [t(x) for x in truth]
gaps = max(b - a for a, b in zip(times, times[1:]))
t_end = times[-1]
check(gaps < 0.05, 'SIM_TRUTH has a gap of %.3f s' % gaps)
n_ok = all(math.isfinite(float(v)) for x in truth for k, v in x.items() if k not in ('vehicle_name_0', 'vehicle_name_1'))
check(n_ok, 'SIM_TRUTH holds a non-finite value')
print('log: %d SIM_TRUTH rows from 0 to %.2f s, largest gap %.3f s, %d events'
      % (len(truth), t_end, gaps, len(table(run, 'SIM_EVENT'))))

if mode == 'abort':
    check(abs(t_end - t_lost) < dt + 1e-6, 'the run went on to %.2f s after the loss at %.2f s' % (t_end, t_lost))
else:
    check(abs(t_end - duration) < 1.0 / 30 + 1e-6, 'the run ended at %.2f s, expected %.0f s' % (t_end, duration))
    fs = events(run, 'FAILSAFE', 'UVMS1')
    rj = events(run, 'VEHICLE_REJOINED', 'UVMS1')
    cl = events(run, 'FAILSAFE_CLEARED', 'UVMS1')
    check(len(fs) == 1 and abs(t(fs[0]) - t_lost) < 1e-6, 'no FAILSAFE for UVMS1 at the loss')
    check(len(rj) == 1 and len(cl) == 1, '%d VEHICLE_REJOINED, %d FAILSAFE_CLEARED, expected 1 each' % (len(rj), len(cl)))
    if rj and cl:
        t_rj = t(rj[0])
        k_rj = round(t_rj / dt)
        check(abs(t(cl[0]) - t_rj) < 1e-6, 'FAILSAFE_CLEARED at %.2f s, not at the rejoin %.2f s' % (t(cl[0]), t_rj))
        after = sorted({int(c['tick']) for c in cmds if t(c) >= t_rj and int(c['tick']) >= 0})
        check(after == list(range(k_rj, round(duration / dt))),
              'after the rejoin UVMS1 did not answer every tick %d..%d' % (k_rj, round(duration / dt) - 1))
        # Failsafe: zero thrust (after the thrusters' own lag) and the arm holding its joints.
        hold = [x for x in truth if t_lost + 0.5 <= t(x) <= t_rj]
        q0 = [float([x for x in truth if t(x) >= t_lost][0]['joint_position_1_%d' % j]) for j in range(4)]
        max_thrust = max(abs(float(x['thrust_1_%d' % j])) for x in hold for j in range(8))
        max_dq = max(abs(float(x['joint_position_1_%d' % j]) - q0[j]) for x in hold for j in range(4))
        back = max(abs(float(x['thrust_1_%d' % j])) for x in truth if t(x) > t_rj + 0.5 for j in range(8))
        print('failsafe %.1f s -> %.1f s (%d samples): max |thrust| %.2e N, arm joints moved at most %.4f rad; '
              'rejoined at tick %d, then max |thrust| %.1f N; %d collisions'
              % (t_lost, t_rj, len(hold), max_thrust, max_dq, k_rj, back, int(truth[-1]['collision_count'])))
        check(len(hold) >= 10, 'the failsafe lasted only %d truth samples' % len(hold))
        check(max_thrust < 0.01, 'UVMS1 thrust %.3f N during the failsafe, expected 0' % max_thrust)
        # The hold is the arm's servo (40 N m/rad): the load swings it by a few hundredths of a radian
        # (0.15 rad = 6 N m on the servo).
        check(max_dq < 0.15, 'UVMS1 arm moved %.4f rad during the failsafe, expected it to hold (< 0.15)' % max_dq)
        check(back > 1.0, 'UVMS1 thrust stays near zero after the rejoin (%.3f N)' % back)
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
