#!/usr/bin/env bash
# Forgers on another host (issue 23, item 1; docs/SECURITY.md): the run across network
# namespaces (scripts/run_netns.sh: plant, logger and each controller on a host of its own, LCM
# with ttl=1 over a bridge) with one more host, "intruder" (10.213.0.5), which answers every
# SIM_TICK it hears up to tick 30 with a forged UVMS1_CMD (no key) and a forged end tick (signed with a wrong
# key as the plant).
#  1. authenticated (the default across hosts): every forged message is dropped and counted
#     (no_trailer, bad_mac), and SIM_TRUTH is byte-identical to a clean authenticated run;
#  2. no key, the per-channel allowlist of source addresses (--allow-sources): the same forgeries
#     without any trailer are dropped as source_address, and SIM_TRUTH is again identical.
# Needs root (ip netns); skipped (77) without it.
# Usage: netns_forged.sh SOURCE BUILD TMP
set -u
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIP: network namespaces need root (ip netns); run as root, as CI does"
  exit 77
fi
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
. "$here/lib.sh"
setup "$@"
cfg="$src/config/scenarios/team_2uvms.yaml"
make_key "$tmp/run.key"; make_key "$tmp/wrong.key"
netns_run() {  # netns_run NAME PORT PREFIX [run_netns options]
  local name="$1" port="$2" prefix="$3"; shift 3
  UVMS_NETNS_PREFIX="$prefix" UVMS_NETNS_EXTRA=intruder "$src/scripts/run_netns.sh" "$cfg" \
    --out "$tmp/$name" --port "$port" --duration 5 --no-video --no-plots --build-dir "$build" "$@" \
    > "$tmp/$name.log" 2>&1
}
# intruders PREFIX PORT NAME ARGS_TICK...: once the intruder's host is up, a forger of UVMS1_CMD
# without key and one of SIM_TICK with ARGS_TICK, both in that namespace.
intruders_in() {
  local ns="$1-intruder" u="udpm://239.255.76.67:$2?ttl=1" name="$3"; shift 3
  for _ in $(seq 1 200); do
    ip -n "$ns" -4 route show 2>/dev/null | grep -q '^224.0.0.0/4' && break
    sleep 0.05
  done
  start_intruder "$tmp/${name}_cmd.log" ip netns exec "$ns" "$inject" --lcm-url "$u" --forge-cmd UVMS1 --duration 60 --last-tick 30
  start_intruder "$tmp/${name}_tick.log" ip netns exec "$ns" "$inject" --lcm-url "$u" --forge-tick "$@" --duration 60 --last-tick 30
  wait_listening "$tmp/${name}_cmd.log" "$tmp/${name}_tick.log"
}

netns_run clean 17910 "usa$$" --bus-key "$tmp/run.key" ||
  { echo "FAIL: clean run failed:"; tail -n 20 "$tmp/clean.log"; exit 1; }

# 1. Authenticated.
netns_run attacked 17911 "usb$$" --bus-key "$tmp/run.key" & run_pid=$!
intruders_in "usb$$" 17911 auth --key "$tmp/wrong.key" --as plant
wait "$run_pid" || { echo "FAIL: attacked run failed:"; tail -n 20 "$tmp/attacked.log"; exit 1; }
wait_intruders
n_cmd=$(sent "$tmp/auth_cmd.log"); n_tick=$(sent "$tmp/auth_tick.log")
echo "intruder (10.213.0.5) sent: UVMS1_CMD without key $n_cmd, SIM_TICK with a wrong key $n_tick"
grep -h 'bus checks' "$tmp/attacked/logs/"*.log | sed 's/^/  /'
grep -h 'intruder' "$tmp/attacked.log" | sed 's/^/  /'
check "the intruder heard the run (>= 25 of the ticks 0-30)" test "${n_cmd:-0}" -ge 25 -a "${n_tick:-0}" -ge 25
check "plant: UVMS1_CMD no_trailer = $n_cmd sent" dropped_all "$(drops "$tmp/attacked/logs/plant.log" UVMS1_CMD no_trailer)" "$n_cmd"
for v in UVMS0 UVMS1; do
  check "$v: SIM_TICK bad_mac = $n_tick sent" dropped_all "$(drops "$tmp/attacked/logs/$v.log" SIM_TICK bad_mac)" "$n_tick"
done
check "authenticated: SIM_TRUTH byte-identical to the clean run" same_truth "$tmp/clean" "$tmp/attacked"

# 2. No key, the allowlist of source addresses.
netns_run allowlist 17912 "usc$$" --bus-key none --allow-sources & run_pid=$!
intruders_in "usc$$" 17912 allow
wait "$run_pid" || { echo "FAIL: allowlist run failed:"; tail -n 20 "$tmp/allowlist.log"; exit 1; }
wait_intruders
a_cmd=$(sent "$tmp/allow_cmd.log"); a_tick=$(sent "$tmp/allow_tick.log")
echo "intruder (10.213.0.5) sent: UVMS1_CMD $a_cmd, SIM_TICK $a_tick, neither signed"
grep -h 'bus checks' "$tmp/allowlist/logs/"*.log | sed 's/^/  /'
check "the intruder heard the run (>= 25 of the ticks 0-30)" test "${a_cmd:-0}" -ge 25 -a "${a_tick:-0}" -ge 25
check "plant: UVMS1_CMD source_address = $a_cmd sent" dropped_all "$(drops "$tmp/allowlist/logs/plant.log" UVMS1_CMD source_address)" "$a_cmd"
for v in UVMS0 UVMS1; do
  check "$v: SIM_TICK source_address = $a_tick sent" dropped_all "$(drops "$tmp/allowlist/logs/$v.log" SIM_TICK source_address)" "$a_tick"
done
check "SIM_EVENT names the intruder's address" grep -q 'BUS_AUTH_DROP.*from 10.213.0.5: source_address' "$tmp/allowlist/csv/SIM_EVENT.csv"
check "allowlist: SIM_TRUTH byte-identical to the clean run" same_truth "$tmp/clean" "$tmp/allowlist"
[ "$failed" -eq 0 ] || { echo "FAIL: $failed check(s)"; exit 1; }
echo "PASS"
