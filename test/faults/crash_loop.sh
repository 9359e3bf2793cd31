#!/usr/bin/env bash
# Crash loop: UVMS1's uvms_ctrl aborts (SIGABRT) after 30 commands every time it starts
# (UVMS_TEST_CTRL_ABORT_AFTER=UVMS1:30), team_2uvms in lockstep under on_lost: failsafe with
# rejoin; run_scenario.sh --restart-controllers 3 restarts it after 0.5, 1 and 2 s (the
# back-off doubles), names each death at once, and after the 4th ends the run with the verdict
# "crash loop" and exit code 7. Checked: the four deaths and three restarts with their
# back-offs (from the time stamps of the lines), the verdict, exit 7, no process of the run left
# (by pid and by the run's LCM URL), the log reads to its end and holds every command the four
# controllers published (4 x 30 ticks) and SIM_TRUTH without a gap. LCM port 17922.
# Usage: crash_loop.sh SOURCE BUILD TMP
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
setup "$@"
url="udpm://239.255.76.67:17922?ttl=0"
cfg=$(scenario_with crash team_2uvms \
  "sim: {duration_s: 600.0, lockstep: {lost_limit_s: 1.0, on_lost: failsafe, rejoin: true}}")
# Refused without failsafe + rejoin.
"$src/scripts/run_scenario.sh" "$src/config/scenarios/team_2uvms.yaml" --out "$tmp/refused" --build-dir "$build" \
  --restart-controllers 3 > "$tmp/refused.log" 2>&1; refused_rc=$?
echo "with on_lost: abort, --restart-controllers is refused with exit $refused_rc: $(head -c 160 "$tmp/refused.log")"
t_start=$(date +%s.%N)
UVMS_TEST_CTRL_ABORT_AFTER=UVMS1:30 start_run "$run" "$cfg" --lcm-url "$url" --restart-controllers 3 --log-only
wait "$run_pid"; run_rc=$?
t_end=$(date +%s.%N)
echo "run_scenario.sh exited with code $run_rc after $(awk -v a="$t_start" -v b="$t_end" 'BEGIN { printf "%.1f", b - a }') s"
grep -h '^run_scenario.sh: ' "$run.log" | grep -v 'last lines' | head -n 20
fail=0
all_dead "$run" || fail=1
if pgrep -f "$url" > /dev/null; then echo "FAIL: processes on $url left: $(pgrep -af "$url")"; fail=1; fi
"$build/tools/uvms_log2csv" "$run/run.lcm" "$run/csv" > "$tmp/log2csv.log" 2>&1 ||
  { echo "FAIL: uvms_log2csv cannot read the log:"; tail -n 5 "$tmp/log2csv.log"; exit 1; }
/usr/bin/python3 - "$run" "$run.log" "$run_rc" "$refused_rc" "$here" <<'PY' || fail=1
import re, sys
run, run_log, run_rc, refused_rc, here = sys.argv[1:]
sys.path.insert(0, here)
from faults import table, t, log_events
fails = []
def check(ok, text):
    if not ok: fails.append(text)
check(int(refused_rc) == 2, '--restart-controllers with on_lost: abort exited %s, expected 2' % refused_rc)
text = open(run_log).read()
died = [float(e) for e in re.findall(r'uvms_ctrl --vehicle UVMS1 \(pid \d+\) died: killed by signal SIGABRT, at wall time \S+ \(epoch ([0-9.]+)\)', text)]
restarted = [float(e) for e in re.findall(r'restarted uvms_ctrl --vehicle UVMS1 \(pid \d+, log [^)]*\) at epoch ([0-9.]+)', text)]
print('deaths: %d, restarts: %d' % (len(died), len(restarted)))
check(len(died) == 4, '%d deaths of UVMS1\'s controller named, expected 4' % len(died))
check(len(restarted) == 3, '%d restarts, expected 3' % len(restarted))
for n, (d, r) in enumerate(zip(died, restarted)):
    backoff = r - d
    want = 0.5 * 2 ** n
    print('restart %d: %.2f s after the death (back-off %.1f s)' % (n + 1, backoff, want))
    check(want - 0.05 <= backoff < want + 0.6, 'restart %d came %.2f s after the death, back-off %.1f s' % (n + 1, backoff, want))
check(re.search(r'error: uvms_ctrl --vehicle UVMS1 died 4 times \(restarted 3 times, the limit of --restart-controllers 3\): crash loop', text) is not None,
      'no crash-loop verdict')
check(int(run_rc) == 7, 'run_scenario.sh exited %s, expected 7 (crash loop)' % run_rc)
cmds = sorted({int(c['tick']) for c in table(run, 'UVMS1_CMD') if int(c['tick']) >= 0})
print('UVMS1_CMD in the log: %d ticks' % len(cmds))
check(len(cmds) == 120, 'the log holds %d ticks of UVMS1 commands, the four controllers published 120' % len(cmds))
truth = table(run, 'SIM_TRUTH')
times = [t(x) for x in truth]
gap = max(b - a for a, b in zip(times, times[1:]))
print('SIM_TRUTH: %d rows, 0 to %.2f s, largest gap %.3f s' % (len(truth), times[-1], gap))
check(gap < 0.05, 'SIM_TRUTH has a gap of %.3f s' % gap)
n = len(log_events(run + '/run.lcm'))
print('run.lcm: %d whole events' % n)
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
exit $fail
