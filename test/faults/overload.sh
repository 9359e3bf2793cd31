#!/usr/bin/env bash
# Overload in real time: team_16uvms (16 UVMSs, 16 uvms_ctrl) in real time for 15 s of
# simulated time at speed 1 and at speed 40 (far beyond these 2 cores: the path where the stack
# cannot keep real time; speed 10 was kept up once the 2.5 ms step made the plant faster), everything on 2 cores (taskset; the machine's first two CPUs) next to
# 2 busy loops (one per core, started here, killed in a trap). Checked, for each speed:
#   - deadline misses are counted: summary.json deadline_misses (the plant's REALTIME_REPORT)
#     with 150 ticks, physics_late_ticks and commands_late of each of the 16 vehicles, and the
#     controllers' skipped ticks; the plant's end line gives the same;
#   - the failsafe does not trigger: no FAILSAFE, VEHICLE_LOST or PLANT_LOST event, every
#     controller ends with the end tick (exit 0);
#   - the plant says "cannot keep real time: achieved X" exactly once when its slowest 3 s window
#     (or the whole run) was below 0.9 x the speed, never otherwise, with a REALTIME_OVERRUN
#     event each time it says so; at speed 40 it must have said so.
# Prints the achieved speed and the miss counts (docs/RELIABILITY.md). LCM ports 17926, 17927.
# Usage: overload.sh SOURCE BUILD TMP
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
setup "$@"
cpus=$(taskset -pc $$ | awk -F': ' '{print $2}')
two=$(/usr/bin/python3 -c 'import os; c = sorted(os.sched_getaffinity(0)); print(",".join(map(str, c[:2])))')
busy=()
cleanup() { for p in "${busy[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT
for c in ${two//,/ }; do
  taskset -c "$c" /bin/sh -c 'while :; do :; done' &
  busy+=($!)
done
fail=0 port=17926
for speed in 1 40; do
run="$tmp/speed$speed"
echo "== 2 cores ($two of $cpus), busy loops: ${busy[*]}; speed $speed"
t0=$(date +%s.%N)
taskset -c "$two" "$src/scripts/run_scenario.sh" "$src/config/scenarios/team_16uvms.yaml" --out "$run" \
  --no-video --no-plots --build-dir "$build" --realtime --speed "$speed" --duration 15 \
  --lcm-url "udpm://239.255.76.67:$port?ttl=0" > "$run.log" 2>&1
rc=$?
port=$((port + 1))
wall=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
echo "run_scenario.sh exited $rc after $wall s"
grep -h 'cannot keep real time\|deadline misses\|finished at' "$run/logs/plant.log" | sed 's/^/  /'
[ "$rc" -eq 0 ] || { echo "FAIL: run_scenario.sh exited $rc"; tail -n 30 "$run.log"; fail=1; continue; }
/usr/bin/python3 - "$run" "$speed" <<'PY' || fail=1
import glob, json, re, sys
run, speed = sys.argv[1], float(sys.argv[2])
fails = []
def check(ok, text):
    if not ok: fails.append(text)
s = json.load(open(run + '/summary.json'))
d = s.get('deadline_misses')
check(d is not None, 'summary.json has no deadline_misses')
if d is None:
    print('FAIL: summary.json has no deadline_misses'); sys.exit(1)
print('summary.json deadline_misses: ' + json.dumps(d)[:400])
check(d['ticks'] == 150, '%s ticks, expected 150' % d['ticks'])
check(0 <= d['physics_late_ticks'] <= d['ticks'], 'physics_late_ticks %s' % d['physics_late_ticks'])
check(len(d['commands_late']) == 16 and sum(d['commands_late'].values()) == d['commands_late_total'],
      'commands_late: %s' % d['commands_late'])
check(len(d['controller_skipped_ticks']) == 16 and all(v is not None for v in d['controller_skipped_ticks'].values()),
      'controller_skipped_ticks: %s' % d['controller_skipped_ticks'])
ev = s['events']
for code in ('FAILSAFE', 'VEHICLE_LOST', 'PLANT_LOST', 'CONTROLLER_FAULT'):
    check(ev.get(code, 0) == 0, '%d %s event(s) in an overloaded run where everyone is alive' % (ev.get(code, 0), code))
ends = [f for f in glob.glob(run + '/logs/UVMS*.log') if re.search(r': end of run after', open(f).read())]
check(len(ends) == 16, '%d of 16 controllers ended with the end tick' % len(ends))
plant = open(run + '/logs/plant.log').read()
said = len(re.findall(r'uvms_plant: cannot keep real time: achieved [0-9.]+x over ', plant))
slow = (d['slowest_window_speed'] is not None and d['slowest_window_speed'] < 0.9 * speed) or \
    d['achieved_speed'] < 0.9 * speed
print('achieved %.3fx of %.1fx, slowest 3 s window %s; physics late %d of %d ticks; commands late %d (max %d per vehicle); '
      'controllers skipped %d ticks; "cannot keep real time" said %d time(s)'
      % (d['achieved_speed'], speed, d['slowest_window_speed'], d['physics_late_ticks'], d['ticks'],
         d['commands_late_total'], max(d['commands_late'].values()), sum(d['controller_skipped_ticks'].values()), said))
check(said == (1 if slow else 0), '"cannot keep real time" said %d times, the slowest window was %s (expected %d)'
      % (said, d['slowest_window_speed'], 1 if slow else 0))
check(ev.get('REALTIME_OVERRUN', 0) == said, '%d REALTIME_OVERRUN events, said %d times' % (ev.get('REALTIME_OVERRUN', 0), said))
check(d['cannot_keep_real_time'] == (said == 1), 'summary cannot_keep_real_time %s' % d['cannot_keep_real_time'])
if slow:
    check(d['physics_late_ticks'] > 0, 'slower than real time with no physics deadline miss')
if speed >= 40:
    check(slow, '16 UVMSs at %.0fx next to 2 busy loops on 2 cores kept up (%.2fx): the overload path was not tried' % (speed, d['achieved_speed']))
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
done
cleanup; busy=()
exit $fail
