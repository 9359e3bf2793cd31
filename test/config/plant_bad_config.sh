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
# Counts come from the models: any thruster count >= 1 with unit directions, 1..7 arm joints
# (arm_model.dh rows), every per-joint list with exactly one entry per DH row.
dh8=""; for i in 1 2 3 4 5 6 7 8; do dh8="$dh8{a: 0.1, alpha: 0.0, d: 0.0, theta_offset: 0.0}, "; done
expect arm_8_joints "$(variant arm_8_joints "arm_model: {dh: [${dh8%, }]}")" "key 'arm_model.dh'" "1..7 DH rows"
expect arm_no_joints "$(variant arm_no_joints 'arm_model: {dh: []}')" "key 'arm_model.dh'" "1..7 DH rows"
expect link_masses_short "$(variant link_masses_short 'arm_model: {link_mass_kg: [0.35, 0.45, 0.25]}')" \
  "key 'arm_model.link_mass_kg'" "a list of 4 numbers > 0" "arm_model.dh has 4 rows"
expect arm5_lists_of_4 "$(variant arm5_lists_of_4 'arm_model: {dh: [{a: 0.020, alpha: 1.5707963268, d: 0.0462, theta_offset: 0.0},
  {a: 0.15071, alpha: 3.1415926536, d: 0.0, theta_offset: -1.3004}, {a: 0.020, alpha: -1.5707963268, d: 0.0, theta_offset: -0.2704},
  {a: 0.0, alpha: 1.5707963268, d: -0.180, theta_offset: 1.5707963268}, {a: 0.08, alpha: 0.0, d: 0.0, theta_offset: 0.0}]}')" \
  "key 'arm_model.link_mass_kg'" "a list of 5" "arm_model.dh has 5 rows"
expect nominal_joints_short "$(variant nominal_joints_short 'arm_model: {nominal_joints_rad: [0.0, 2.5, 1.5]}')" \
  "key 'arm_model.nominal_joints_rad'" "a list of 4 numbers"
expect servo_gains_long "$(variant servo_gains_long 'arm_model: {servo_stiffness_nm_rad: [40, 40, 40, 20, 20]}')" \
  "key 'arm_model.servo_stiffness_nm_rad'" "a list of 4 numbers"
expect vehicle_joints_long "$(variant vehicle_joints_long 'vehicles:
  - {name: UVMS0, role: leader, grasp_point_m: [-0.5, 0.0, 0.0], joints_rad: [0.0, 2.5, 1.5, 0.0, 0.0]}')" \
  "joints_rad" "a list of 4 numbers"
expect no_thrusters "$(variant no_thrusters 'vehicle_model: {thrusters: {layout: []}}')" \
  "key 'vehicle_model.thrusters.layout'" "1 or more thrusters"
expect thruster_not_unit "$(variant thruster_not_unit 'vehicle_model: {thrusters: {layout: [{position_m: [0, 0, 0], direction: [1.0, 1.0, 0.0]}]}}')" \
  "vehicle_model.thrusters.layout[0].direction" "a unit vector"
# A rank-5 layout (the 6-thruster BlueROV2 standard frame) and a single thruster (rank 1) are
# valid models.
printf 'include: [%s, %s]\n' "$good" "$src/config/params/bluerov2_standard.yaml" > "$tmp/standard.yaml"
if "$plant" --config "$tmp/standard.yaml" --check >/dev/null 2>&1; then echo "ok   bluerov2_standard: accepted"; else echo "FAIL bluerov2_standard refused"; fails=$((fails+1)); fi
one=$(variant one_thruster 'vehicle_model: {thrusters: {layout: [{position_m: [-0.2, 0, 0], direction: [1.0, 0.0, 0.0]}]}}')
if "$plant" --config "$one" --check >/dev/null 2>&1; then echo "ok   one_thruster: accepted"; else echo "FAIL one thruster refused"; fails=$((fails+1)); fi
[ "$fails" -eq 0 ] && echo "all bad configs refused with exit 2" || exit 1
