#!/usr/bin/env bash
# Forgers on the same host (issue 23, item 1; docs/SECURITY.md): during an authenticated lockstep
# run four intruders answer each of the first 31 SIM_TICKs: a forged UVMS1_CMD signed with a wrong key,
# a forged end tick (SIM_TICK, end = true) signed with a wrong key as the plant, a forged
# UVMS0_CMD without a trailer, and a UVMS1_CMD signed with the run's key but as UVMS0's
# controller (a key holder claiming a channel that is not its own). Every forged message must be
# dropped and counted with its reason (the plant's and each controller's "bus checks:" line equal
# to what the intruders sent: they answer ticks 0-30 of 50, so that every forgery reaches a
# receiver still running), reported on SIM_EVENT (BUS_AUTH_DROP, rate limited), recorded by
# the logger as it was on the wire, and the run's SIM_TRUTH must be byte-identical to a clean
# authenticated run. Control: without authentication the same forged commands, for both
# vehicles at once (the pair completes a tick before the controllers, which compute, answer:
# a forged UVMS1_CMD alone wins a tick only if it falls between the controllers' answers, a race
# it can lose at every tick), change the run (so the comparison can fail).
# Usage: forged_same_host.sh SOURCE BUILD TMP
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
. "$here/lib.sh"
setup "$@"
cfg="$src/config/scenarios/team_2uvms.yaml"
make_key "$tmp/run.key"; make_key "$tmp/wrong.key"
url() { echo "udpm://239.255.76.67:$1?ttl=0"; }
run() {  # run NAME PORT [run_scenario options]
  local name="$1" port="$2"; shift 2
  "$src/scripts/run_scenario.sh" "$cfg" --out "$tmp/$name" --duration 5 --no-video --no-plots \
    --build-dir "$build" --lcm-url "$(url "$port")" "$@" > "$tmp/$name.log" 2>&1 ||
    { echo "FAIL: run $name failed:"; tail -n 20 "$tmp/$name.log"; exit 1; }
}

# A: clean, authenticated.
run clean 17900 --bus-key "$tmp/run.key"
# B: authenticated, under attack.
u=$(url 17901)
start_intruder "$tmp/i_cmd_wrong_key.log" "$inject" --lcm-url "$u" --forge-cmd UVMS1 --key "$tmp/wrong.key" --as ctrl:UVMS1 --duration 20 --last-tick 30
start_intruder "$tmp/i_tick_wrong_key.log" "$inject" --lcm-url "$u" --forge-tick --key "$tmp/wrong.key" --as plant --duration 20 --last-tick 30
start_intruder "$tmp/i_cmd_no_key.log" "$inject" --lcm-url "$u" --forge-cmd UVMS0 --duration 20 --last-tick 30
start_intruder "$tmp/i_cmd_wrong_sender.log" "$inject" --lcm-url "$u" --forge-cmd UVMS1 --key "$tmp/run.key" --as ctrl:UVMS0 --duration 20 --last-tick 30
wait_listening "$tmp/i_cmd_wrong_key.log" "$tmp/i_tick_wrong_key.log" "$tmp/i_cmd_no_key.log" \
  "$tmp/i_cmd_wrong_sender.log"  # the intruders listen before the plant starts
run attacked 17901 --bus-key "$tmp/run.key"
wait_intruders
n_cmd_wrong=$(sent "$tmp/i_cmd_wrong_key.log"); n_tick=$(sent "$tmp/i_tick_wrong_key.log")
n_cmd_nokey=$(sent "$tmp/i_cmd_no_key.log"); n_sender=$(sent "$tmp/i_cmd_wrong_sender.log")
echo "intruders sent: UVMS1_CMD wrong key $n_cmd_wrong, SIM_TICK wrong key $n_tick, UVMS0_CMD no key $n_cmd_nokey, UVMS1_CMD as ctrl:UVMS0 $n_sender"
grep -h 'bus checks' "$tmp/attacked/logs/"*.log | sed 's/^/  /'
plant_log="$tmp/attacked/logs/plant.log"
check "intruders answered ticks 0-30 (31 forgeries each)" \
  test "${n_cmd_wrong:-0}" -eq 31 -a "${n_tick:-0}" -eq 31 -a "${n_cmd_nokey:-0}" -eq 31 -a "${n_sender:-0}" -eq 31
check "plant: UVMS1_CMD bad_mac = $(drops "$plant_log" UVMS1_CMD bad_mac) of $n_cmd_wrong sent" dropped_all "$(drops "$plant_log" UVMS1_CMD bad_mac)" "$n_cmd_wrong"
check "plant: UVMS0_CMD no_trailer = $(drops "$plant_log" UVMS0_CMD no_trailer) of $n_cmd_nokey sent" dropped_all "$(drops "$plant_log" UVMS0_CMD no_trailer)" "$n_cmd_nokey"
check "plant: UVMS1_CMD wrong_sender = $(drops "$plant_log" UVMS1_CMD wrong_sender) of $n_sender sent" dropped_all "$(drops "$plant_log" UVMS1_CMD wrong_sender)" "$n_sender"
for v in UVMS0 UVMS1; do
  check "$v: SIM_TICK bad_mac = $(drops "$tmp/attacked/logs/$v.log" SIM_TICK bad_mac) of $n_tick sent" dropped_all "$(drops "$tmp/attacked/logs/$v.log" SIM_TICK bad_mac)" "$n_tick"
done
check "clean run: nothing dropped" test "$(grep -h 'bus checks' "$tmp/clean/logs/"*.log | grep -c 'dropped 0$')" -eq 3
# SIM_EVENT: each (channel, reason) reported, at most once a second each.
ev="$tmp/attacked/csv/SIM_EVENT.csv"
events=$(grep -c BUS_AUTH_DROP "$ev")
wall=$(cat "$tmp/attacked/wall_time_s.txt")
limit=$(awk -v w="$wall" 'BEGIN { printf "%d", 5 * (int(w) + 2) }')
echo "BUS_AUTH_DROP events: $events (5 kinds, wall $wall s: at most $limit)"
for kind in "UVMS1_CMD: .*bad_mac" "UVMS0_CMD: .*no_trailer" "UVMS1_CMD: .*wrong_sender" "SIM_TICK: .*bad_mac"; do
  check "SIM_EVENT names '$kind'" grep -q "BUS_AUTH_DROP.*$kind" "$ev"
done
check "BUS_AUTH_DROP rate limited ($events <= $limit)" test "$events" -le "$limit"
# The logger records the wire: the forged UVMS0_CMD without trailer is in the log, the rest signed.
/usr/bin/python3 "$here/wire.py" "$tmp/attacked/run.lcm" --channel UVMS0_CMD --channel SIM_TRUTH > "$tmp/wire.txt"
sed 's/^/  /' "$tmp/wire.txt"
unsigned=$(awk '/^UVMS0_CMD/ { split($2, m, "="); split($3, s, "="); print m[2] - s[2] }' "$tmp/wire.txt")
check "the log holds the $n_cmd_nokey unsigned forged UVMS0_CMD as sent" test "$unsigned" = "$n_cmd_nokey"
check "attacked run's SIM_TRUTH byte-identical to the clean run's" same_truth "$tmp/clean" "$tmp/attacked"
h_clean=$(/usr/bin/python3 "$here/wire.py" "$tmp/clean/run.lcm" --channel SIM_TRUTH | awk '{print $4}')
h_att=$(awk '/^SIM_TRUTH/ {print $4}' "$tmp/wire.txt")
check "SIM_TRUTH payloads (trailers removed) identical: $h_clean" test "$h_clean" = "$h_att"

# C: the control. No authentication, forged UVMS0_CMD and UVMS1_CMD (no key needed then): the
# run changes.
u=$(url 17902)
start_intruder "$tmp/c_control.log" "$inject" --lcm-url "$u" --forge-cmd UVMS0,UVMS1 --duration 20 --last-tick 30
wait_listening "$tmp/c_control.log"
run control 17902
wait_intruders
n_control=$(sent "$tmp/c_control.log")
check "control: the intruder answered ticks 0-30 for both vehicles (${n_control:-0} of 62)" test "${n_control:-0}" -eq 62
dev=$(/usr/bin/python3 - "$tmp/clean/csv/SIM_TRUTH.csv" "$tmp/control/csv/SIM_TRUTH.csv" <<'PY'
import csv, sys
a = list(csv.DictReader(open(sys.argv[1]))); b = list(csv.DictReader(open(sys.argv[2])))
cols = [c for c in a[0] if c.startswith("object_position")]
print(max(abs(float(x[c]) - float(y[c])) for x, y in zip(a, b) for c in cols))
PY
)
echo "control without authentication: forged UVMS0_CMD and UVMS1_CMD moved the object by up to $dev m"
check "control: the forgery changes an unauthenticated run (object off by > 1 mm)" \
  awk -v d="$dev" 'BEGIN { exit !(d > 0.001) }'
[ "$failed" -eq 0 ] || { echo "FAIL: $failed check(s)"; exit 1; }
echo "PASS"
