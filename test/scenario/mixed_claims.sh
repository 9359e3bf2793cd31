#!/usr/bin/env bash
# A mixed team (vehicles of different models, their load shares from their payload
# capabilities) on the paper's route, through the real processes in lockstep: the paper's claims
# (tools/uvms_claims.py), and that the team was what it says: each controller's start line gives
# its load share and its thruster count; the shares are unequal, sum to 1 within 1e-9, and are
# ordered as the thruster counts (a vehicle with fewer thrusters carries less).
# Usage: mixed_claims.sh SOURCE BUILD TMP SCENARIO
set -u
src="$1"; build="$2"; tmp="$3"; scenario="$4"
rm -rf "$tmp"; mkdir -p "$tmp"
"$src/scripts/run_scenario.sh" "$src/config/scenarios/$scenario.yaml" --out "$tmp/run" --no-video \
  --build-dir "$build" > "$tmp/run.log" 2>&1 || { echo "FAIL: run failed:"; tail -n 20 "$tmp/run.log"; exit 1; }
/usr/bin/python3 - "$tmp/run" <<'PY' || exit 1
import glob, os, re, sys
run = sys.argv[1]
team = {}
for log in sorted(glob.glob(os.path.join(run, 'logs', 'UVMS*.log'))):
    m = re.search(r'uvms_ctrl\[(\w+)\]: \w+ ready on .* \(load share c_i ([0-9.eE+-]+), (\d+) thrusters', open(log).read())
    if m:
        team[m.group(1)] = (float(m.group(2)), int(m.group(3)))
bad = []
shares = [c for c, _ in team.values()]
if len(team) < 2:
    bad.append(f'found the start line of {len(team)} controllers')
elif abs(sum(shares) - 1.0) > 1e-9:
    bad.append(f'the load shares sum to {sum(shares):.12f}')
if len(set(n for _, n in team.values())) < 2:
    bad.append('every vehicle has the same thruster count: not a mixed team')
if len(set(round(c, 12) for c in shares)) < 2:
    bad.append('equal load shares in a mixed team')
for a, (ca, na) in team.items():
    for b, (cb, nb) in team.items():
        if na < nb and not ca < cb:
            bad.append(f'{a} ({na} thrusters) carries {ca:.3f} >= {b} ({nb} thrusters) {cb:.3f}')
for b in bad:
    print('FAIL: ' + b)
print('team: ' + ', '.join(f'{v} {n} thrusters c_i {c:.4f}' for v, (c, n) in sorted(team.items())))
sys.exit(1 if bad else 0)
PY
exec /usr/bin/python3 "$src/tools/uvms_claims.py" "$tmp/run"
