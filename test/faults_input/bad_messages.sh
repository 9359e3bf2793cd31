#!/usr/bin/env bash
# Invalid messages on the bus during a lockstep run, through the real processes: a third process
# (uvms_inject_bad) publishes NaN, infinite and wrong-length messages on UVMS1_CMD (into the
# plant), on UVMS2_NAV, UVMS2_FT, UVMS2_JOINTS (into UVMS2's controller) and on SIM_TICK (into
# every controller). Checks against a clean run of the same scenario:
#  - the plant rejects every bad command with a SIM_EVENT CMD_REJECTED naming the channel and
#    the field, truth_t.rejected_cmd_count counts them;
#  - each controller ignores every bad message it hears (rejected_msg_count in <V>_CTRL equals
#    what was sent to it) and logs a warning naming the channel;
#  - nothing crashes, SIM_TRUTH is finite, and the run is identical to the clean one (SIM_TRUTH,
#    UVMS2_CMD and UVMS2_CTRL value for value, but for the rejection counters): no bad value
#    reached the physics or a controller.
# Usage: bad_messages.sh SOURCE BUILD TMP [SCENARIO [DURATION]]
set -u
src="$1"; build="$2"; tmp="$3"; scenario="${4:-paper_4uvms}"; duration="${5:-20}"
url="udpm://239.255.76.67:17831?ttl=0"
rm -rf "$tmp"; mkdir -p "$tmp"
config="$src/config/scenarios/$scenario.yaml"
run() {  # NAME: one run of the scenario into $tmp/NAME
  "$src/scripts/run_scenario.sh" "$config" --out "$tmp/$1" --no-video --duration "$duration" \
    --lcm-url "$url" --build-dir "$build" > "$tmp/$1.log" 2>&1 ||
    { echo "FAIL: run $1 failed:"; tail -n 20 "$tmp/$1.log"; exit 1; }
}
run clean
"$build/test/faults_input/uvms_inject_bad" --lcm-url "$url" --cmd UVMS1 --nav UVMS2 --ft UVMS2 \
  --joints UVMS2 --tick --from 20 --every 10 --count 8 > "$tmp/injected.txt" 2> "$tmp/inject.log" &
inject_pid=$!
sleep 0.3
run injected
wait "$inject_pid"; rc=$?
[ "$rc" -eq 0 ] || { echo "FAIL: uvms_inject_bad exited $rc: $(cat "$tmp/inject.log")"; exit 1; }
exec /usr/bin/python3 - "$tmp" <<'PY'
import csv, math, os, sys
tmp = sys.argv[1]
sent = dict((k, int(v)) for k, v in (l.split() for l in open(tmp + '/injected.txt')))
def rows(run, ch):
    return list(csv.DictReader(open(f'{tmp}/{run}/csv/{ch}.csv')))
def number(x):
    try: return float(x)
    except ValueError: return 0.0  # a name column, or an empty cell (a hello's arrays)
fails = []
print('injected: ' + ', '.join(f'{k} {v}' for k, v in sorted(sent.items())))
for k in ('cmd', 'nav', 'ft', 'joints', 'tick'):
    if sent.get(k, 0) < 1: fails.append(f'no bad {k} message was sent')
# The plant: one CMD_REJECTED per bad command, naming the channel and a field.
ev = [e for e in rows('injected', 'SIM_EVENT') if e['code'] == 'CMD_REJECTED']
bad_text = [e['text'] for e in ev if not e['text'].startswith("UVMS1_CMD: field '")]
truth = rows('injected', 'SIM_TRUTH')
print(f'plant: {len(ev)} CMD_REJECTED events, rejected_cmd_count {truth[-1]["rejected_cmd_count"]}; '
      f'e.g. {ev[0]["text"] if ev else "-"}')
if len(ev) != sent['cmd']: fails.append(f'{len(ev)} CMD_REJECTED events for {sent["cmd"]} bad commands')
if int(truth[-1]['rejected_cmd_count']) != sent['cmd']: fails.append('rejected_cmd_count != bad commands')
if bad_text: fails.append(f'events that do not name UVMS1_CMD and a field: {bad_text[:3]}')
# The controllers: every bad message ignored and counted.
vehicles = sorted(f[:-9] for f in os.listdir(tmp + '/injected/csv') if f.endswith('_CTRL.csv'))
for v in vehicles:
    want = sent['tick'] + (sent['nav'] + sent['ft'] + sent['joints'] if v == 'UVMS2' else 0)
    got = int(rows('injected', v + '_CTRL')[-1]['rejected_msg_count'])
    print(f'{v}: rejected_msg_count {got} (sent to it: {want})')
    if got != want: fails.append(f'{v}: rejected_msg_count {got}, expected {want}')
log = open(tmp + '/injected/logs/UVMS2.log').read()
for ch in ('UVMS2_NAV', 'UVMS2_FT', 'UVMS2_JOINTS', 'SIM_TICK'):
    if f"warning: {ch}: field '" not in log: fails.append(f'UVMS2 log has no warning naming {ch}')
# No NaN reached the physics or a command; the run is the clean run.
nonfinite = sum(1 for r in truth for x in r.values() if not math.isfinite(number(x)))
if nonfinite: fails.append(f'{nonfinite} non-finite SIM_TRUTH values')
cmd2 = rows('injected', 'UVMS2_CMD')
if any(not math.isfinite(number(r[k])) for r in cmd2 for k in r if k.startswith('thrust')):
    fails.append('UVMS2 published a non-finite thrust')
# Identical but for the plant's own count of what it rejected.
for ch in ('SIM_TRUTH', 'UVMS2_CMD', 'UVMS2_CTRL'):
    counters = ('rejected_cmd_count', 'rejected_msg_count')
    # Commands: one per tick (hellos before the first tick and re-publications depend on timing).
    a, b = ([{k: v for k, v in r.items() if k not in counters} for r in
             ({r['tick']: r for r in reversed(rows(run, ch)) if int(r['tick']) >= 0}.values()
              if ch.endswith('_CMD') else rows(run, ch))] for run in ('clean', 'injected'))
    diff = sorted({k for x, y in zip(a, b) for k in x if x[k] != y.get(k)})
    same = len(a) == len(b) and not diff
    print(f'{ch}: {"identical to" if same else "DIFFERS from"} the clean run ({len(a)} rows, '
          f'every column but {"/".join(counters)}){": " + ", ".join(diff[:5]) if diff else ""}')
    if not same: fails.append(f'{ch} differs from the clean run')
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
