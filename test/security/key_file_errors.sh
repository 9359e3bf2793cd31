#!/usr/bin/env bash
# Bad key files (issue 23, item 1): every process on the bus (uvms_plant, uvms_ctrl, uvms_nav,
# uvms_acomms, uvms_cmd_player) and run_scenario.sh refuse a key file that group or others may
# read, one that is too short, and a missing one: exit code 2, a message that names the file and
# says what to do (chmod 600, 32 to 4096 bytes), and no run started.
# Usage: key_file_errors.sh SOURCE BUILD TMP
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
. "$here/lib.sh"
setup "$@"
cfg="$src/config/scenarios/team_2uvms_onboard.yaml"
acfg="$src/config/scenarios/paper_4uvms_lean_acomms.yaml"
make_key "$tmp/open.key" 0644
make_key "$tmp/group.key" 0640
( umask 077 && head -c 16 /dev/urandom > "$tmp/short.key" )
make_key "$tmp/good.key"
url="udpm://239.255.76.67:17908?ttl=0"
# expect NAME EXPECTED_TEXT COMMAND...: exit code 2, stderr has the key file's name and the text.
cases=0
expect() {
  local name="$1" text="$2" rc; shift 2
  cases=$((cases + 1))
  timeout 20 "$@" > "$tmp/out.txt" 2> "$tmp/err.txt"; rc=$?
  if [ "$rc" -eq 2 ] && grep -qF "$text" "$tmp/err.txt" && grep -qF "$tmp/" "$tmp/err.txt"; then
    echo "ok: $name: exit 2, '$(head -n 1 "$tmp/err.txt" | cut -c1-150)...'"
  else
    echo "FAIL: $name: exit $rc (expected 2 with '$text' and the file name):"; cat "$tmp/err.txt"
    failed=$((failed + 1))
  fi
}
for k in open group; do
  mode=$(stat -c %a "$tmp/$k.key")
  expect "uvms_plant, mode $mode" "chmod 600 $tmp/$k.key" "$build/plant_sim/uvms_plant" --config "$cfg" --bus-key "$tmp/$k.key" --lcm-url "$url"
  expect "uvms_ctrl, mode $mode" "chmod 600 $tmp/$k.key" "$build/vehicle_ctrl/uvms_ctrl" --config "$cfg" --vehicle UVMS1 --bus-key "$tmp/$k.key" --lcm-url "$url"
  expect "uvms_nav, mode $mode" "chmod 600 $tmp/$k.key" "$build/vehicle_ctrl/uvms_nav" --config "$cfg" --vehicle UVMS1 --bus-key "$tmp/$k.key" --lcm-url "$url"
  expect "uvms_acomms, mode $mode" "chmod 600 $tmp/$k.key" "$build/plant_sim/uvms_acomms" --config "$acfg" --bus-key "$tmp/$k.key" --lcm-url "$url"
  expect "uvms_cmd_player, mode $mode" "chmod 600 $tmp/$k.key" "$build/tools/uvms_cmd_player" --vehicles UVMS0 --log "$tmp/none.lcm" --bus-key "$tmp/$k.key" --lcm-url "$url"
done
expect "uvms_plant, 16-byte key" "holds 16 bytes, expected 32 to 4096" "$build/plant_sim/uvms_plant" --config "$cfg" --bus-key "$tmp/short.key" --lcm-url "$url"
expect "uvms_ctrl, 16-byte key" "holds 16 bytes, expected 32 to 4096" "$build/vehicle_ctrl/uvms_ctrl" --config "$cfg" --vehicle UVMS0 --bus-key "$tmp/short.key" --lcm-url "$url"
expect "uvms_plant, missing key" "cannot be opened: No such file or directory" "$build/plant_sim/uvms_plant" --config "$cfg" --bus-key "$tmp/missing.key" --lcm-url "$url"
expect "uvms_nav, missing key" "cannot be opened: No such file or directory" "$build/vehicle_ctrl/uvms_nav" --config "$cfg" --vehicle UVMS0 --bus-key "$tmp/missing.key" --lcm-url "$url"
expect "uvms_plant --check, mode 644" "chmod 600" "$build/plant_sim/uvms_plant" --config "$cfg" --check --bus-key "$tmp/open.key"
# run_scenario.sh checks the key before it starts anything.
expect "run_scenario.sh, mode 644" "chmod 600 $tmp/open.key" "$src/scripts/run_scenario.sh" "$cfg" --out "$tmp/run" --build-dir "$build" --bus-key "$tmp/open.key" --lcm-url "$url"
cases=$((cases + 1))
if [ ! -e "$tmp/run/pids.txt" ] && [ ! -e "$tmp/run/run.lcm" ]; then echo "ok: run_scenario.sh started nothing"
else echo "FAIL: run_scenario.sh started processes with a bad key"; failed=$((failed + 1)); fi
# A good key passes the same check (the refusals are not of everything).
cases=$((cases + 1))
if "$build/plant_sim/uvms_plant" --config "$cfg" --check --bus-key "$tmp/good.key" > /dev/null 2>&1; then
  echo "ok: uvms_plant --check accepts a 0600 32-byte key"
else echo "FAIL: a good key refused"; failed=$((failed + 1)); fi
echo "$((cases - failed)) of $cases cases as expected"
[ "$failed" -eq 0 ] || { echo "FAIL"; exit 1; }
echo "PASS"
