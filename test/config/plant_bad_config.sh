#!/usr/bin/env bash
# uvms_plant refuses bad scenarios before anything starts: exit code 2 and a message that names
# the file, the key and what is expected. Usage: plant_bad_config.sh UVMS_PLANT SOURCE_DIR TMPDIR
set -u
plant="$1"; src="$2"; tmp="$3"
mkdir -p "$tmp"
good="$src/config/scenarios/team_2uvms.yaml"
fails=0
# expect NAME YAML_FILE PATTERN...: exit code 2 and every pattern in stderr
expect() {
  local name="$1" file="$2"; shift 2
  local err rc
  err=$("$plant" --config "$file" --check 2>&1 >/dev/null); rc=$?
  if [ "$rc" -ne 2 ]; then echo "FAIL $name: exit code $rc, expected 2 ($err)"; fails=$((fails+1)); return; fi
  for p in "$@"; do
    if ! grep -qF -- "$p" <<<"$err"; then echo "FAIL $name: message lacks '$p': $err"; fails=$((fails+1)); return; fi
  done
  echo "ok   $name: $err"
}
# A variant of the good scenario with one change (the including file wins over the included).
variant() {  # NAME YAML_TEXT
  printf 'include: [%s]\n%s\n' "$good" "$2" > "$tmp/$1.yaml"
  echo "$tmp/$1.yaml"
}
"$plant" --config "$good" --check >/dev/null || { echo "FAIL: the good scenario is refused"; exit 1; }
expect missing_file "$tmp/does_not_exist.yaml" "does_not_exist.yaml" "no such file"
: > "$tmp/empty.yaml"; expect empty_file "$tmp/empty.yaml" "empty.yaml" "empty"
printf 'sim: [1, 2\n' > "$tmp/bad.yaml"; expect unparsable "$tmp/bad.yaml" "bad.yaml:" "not valid YAML"
printf 'name: x\n' > "$tmp/nokey.yaml"; expect missing_key "$tmp/nokey.yaml" "key 'seed' is missing"
expect wrong_type "$(variant wrong_type 'sim: {physics_step_s: fast}')" "wrong_type.yaml" "key 'sim.physics_step_s'" "expected a number"
expect negative_mass "$(variant negative_mass 'object: {mass_kg: -3}')" "key 'object.mass_kg'" "> 0"
expect unknown_current "$(variant unknown_current 'current: {model: tidal}')" "key 'current.model'" "sinusoidal, constant, gauss_markov"
expect unreachable_grasp "$(variant unreachable_grasp 'vehicles:
  - {name: UVMS0, role: leader, grasp_point_m: [0.0, 0.0, 0.0]}')" "grasp_point_m" "unreachable"
expect obstacle_at_start "$(variant obstacle_at_start 'world: {spheres: [{center_m: [0.0, 0.0, 10.0], radius_m: 1.0}]}')" "obstacle overlaps"
# --commands-from (the plant alone, bench/run_benchmarks.sh): a log that cannot be read is
# refused before the bus opens.
err=$("$plant" --config "$good" --world-out '' --commands-from "$tmp/no_such_run.lcm" 2>&1 >/dev/null); rc=$?
if [ "$rc" -eq 2 ] && grep -qF -- "--commands-from" <<<"$err" && grep -qF -- "no_such_run.lcm" <<<"$err"; then
  echo "ok   commands_from_missing: $err"
else
  echo "FAIL commands_from_missing: exit code $rc, expected 2 naming the option and the file ($err)"; fails=$((fails+1))
fi
# --print-config: the merged scenario as JSON (exit 0); a bad file as the other options (exit 2).
json=$("$plant" --config "$(variant print_config 'sim: {duration_s: 12.5}')" --print-config); rc=$?
if [ "$rc" -eq 0 ] && /usr/bin/python3 -c 'import json, sys; c = json.loads(sys.argv[1])
assert c["sim"]["duration_s"] == 12.5 and "include" not in c and c["vehicles"], c' "$json"; then
  echo "ok   print_config: merged JSON"
else
  echo "FAIL print_config: exit code $rc or not the merged JSON: ${json:0:300}"; fails=$((fails+1))
fi
for f in "$tmp/does_not_exist.yaml" "$tmp/bad.yaml"; do
  err=$("$plant" --config "$f" --print-config 2>&1 >/dev/null); rc=$?
  if [ "$rc" -eq 2 ] && grep -qF "uvms_plant: config error: $f" <<<"$err"; then
    echo "ok   print_config_error: $err"
  else
    echo "FAIL print_config_error: exit code $rc, expected 2 and the config error ($err)"; fails=$((fails+1))
  fi
done
[ "$fails" -eq 0 ] && echo "all bad configs refused with exit 2" || exit 1
