#!/usr/bin/env bash
# The paper's claims on a truth the controllers do not know (truth_perturbation), through the
# real processes in lockstep: goal_claims.sh's checks (tools/uvms_claims.py), and that the run
# was what it says: truth.json (the plant's --print-truth) has every vehicle's and the object's
# mass, added mass and damping off by at least MIN_ERROR (relative), and belief.json (all the
# controllers and navigation processes were given) holds none of the plant's truth sections.
# Usage: truth_claims.sh SOURCE BUILD TMP SCENARIO MIN_ERROR
set -u
src="$1"; build="$2"; tmp="$3"; scenario="$4"; min_error="$5"
rm -rf "$tmp"; mkdir -p "$tmp"
"$src/scripts/run_scenario.sh" "$src/config/scenarios/$scenario.yaml" --out "$tmp/run" --no-video \
  --build-dir "$build" > "$tmp/run.log" 2>&1 || { echo "FAIL: run failed:"; tail -n 20 "$tmp/run.log"; exit 1; }
/usr/bin/python3 - "$tmp/run" "$min_error" <<'PY' || exit 1
import json, os, sys
run, min_error = sys.argv[1], float(sys.argv[2])
truth = json.load(open(os.path.join(run, 'truth.json')))
belief = json.load(open(os.path.join(run, 'belief.json')))
bad = []
if not truth['perturbed']:
    bad.append('truth.json: not perturbed')
for body in truth['vehicles'] + [truth['object']]:
    f = body['factors']
    for group in ('mass', 'added_mass', 'linear_damping', 'quadratic_damping'):
        values = f[group] if isinstance(f[group], list) else [f[group]]
        smallest = min(abs(x - 1.0) for x in values)
        if smallest < min_error - 1e-12:
            bad.append(f"{body.get('name', 'object')}: {group} off by only {smallest:.3f} (< {min_error})")
for section in ('vehicle_model', 'arm_model', 'water', 'sensors', 'truth_perturbation'):
    if section in belief:
        bad.append(f'belief.json holds the truth section {section}')
for b in bad:
    print('FAIL: ' + b)
n = len(truth['vehicles']) + 1
print(f"truth: {n} bodies, every mass / added mass / damping parameter off by >= {min_error:.0%} "
      f"(max {max(abs(x - 1) for b in truth['vehicles'] + [truth['object']] for v in b['factors'].values() for x in (v if isinstance(v, list) else [v])):.2f}); "
      "belief.json holds no truth section")
sys.exit(1 if bad else 0)
PY
exec /usr/bin/python3 "$src/tools/uvms_claims.py" "$tmp/run"
