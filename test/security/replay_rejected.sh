#!/usr/bin/env bash
# A replayed recording (issue 23, item 1; docs/SECURITY.md): while an authenticated lockstep run
# goes on, the genuine, signed UVMS0_CMD, UVMS1_CMD and SIM_TICK of its own first part (copied
# from its run.lcm) are re-published byte for byte. Every one must be dropped as a replay (the
# plant's and each controller's replay counts equal to what was re-published), and the run's
# SIM_TRUTH must be byte-identical to a clean authenticated run. The attacked run also has a
# lossy, slow bus (UVMS_BUS_DROP=0.05, UVMS_BUS_DELAY_MS=4 in every plant and controller): the
# lockstep re-publications (new messages, new sequence numbers) must still recover every loss
# with authentication on, and the delay keeps the run going while the replay is sent.
# Usage: replay_rejected.sh SOURCE BUILD TMP
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
. "$here/lib.sh"
setup "$@"
cfg="$src/config/scenarios/team_2uvms.yaml"
make_key "$tmp/run.key"
dur=20
"$src/scripts/run_scenario.sh" "$cfg" --out "$tmp/clean" --duration $dur --no-video --no-plots \
  --build-dir "$build" --lcm-url "udpm://239.255.76.67:17903?ttl=0" --bus-key "$tmp/run.key" \
  > "$tmp/clean.log" 2>&1 || { echo "FAIL: clean run failed:"; tail -n 20 "$tmp/clean.log"; exit 1; }
u="udpm://239.255.76.67:17904?ttl=0"
UVMS_BUS_DROP=0.05 UVMS_BUS_DELAY_MS=4 "$src/scripts/run_scenario.sh" "$cfg" --out "$tmp/attacked" \
  --duration $dur --no-video --no-plots --build-dir "$build" --lcm-url "$u" --bus-key "$tmp/run.key" \
  > "$tmp/attacked.log" 2>&1 &
run_pid=$!
# Wait for the first part of the run (about 60 of its 200 ticks) in the log, copy it.
for _ in $(seq 1 600); do
  n=$(/usr/bin/python3 "$here/wire.py" "$tmp/attacked/run.lcm" --channel SIM_TICK 2>/dev/null |
      sed -n 's/^SIM_TICK messages=\([0-9]*\).*/\1/p')
  [ "${n:-0}" -ge 60 ] && break
  kill -0 "$run_pid" 2>/dev/null || break
  sleep 0.05
done
cp "$tmp/attacked/run.lcm" "$tmp/recording.lcm"
/usr/bin/python3 "$here/wire.py" "$tmp/recording.lcm" --channel UVMS0_CMD --channel UVMS1_CMD \
  --channel SIM_TICK > "$tmp/recording.txt"
sed 's/^/  recording: /' "$tmp/recording.txt"
"$inject" --lcm-url "$u" --replay "$tmp/recording.lcm" --channel UVMS0_CMD,UVMS1_CMD,SIM_TICK \
  --rate 2000 --duration 30 > "$tmp/replay.log" 2>&1
cat "$tmp/replay.log"
wait "$run_pid"; rc=$?
[ "$rc" -eq 0 ] || { echo "FAIL: attacked run failed ($rc):"; tail -n 20 "$tmp/attacked.log"; exit 1; }
grep -h 'bus checks\|lossy bus: dropped' "$tmp/attacked/logs/"*.log | sed 's/^/  /'
count() { awk -v c="$1" '$1 == c { split($2, m, "="); print m[2] }' "$tmp/recording.txt"; }
n0=$(count UVMS0_CMD); n1=$(count UVMS1_CMD); nt=$(count SIM_TICK)
replayed=$(sent "$tmp/replay.log")
check "replayed every recorded message ($replayed = $n0 + $n1 + $nt, >= 150)" \
  test "$replayed" -eq $((n0 + n1 + nt)) -a "$replayed" -ge 150
# The plant's end line comes after the run: the replay was over by then (the run outlasts it).
last_tick=$(grep -o 'finished at t = [0-9.]* s ([0-9]* ticks)' "$tmp/attacked/logs/plant.log")
echo "  attacked run: $last_tick"
plant_log="$tmp/attacked/logs/plant.log"
check "plant: UVMS0_CMD replay = $n0 replayed" test "$(drops "$plant_log" UVMS0_CMD replay)" = "$n0"
check "plant: UVMS1_CMD replay = $n1 replayed" test "$(drops "$plant_log" UVMS1_CMD replay)" = "$n1"
for v in UVMS0 UVMS1; do
  check "$v: SIM_TICK replay = $nt replayed" test "$(drops "$tmp/attacked/logs/$v.log" SIM_TICK replay)" = "$nt"
done
check "SIM_EVENT reports the replays" grep -q 'BUS_AUTH_DROP.*UVMS[01]_CMD: .*replay' "$tmp/attacked/csv/SIM_EVENT.csv"
check "the lossy bus dropped datagrams in every plant and controller" \
  test "$(grep -h 'lossy bus: dropped [1-9]' "$tmp/attacked/logs/"*.log | wc -l)" -eq 3
check "replayed and lossy run's SIM_TRUTH byte-identical to the clean run's" same_truth "$tmp/clean" "$tmp/attacked"
[ "$failed" -eq 0 ] || { echo "FAIL: $failed check(s)"; exit 1; }
echo "PASS"
