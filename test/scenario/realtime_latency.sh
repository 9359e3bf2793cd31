#!/usr/bin/env bash
# Real time at speed 1 through the real processes (plant paced by the wall clock, one
# controller per vehicle, lcm-logger): the run completes without FAILSAFE/VEHICLE_LOST events,
# and the latency from each SIM_TICK to the last <V>_CMD answering it (the receive timestamps
# lcm-logger wrote into run.lcm, one clock) is reported; the median must be under 5 ms (issue
# #5). This is the issue's functional requirement for real-time mode, checked with a wide
# margin (on loopback a round trip is ~0.1 ms), not a benchmark.
# Usage: realtime_latency.sh SOURCE BUILD TMP
set -u
src="$1"; build="$2"; tmp="$3"
rm -rf "$tmp"; mkdir -p "$tmp"
"$src/scripts/run_scenario.sh" "$src/config/scenarios/team_2uvms.yaml" --out "$tmp/run" --realtime \
  --duration 5 --no-video --build-dir "$build" > "$tmp/run.log" 2>&1 \
  || { echo "FAIL: real-time run failed:"; tail -n 20 "$tmp/run.log"; exit 1; }
exec /usr/bin/python3 - "$tmp/run/run.lcm" "$tmp/run/summary.json" <<'PY'
import json, struct, sys
log, summ = sys.argv[1], sys.argv[2]
data = open(log, 'rb').read()
ticks, cmds, off = {}, {}, 0
while off + 28 <= len(data):
    sync, _ev, ts, clen, dlen = struct.unpack_from('>IqqII', data, off)
    if sync != 0xEDA1DA01: print('FAIL: bad sync word at byte %d of %s' % (off, log)); sys.exit(1)
    off += 28
    ch = data[off:off + clen].decode(); off += clen
    body = data[off:off + dlen]; off += dlen
    if ch == 'SIM_TICK':
        _fp, _ut, tick = struct.unpack_from('>qqq', body, 0)
        ticks.setdefault(tick, ts)          # first publication
    elif ch.endswith('_CMD'):
        _fp, _ut, tick = struct.unpack_from('>qqq', body, 0)
        cmds.setdefault(tick, {})[ch] = ts
vehicles = json.load(open(summ))['vehicles']
lat = []
for k, t0 in ticks.items():
    c = cmds.get(k, {})
    if len(c) == len(vehicles): lat.append((max(c.values()) - t0) / 1000.0)
if len(lat) < 40: print('FAIL: only %d ticks answered by all %d controllers' % (len(lat), len(vehicles))); sys.exit(1)
lat.sort()
med, p99 = lat[len(lat) // 2], lat[min(len(lat) - 1, int(0.99 * len(lat)))]
ev = json.load(open(summ)).get('events', {})
print('%d ticks: tick -> last command latency median %.3f ms, p99 %.3f ms, max %.3f ms; events %s'
      % (len(lat), med, p99, lat[-1], ev))
bad = [e for e in ev if 'FAILSAFE' in e or 'LOST' in e]
if bad: print('FAIL: events', bad); sys.exit(1)
sys.exit(0 if med < 5.0 else 1)
PY
