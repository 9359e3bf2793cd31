#!/usr/bin/env bash
# The tools read logs with and without authentication trailers (issue 23, item 1): an
# authenticated run (every recorded message signed, as it was on the wire) and the same run
# without authentication give the same exports: every CSV of uvms_log2csv identical, the same
# plots (uvms_plots.py), the same summary figures (uvms_summary.py), and the recorded commands
# of either log played back by the plant (uvms_plant --commands-from, common/replay) or by
# uvms_cmd_player --bus-key to an authenticated plant give the run's SIM_TRUTH again.
# Usage: tools_read_signed_logs.sh SOURCE BUILD TMP
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
. "$here/lib.sh"
setup "$@"
cfg="$src/config/scenarios/team_2uvms.yaml"
for r in signed:17915 plain:17916; do
  name=${r%%:*} port=${r##*:}
  key=(); [ "$name" = signed ] && key=(--bus-key new)
  "$src/scripts/run_scenario.sh" "$cfg" --out "$tmp/$name" --duration 5 --no-video --build-dir "$build" \
    --lcm-url "udpm://239.255.76.67:$port?ttl=0" "${key[@]}" > "$tmp/$name.log" 2>&1 ||
    { echo "FAIL: run $name failed:"; tail -n 20 "$tmp/$name.log"; exit 1; }
done
/usr/bin/python3 "$here/wire.py" "$tmp/signed/run.lcm" > "$tmp/signed_wire.txt"
/usr/bin/python3 "$here/wire.py" "$tmp/plain/run.lcm" > "$tmp/plain_wire.txt"
signed=$(awk '{ split($2, m, "="); split($3, s, "="); n += m[2]; k += s[2] } END { print k "/" n }' "$tmp/signed_wire.txt")
plain=$(awk '{ split($3, s, "="); k += s[2] } END { print k + 0 }' "$tmp/plain_wire.txt")
check "signed log: every message signed ($signed)" awk -v f="$signed" 'BEGIN { split(f, a, "/"); exit !(a[1] == a[2] && a[1] > 500) }'
check "plain log: no message signed ($plain)" test "$plain" -eq 0
check "SIM_TRUTH payloads identical (trailers removed)" \
  cmp -s <(awk '$1 == "SIM_TRUTH" {print $2, $4}' "$tmp/signed_wire.txt") <(awk '$1 == "SIM_TRUTH" {print $2, $4}' "$tmp/plain_wire.txt")
# Every CSV the same once the repeated rows of re-published messages are left out (on a busy
# machine a lockstep tick may be re-published, with its sensors, in one run and not the other).
n=$(ls "$tmp/signed/csv" | wc -l) same=0
for f in "$tmp/signed/csv/"*.csv; do
  cmp -s <(awk '!seen[$0]++' "$f") <(awk '!seen[$0]++' "$tmp/plain/csv/$(basename "$f")") && same=$((same + 1))
done
check "uvms_log2csv: all $n CSVs identical ($same; repeated rows left out)" test "$same" -eq "$n" -a "$n" -ge 12
p1=$(ls "$tmp/signed/plots" 2>/dev/null | wc -l); p2=$(ls "$tmp/plain/plots" 2>/dev/null | wc -l)
check "uvms_plots.py: $p1 plots from each" test "$p1" -ge 3 -a "$p1" -eq "$p2"
fig() { /usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(s['final_object_position_error_m'], s['final_object_orientation_error_rad'], s['collisions'], s['truth_samples'])" "$1"; }
check "uvms_summary.py: same figures ($(fig "$tmp/plain/summary.json"))" test "$(fig "$tmp/signed/summary.json")" = "$(fig "$tmp/plain/summary.json")"
# common/replay: the plant plays either log's commands without controllers. It publishes the
# whole 5 s in a few tens of milliseconds and waits for nobody, so on a loaded machine the
# logger's socket can overflow and lose messages: a replay whose log holds fewer SIM_TRUTH
# rows than the run is repeated (at most 3 times); a wrong decoding has every row and fails.
# The run's own rows are compared without repeats (a tick re-published on a busy machine
# repeats its SIM_TRUTH row in the run's log; the replay re-publishes nothing).
for name in signed plain; do
  u="udpm://239.255.76.67:17917?ttl=0"
  awk '!seen[$0]++' "$tmp/$name/csv/SIM_TRUTH.csv" > "$tmp/run_truth_$name.csv"
  want=$(wc -l < "$tmp/run_truth_$name.csv")
  for attempt in 1 2 3; do
    rm -rf "$tmp/replay_$name" "$tmp/replay_$name.lcm"
    "$build/tools/uvms_logger" --lcm-url "$u" "$tmp/replay_$name.lcm" > "$tmp/replay_logger_$name.log" 2>&1 &
    lp=$!
    for _ in $(seq 1 100); do grep -q "recording" "$tmp/replay_logger_$name.log" && break; sleep 0.05; done
    "$build/plant_sim/uvms_plant" --config "$cfg" --commands-from "$tmp/$name/run.lcm" --duration 5 \
      --lcm-url "$u" --world-out '' > "$tmp/replay_plant_$name.log" 2>&1
    rc=$?
    stop_logger "$lp" "$tmp/replay_$name.lcm"
    "$build/tools/uvms_log2csv" "$tmp/replay_$name.lcm" "$tmp/replay_$name" > /dev/null 2>&1
    got=$(wc -l < "$tmp/replay_$name/SIM_TRUTH.csv" 2>/dev/null || echo 0)
    [ "$got" -lt "$want" ] && [ "$rc" -eq 0 ] || break
    echo "  replay of the $name log: the logger kept $got of $want SIM_TRUTH rows (lost on a busy machine), again"
  done
  check "--commands-from the $name log (exit $rc): SIM_TRUTH as in the run" \
    cmp -s "$tmp/replay_$name/SIM_TRUTH.csv" "$tmp/run_truth_$name.csv"
  grep -h 'command(s) missing' "$tmp/replay_plant_$name.log" | sed 's/^/  /'
done
# uvms_cmd_player signs each <V>_CMD as V's controller: an authenticated plant takes them all and
# the run is the recorded one again (its lockstep clients, one per vehicle, each hear every tick).
u="udpm://239.255.76.67:17918?ttl=0"
"$build/tools/uvms_logger" --lcm-url "$u" "$tmp/player.lcm" > "$tmp/player_logger.log" 2>&1 &
lp=$!
for _ in $(seq 1 100); do grep -q "recording" "$tmp/player_logger.log" && break; sleep 0.05; done
"$build/tools/uvms_cmd_player" --vehicles UVMS0,UVMS1 --log "$tmp/signed/run.lcm" --lcm-url "$u" \
  --bus-key "$tmp/signed/bus.key" > "$tmp/player.log" 2>&1 &
pp=$!
"$build/plant_sim/uvms_plant" --config "$cfg" --duration 5 --lcm-url "$u" --world-out '' \
  --bus-key "$tmp/signed/bus.key" > "$tmp/player_plant.log" 2>&1
prc=$?
wait "$pp"; crc=$?
stop_logger "$lp" "$tmp/player.lcm"
grep -h 'bus checks' "$tmp/player.log" "$tmp/player_plant.log" | sed 's/^/  /'
"$build/tools/uvms_log2csv" "$tmp/player.lcm" "$tmp/player_csv" > /dev/null 2>&1
check "uvms_cmd_player --bus-key (exit $crc) and the plant (exit $prc): SIM_TRUTH as in the run" \
  cmp -s <(awk '!seen[$0]++' "$tmp/player_csv/SIM_TRUTH.csv") "$tmp/run_truth_signed.csv"
check "uvms_cmd_player and the plant dropped nothing" \
  test "$(grep -h 'bus checks' "$tmp/player.log" "$tmp/player_plant.log" | grep -c 'dropped 0$')" -eq 2
[ "$failed" -eq 0 ] || { echo "FAIL: $failed check(s)"; exit 1; }
echo "PASS"
