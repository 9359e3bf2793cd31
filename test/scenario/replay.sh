#!/usr/bin/env bash
# Replay with the real lcm-logplayer: a recorded run's sensor channels for one follower
# (SIM_TICK, <V>_NAV, <V>_FT, <V>_JOINTS) are played into a fresh uvms_ctrl; its <V>_CMD must
# equal the recorded ones bit for bit (the controller is a deterministic function of its
# messages). Usage: replay.sh SOURCE BUILD TMP
set -u
src="$1"; build="$2"; tmp="$3"
rm -rf "$tmp"; mkdir -p "$tmp"
cfg="$src/config/scenarios/team_2uvms.yaml"
v=UVMS1
"$src/scripts/run_scenario.sh" "$cfg" --out "$tmp/rec" --duration 8 --no-video --build-dir "$build" \
  > "$tmp/rec.log" 2>&1 || { echo "FAIL: recording run failed:"; tail -n 20 "$tmp/rec.log"; exit 1; }
port=$(( 20000 + ( $(printf '%s' "$tmp$$" | cksum | cut -d' ' -f1) % 20000 ) ))
url="udpm://239.255.76.67:${port}?ttl=0"
lcm-logger --lcm-url="$url" -q -f "$tmp/replay.lcm" -c "${v}_CMD" > "$tmp/logger.log" 2>&1 &
logger=$!
"$build/vehicle_ctrl/uvms_ctrl" --config "$cfg" --vehicle "$v" --lcm-url "$url" --idle-timeout 20 \
  > "$tmp/ctrl.log" 2>&1 &
ctrl=$!
sleep 0.5
lcm-logplayer -s 1 -l "$url" -e "^(SIM_TICK|${v}_NAV|${v}_FT|${v}_JOINTS)\$" "$tmp/rec/run.lcm" \
  > "$tmp/player.log" 2>&1
wait "$ctrl"; rc=$?
sleep 0.3; kill -INT "$logger"; wait "$logger" 2>/dev/null
[ "$rc" -eq 0 ] || { echo "FAIL: replayed uvms_ctrl exited $rc:"; tail -n 10 "$tmp/ctrl.log"; exit 1; }
"$build/tools/uvms_log2csv" "$tmp/replay.lcm" "$tmp/replay_csv" > /dev/null || { echo "FAIL: log2csv"; exit 1; }
/usr/bin/python3 - "$tmp/rec/csv/${v}_CMD.csv" "$tmp/replay_csv/${v}_CMD.csv" <<'PY'
import csv, sys
def cmds(path):
    out = {}
    with open(path) as f:
        r = csv.DictReader(f)
        for row in r:
            t = int(row["tick"])
            if t >= 0 and t not in out:
                out[t] = {k: v for k, v in row.items() if k != "utime" or True}
    return out
rec, rep = cmds(sys.argv[1]), cmds(sys.argv[2])
if len(rec) < 70:
    sys.exit(f"FAIL: only {len(rec)} recorded commands")
missing = [t for t in rec if t not in rep]
if missing:
    sys.exit(f"FAIL: {len(missing)} of {len(rec)} ticks not answered in the replay (first {missing[:5]})")
diff = [t for t in rec if rec[t] != rep[t]]
if diff:
    t = diff[0]
    bad = [k for k in rec[t] if rec[t][k] != rep[t][k]]
    sys.exit(f"FAIL: {len(diff)} commands differ; tick {t}: {bad[:4]} {[rec[t][k] for k in bad[:2]]} vs {[rep[t][k] for k in bad[:2]]}")
print(f"replayed {len(rec)} commands of {sys.argv[1].split('/')[-1]}: identical to the bit (%.17g CSV)")
PY
