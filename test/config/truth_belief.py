#!/usr/bin/python3
"""Truth and belief apart: no process under vehicle_ctrl/ (uvms_ctrl, uvms_nav) reads a key that
the plant reads for its truth, and a controller given only the belief runs.

For every shipped scenario: `uvms_plant --check --key-report`, and for every vehicle
`uvms_ctrl --check --key-report` and `uvms_nav --check --key-report`, record which keys each
loader read as a value. A key read by both sides is an overlap unless it is the scenario's
geometry or mission (ALLOWED: the vehicles' names, roles and grasps, the object's start pose,
the timing of sim:), and any overlap fails the test, naming the scenario, the process and the
keys. The controllers must read their models from the belief sections (nominal.*): the test also
fails when they read none (a vacuous pass). Then `uvms_plant --print-belief` (what
scripts/run_scenario.sh gives every uvms_ctrl and uvms_nav) must be accepted by both for every
vehicle, and refused (exit 2, naming the key) once its nominal.vehicle_model is removed.
Usage: truth_belief.py SOURCE BUILD TMP
"""
import glob
import json
import os
import re
import subprocess
import sys

src, build, tmp = sys.argv[1:4]
PLANT = os.path.join(build, 'plant_sim', 'uvms_plant')
CTRL = os.path.join(build, 'vehicle_ctrl', 'uvms_ctrl')
NAV = os.path.join(build, 'vehicle_ctrl', 'uvms_nav')
os.makedirs(tmp, exist_ok=True)

ALLOWED = [re.compile(p) for p in (
    r'^sim\.',                                  # timing and the lockstep protocol
    r'^seed$', r'^name$',
    r'^vehicles\[\d+\]\.(name|role|grasp_point_m|heading_rad|joints_rad|position_m)(\[\d+\])?$',
    r'^object\.(initial_position_m|initial_rpy_rad)(\[\d+\])?$',   # where the team finds it
    r'^comms\.enabled$',                        # whether there is an acoustic channel at all
)]
failures = []


def fail(msg):
    print('FAIL: ' + msg)
    failures.append(msg)


def read_keys(cmd, report):
    p = subprocess.run(cmd + ['--key-report', report], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        fail(f'{" ".join(cmd)} exited {p.returncode}: {p.stderr.strip()}')
        return set()
    keys = set()
    for line in open(report):
        path, _probed, used, check, _lo, _hi = line.rstrip('\n').split('\t')
        if used == '1' and check:      # read as a value (a number, a string, ...)
            keys.add(path)
    return keys


def overlap(belief_keys, truth_keys):
    return sorted(k for k in belief_keys & truth_keys if not any(a.search(k) for a in ALLOWED))


# The detector itself can fail: the plant's own keys against themselves overlap.
scenarios = sorted(glob.glob(os.path.join(src, 'config', 'scenarios', '*.yaml')))
first = scenarios[0]
plant_first = read_keys([PLANT, '--config', first, '--check'], os.path.join(tmp, 'self.tsv'))
if not overlap(plant_first, plant_first):
    fail('the overlap detector finds nothing in the plant against itself')

for scen in scenarios:
    name = os.path.splitext(os.path.basename(scen))[0]
    truth = read_keys([PLANT, '--config', scen, '--check'], os.path.join(tmp, f'{name}_plant.tsv'))
    names = subprocess.run([PLANT, '--config', scen, '--list-vehicles'], stdout=subprocess.PIPE,
                           text=True, check=True).stdout.split('\n')
    vehicles = [line.split()[0] for line in names if line.strip()]
    nominal_reads = 0
    for v in vehicles:
        for tool, binary in (('ctrl', CTRL), ('nav', NAV)):
            keys = read_keys([binary, '--config', scen, '--vehicle', v, '--check'],
                             os.path.join(tmp, f'{name}_{tool}_{v}.tsv'))
            nominal_reads += sum(1 for k in keys if k.startswith('nominal.') or '.nominal.' in k)
            bad = overlap(keys, truth)
            if bad:
                fail(f'{name}: uvms_{tool} --vehicle {v} reads {len(bad)} key(s) of the plant\'s '
                     f'truth: {", ".join(bad[:8])}{" ..." if len(bad) > 8 else ""}')
    if nominal_reads == 0:
        fail(f'{name}: the controllers read no belief key (nominal.*)')

    # A controller given only the belief runs; without its nominal vehicle model it does not.
    p = subprocess.run([PLANT, '--config', scen, '--print-belief'], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        fail(f'{name}: uvms_plant --print-belief exited {p.returncode}: {p.stderr.strip()}')
        continue
    belief = json.loads(p.stdout)
    for section in ('vehicle_model', 'arm_model', 'water', 'sensors', 'world', 'current',
                    'truth_perturbation'):
        if section in belief:
            fail(f'{name}: the belief still holds the truth section {section}')
    path = os.path.join(tmp, f'{name}_belief.json')
    with open(path, 'w') as f:
        json.dump(belief, f)
    for v in vehicles:
        for tool, binary in (('ctrl', CTRL), ('nav', NAV)):
            q = subprocess.run([binary, '--config', path, '--vehicle', v, '--check'],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            if q.returncode != 0:
                fail(f'{name}: uvms_{tool} --vehicle {v} refuses the belief alone: {q.stderr.strip()}')
    del belief['nominal']['vehicle_model']
    for entry in belief['vehicles']:
        entry.get('nominal', {}).pop('vehicle_model', None)
    broken = os.path.join(tmp, f'{name}_belief_broken.json')
    with open(broken, 'w') as f:
        json.dump(belief, f)
    q = subprocess.run([CTRL, '--config', broken, '--vehicle', vehicles[0], '--check'],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if q.returncode != 2 or 'nominal' not in q.stderr:
        fail(f'{name}: uvms_ctrl without nominal.vehicle_model exited {q.returncode} '
             f'({q.stderr.strip()}); expected 2 naming the nominal key')
    print(f'{name}: {len(vehicles)} vehicles, plant reads {len(truth)} keys, controllers and '
          f'navigation read {nominal_reads} belief keys, no overlap outside geometry and mission')

print('FAILED' if failures else 'ok', f'({len(scenarios)} scenarios)')
sys.exit(1 if failures else 0)
