#!/usr/bin/env bash
# Onboard navigation in real time (team_2uvms_onboard, --realtime --speed 4, 40 s of simulated
# time, about 10 s of wall time): every uvms_nav publishes a <V>_NAV for at least 95% of the
# ticks (in real time a tick whose raw messages are late is taken with what has arrived), every
# controller steps at least 95% of the ticks, no collision, and the navigation stays within
# 0.5 m of the truth (its typical error is 0.1 m; a broken fusion drifts by metres).
# Usage: realtime_onboard.sh SOURCE BUILD TMP
set -u
src="$1"; build="$2"; tmp="$3"
rm -rf "$tmp"; mkdir -p "$tmp"
"$src/scripts/run_scenario.sh" "$src/config/scenarios/team_2uvms_onboard.yaml" --out "$tmp/run" \
  --no-video --realtime --speed 4 --duration 40 --build-dir "$build" > "$tmp/run.log" 2>&1 ||
  { echo "FAIL: run failed:"; tail -n 20 "$tmp/run.log"; exit 1; }
grep -h "end of run" "$tmp/run/logs/"*.log
exec /usr/bin/python3 - "$tmp/run" <<'PY'
import csv, json, sys
run = sys.argv[1]
s = json.load(open(run + '/summary.json'))
ticks = len(list(csv.DictReader(open(run + '/csv/SIM_TICK.csv'))))
fails = []
for v in s['vehicles']:
    nav = {r['utime'] for r in csv.DictReader(open('%s/csv/%s_NAV.csv' % (run, v)))}
    ctrl = {r['utime'] for r in csv.DictReader(open('%s/csv/%s_CTRL.csv' % (run, v)))}
    err = s['navigation']['per_vehicle'][v]['position_error_max_m']
    print('%s: NAV at %d, steps at %d of %d ticks; navigation error max %.3f m' % (v, len(nav), len(ctrl), ticks, err))
    if len(nav) < 0.95 * ticks: fails.append('%s: NAV at only %d of %d ticks' % (v, len(nav), ticks))
    if len(ctrl) < 0.95 * ticks: fails.append('%s: the controller stepped only %d of %d ticks' % (v, len(ctrl), ticks))
    if err > 0.5: fails.append('%s: navigation error %.3f m > 0.5 m' % (v, err))
print('real-time factor %.2f, %d collisions' % (s['real_time_factor'], s['collisions']))
if s['collisions'] != 0: fails.append('%d collisions' % s['collisions'])
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
