#!/usr/bin/env bash
# Closed loop through the real processes, in lockstep: config/scenarios/single_vehicle.yaml with
# a vehicle or an arm other than the shipped ones (test/scenario/configs/CONFIG.yaml: the
# 6-thruster BlueROV2 standard frame, or a 5-joint arm), the leader's goal set to the end
# effector's start pose, so that it holds station for 30 s in the paper's current (0.42 m/s at
# its peak). Judged on the controller's end-effector pose (<V>_CTRL x_object) over [10, 30] s
# (after the start transient): RMS position error < 0.3 m, RMS error of each Euler angle
# < 1.0 rad, largest position error < 0.5 m; no collision, no command refused.
# Why so wide: a single free vehicle is a known weak case of this controller (docs/CONTROL.md,
# "Known limitations": the law was designed for a team holding an object). The shipped models
# in this very run (station_heavy) give 0.16 m RMS / 0.22 m max and 0.30, 0.34, 0.45 rad RMS
# (roll, pitch, yaw); the bounds are about twice that. What they catch: a vehicle whose commands
# are refused or whose allocation loses its authority drifts with the current (0.3 m/s for 20 s
# is 6 m), and one that goes unstable leaves within seconds.
# Usage: station_keeping.sh SOURCE BUILD TMP CONFIG
set -u
src="$1"; build="$2"; tmp="$3"; config="$4"
rm -rf "$tmp"; mkdir -p "$tmp"
"$src/scripts/run_scenario.sh" "$src/test/scenario/configs/$config.yaml" --out "$tmp/run" --no-video \
  --build-dir "$build" > "$tmp/run.log" 2>&1 || { echo "FAIL: run failed:"; tail -n 20 "$tmp/run.log"; exit 1; }
# The command counts the plant checked: no command refused.
if grep -h "_CMD: field" "$tmp/run/logs/"*.log; then echo "FAIL: commands refused"; exit 1; fi
exec /usr/bin/python3 - "$tmp/run" "$src/test/scenario/configs/$config.yaml" <<'PY'
import csv, json, math, sys
run = sys.argv[1]
cfg = json.load(open(run + '/config.json'))
goal = cfg['vehicles'][0]['mission']
gp, gr = goal['goal_position_m'], goal['goal_rpy_rad']
rows = list(csv.DictReader(open(run + '/csv/UVMS0_CTRL.csv')))
t_end = float(rows[-1]['utime']) * 1e-6
p2 = 0.0
r2 = [0.0, 0.0, 0.0]
wp = 0.0
n = 0
for r in rows:
    if float(r['utime']) * 1e-6 < 10.0: continue
    x = [float(r['x_object_%d' % j]) for j in range(6)]
    p = math.dist(x[:3], gp)
    p2 += p * p
    wp = max(wp, p)
    for j in range(3): r2[j] += math.remainder(x[3 + j] - gr[j], 2 * math.pi) ** 2
    n += 1
s = json.load(open(run + '/summary.json'))
fails = []
if n < 150:
    print('FAIL: only %d ticks after 10 s' % n); sys.exit(1)
rms_p = math.sqrt(p2 / n)
rms_r = [math.sqrt(v / n) for v in r2]
print('%s: %d ticks over [10, %.0f] s: position RMS %.4f m, max %.4f m; roll, pitch, yaw RMS '
      '%.4f, %.4f, %.4f rad; collisions %d'
      % (cfg.get('name'), n, t_end, rms_p, wp, rms_r[0], rms_r[1], rms_r[2], s['collisions']))
if rms_p >= 0.3: fails.append('position RMS %.4f m >= 0.3 m' % rms_p)
if wp >= 0.5: fails.append('largest position error %.4f m >= 0.5 m' % wp)
for j, name in enumerate(('roll', 'pitch', 'yaw')):
    if rms_r[j] >= 1.0: fails.append('%s RMS %.4f rad >= 1.0 rad' % (name, rms_r[j]))
if s['collisions'] != 0: fails.append('%d collisions' % s['collisions'])
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
