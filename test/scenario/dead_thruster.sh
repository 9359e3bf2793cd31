#!/usr/bin/env bash
# A dead thruster on one follower (truth_perturbation.faults; the controllers do not know it),
# through the real processes in lockstep: the run finishes without a collision, the thruster
# delivers nothing the whole run (SIM_TRUTH) while its controller commanded it (<V>_CMD), and
# summary.json names the degraded vehicle (truth.degraded_vehicles). Whether the paper's claims
# still hold is measured and printed (tools/uvms_claims.py), not required.
# Usage: dead_thruster.sh SOURCE BUILD TMP SCENARIO VEHICLE THRUSTER
set -u
src="$1"; build="$2"; tmp="$3"; scenario="$4"; vehicle="$5"; thruster="$6"
rm -rf "$tmp"; mkdir -p "$tmp"
"$src/scripts/run_scenario.sh" "$src/config/scenarios/$scenario.yaml" --out "$tmp/run" --no-video \
  --build-dir "$build" > "$tmp/run.log" 2>&1 || { echo "FAIL: run failed:"; tail -n 20 "$tmp/run.log"; exit 1; }
echo "the paper's claims with the fault (measured, not required):"
/usr/bin/python3 "$src/tools/uvms_claims.py" "$tmp/run" | sed 's/^/  /'
/usr/bin/python3 - "$tmp/run" "$vehicle" "$thruster" <<'PY'
import csv, json, os, sys
run, vehicle, k = sys.argv[1], sys.argv[2], int(sys.argv[3])
s = json.load(open(os.path.join(run, 'summary.json')))
bad = []
if s['collisions'] != 0:
    bad.append(f"{s['collisions']} collisions")
if s['sim_time_s'] < 0.99 * json.load(open(os.path.join(run, 'config.json')))['sim']['duration_s']:
    bad.append(f"the run ended early at {s['sim_time_s']} s")
if (s.get('truth') or {}).get('degraded_vehicles') != [vehicle]:
    bad.append(f"summary.json truth.degraded_vehicles = {(s.get('truth') or {}).get('degraded_vehicles')}, expected [{vehicle}]")
rows = list(csv.DictReader(open(os.path.join(run, 'csv', 'SIM_TRUTH.csv'))))
i = [rows[0][f'vehicle_name_{j}'] for j in range(int(rows[0]['num_vehicles']))].index(vehicle)
delivered = max(abs(float(r[f'thrust_{i}_{k}'])) for r in rows)
cmd = list(csv.DictReader(open(os.path.join(run, 'csv', f'{vehicle}_CMD.csv'))))
commanded = max(abs(float(r[f'thrust_{k}'])) for r in cmd if int(r['num_thrusters']) > k)
healthy = max(abs(float(r[f'thrust_{i}_{(k + 1) % 8}'])) for r in rows)
if delivered != 0.0:
    bad.append(f'thruster {k} of {vehicle} delivered up to {delivered:.3g} N (dead: 0)')
if commanded < 1.0:
    bad.append(f'its controller never commanded thruster {k} (max {commanded:.3g} N): the test proves nothing')
for b in bad:
    print('FAIL: ' + b)
print(f"{vehicle} thruster {k}: commanded up to {commanded:.1f} N, delivered {delivered:.1f} N "
      f"(thruster {(k + 1) % 8}: up to {healthy:.1f} N); collisions {s['collisions']}; "
      f"final error {s['final_object_position_error_m']:.4f} m / {s['final_object_orientation_error_rad']:.4f} rad; "
      f"degraded {s['truth']['degraded_vehicles']}")
sys.exit(1 if bad else 0)
PY
