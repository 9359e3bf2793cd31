#!/usr/bin/python3
"""Every key of a shipped scenario missing, of the wrong type and out of range, through the real
loaders: `uvms_plant --check`, `uvms_ctrl --check` (every vehicle's controller config) and
`uvms_nav --check` (the navigation filter's config, from the belief sections nominal.*).

The cases are generated, not listed: the scenario is merged with its includes (the summary's
own loader), every key of the merged tree is visited, and each case writes one mutated copy.
Which keys are optional and which range a number must keep comes from the loaders themselves:
the binaries are first run on the valid scenario with `--key-report`, which records, per key,
whether a loader probed it with Has() (it handles the key's absence), whether it read it, and
the strictest check it applied (positive, nonnegative, range lo..hi, number, integer, ...).

Per case: no process may die of a signal or exit with anything but 0 or 2; where the case must
be refused (a required key missing, a read key of the wrong type or out of its range), at least
one process exits 2 and its message names the mutated file and the key (or a map above it).
Usage: config_cases.py SOURCE BUILD TMP SCENARIO
"""
import collections
import concurrent.futures
import copy
import json
import os
import subprocess
import sys

import yaml

src, build, tmp, scenario = sys.argv[1:5]
PLANT = os.path.join(build, 'plant_sim', 'uvms_plant')
CTRL = os.path.join(build, 'vehicle_ctrl', 'uvms_ctrl')
NAV = os.path.join(build, 'vehicle_ctrl', 'uvms_nav')
os.makedirs(tmp, exist_ok=True)
# The scenario merged by the C++ loader itself (uvms_plant --print-config): YAML aliases
# (`obstacles: *obstacles`) are separate copies in its JSON, so that a case changes one key only.
merged = json.loads(subprocess.run(
    [PLANT, '--config', os.path.join(src, 'config', 'scenarios', scenario + '.yaml'),
     '--print-config'], stdout=subprocess.PIPE, check=True, text=True).stdout)


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    return p.returncode, p.stderr


def write(tree, name):
    path = os.path.join(tmp, name + '.yaml')
    with open(path, 'w') as f:
        yaml.safe_dump(tree, f, sort_keys=False)
    return path


# 1. What the loaders do with each key of the valid scenario.
uses = {}
valid = write(merged, 'valid')
for tool, cmd in (('plant', [PLANT, '--config', valid, '--check']),
                  ('ctrl', [CTRL, '--config', valid, '--check']),
                  ('nav', [NAV, '--config', valid, '--check'])):
    report = os.path.join(tmp, tool + '_keys.tsv')
    rc, err = run(cmd + ['--key-report', report])
    if rc != 0:
        print(f'FAIL: {tool} refuses the valid merged scenario (exit {rc}): {err}')
        sys.exit(1)
    for line in open(report):
        path, probed, used, check, lo, hi = line.rstrip('\n').split('\t')
        u = uses.setdefault(path, {'probed': False, 'used': False, 'checks': []})
        u['probed'] |= probed == '1'
        u['used'] |= used == '1'
        if check:
            u['checks'].append((check, float(lo), float(hi)))

RANK = {'nonnegative': 2, 'positive': 3, 'range': 4}


def strictest(path):
    checks = uses.get(path, {}).get('checks', [])
    return max(checks, key=lambda c: RANK.get(c[0], 1)) if checks else None


def out_of_range(path, value):
    """A value the loaders' own check refuses, or None when no check is known."""
    c = strictest(path)
    if c is None:
        return None
    kind, lo, hi = c
    if kind == 'positive': return 0.0
    if kind == 'nonnegative': return -1.0
    if kind == 'range': return hi + (hi - lo) + 1.0
    if kind == 'number': return float('inf')
    if kind == 'integer': return 10 ** 20  # beyond int64
    if kind == 'bool': return 'maybe'
    return None  # a string: any text may be a valid name


# 2. The cases: (what, path, mutate(tree) -> None, must_refuse)
def walk(node, path=''):
    """Yields (path, parent, key, value) for every map entry and list element."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else []
    for k, v in items:
        p = (f'{path}.{k}' if path else k) if isinstance(node, dict) else f'{path}[{k}]'
        yield p, node, k, v
        yield from walk(v, p)


def is_scalar(v):
    return not isinstance(v, (dict, list))


def is_numbers(v):
    return isinstance(v, list) and v and all(isinstance(e, (int, float)) for e in v)


# A list of numbers (a vector) is one leaf: wrong type, one element more, and its element with
# the strictest check set out of that check's range (its elements are read by one loop).
cases = []
for path, parent, key, value in walk(merged):
    u = uses.get(path, {'probed': False, 'used': False, 'checks': []})
    if isinstance(parent, list) and is_numbers(parent):
        continue  # an element of a vector: covered with the vector
    if isinstance(parent, dict):
        cases.append(('missing', path, key, None, u['used'] and not u['probed']))
    if is_scalar(value):
        wrong = [1, 2] if isinstance(value, str) else 'wrong_type'
        cases.append(('wrong_type', path, key, wrong, bool(u['checks'])))
        bad = out_of_range(path, value)
        if bad is not None:
            cases.append(('out_of_range', path, key, bad, True))
    elif is_numbers(value):
        cases.append(('wrong_type', path, key, 'wrong_type', u['used']))
        cases.append(('wrong_length', path, key, value + [0.0], u['used']))
        elements = [f'{path}[{i}]' for i in range(len(value))]
        ranked = [(RANK.get(strictest(e)[0], 1), i) for i, e in enumerate(elements) if strictest(e)]
        if ranked:
            i = max(ranked)[1]
            vec = list(value)
            vec[i] = out_of_range(elements[i], value[i])
            cases.append(('out_of_range', f'{path}[{i}]', key, vec, True))


def find(tree, path):
    """The container and key of `path` in a copy of the tree (same walk as above)."""
    for p, parent, key, _ in walk(tree):
        if p == path:
            return parent, key
    raise KeyError(path)


def names_key(err, path, file):
    """The message names the file and the key (or a map or list above it)."""
    if file not in err:
        return False
    p = path
    while p:
        if f"'{p}'" in err:
            return True
        cut = max(p.rfind('.'), p.rfind('['))
        p = p[:cut] if cut > 0 else ''
    return False


def run_case(i):
    """Writes case i and runs the loaders on it: (file, [(exit code, stderr)] plant, ctrl, nav)."""
    what, path, key, bad, _ = cases[i]
    tree = copy.deepcopy(merged)
    is_element = what == 'out_of_range' and isinstance(bad, list)
    parent, k = find(tree, path[:path.rindex('[')] if is_element else path)
    if what == 'missing':
        del parent[k]
    else:
        parent[k] = bad
    f = write(tree, f'case_{i:04d}')
    return f, [run([PLANT, '--config', f, '--check']), run([CTRL, '--config', f, '--check']),
               run([NAV, '--config', f, '--check'])]


stats = collections.Counter()
fails = []
accepted = collections.defaultdict(list)
consequences = []  # optional keys whose removal is refused for what follows from it
with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
    outcomes = list(pool.map(run_case, range(len(cases))))
for (what, path, key, bad, must_refuse), (f, results) in zip(cases, outcomes):
    codes = [rc for rc, _ in results]
    label = f'{what} {path}' + ('' if what == 'missing' else f' = {bad!r}')
    if any(rc not in (0, 2) for rc in codes):
        fails.append(f'{label}: exit codes {codes} (a crash or an unexpected code)')
        continue
    refused = [err for rc, err in results if rc == 2]
    # A refused case that had to be refused names the key; an optional key's removal may be
    # refused for what follows from it (no `object`: then every vehicle needs a position_m),
    # and then only the file must be named.
    for err in refused:
        if f not in err or (must_refuse and not names_key(err, path, f)):
            fails.append(f'{label}: the message does not name {f} and key \'{path}\': {err.strip()}')
    if must_refuse and not refused:
        fails.append(f'{label}: accepted, but the loaders read this key and check it')
    stats[(what, 'must be refused' if must_refuse else 'may pass',
           'refused' if refused else 'accepted')] += 1
    if not refused:
        accepted[what].append(path)
    elif not must_refuse:
        consequences.append(path)
    os.remove(f)

print(f'{scenario}: {len(cases)} cases over {sum(1 for _ in walk(merged))} keys and list elements; '
      f'{len(uses)} key paths in the loaders\' reports')
for (what, expected, outcome), n in sorted(stats.items()):
    print(f'  {what:13s} {expected:15s} {outcome:8s} {n}')
for what, paths in sorted(accepted.items()):
    print(f'  accepted {what} ({len(paths)}; optional keys or free values): {", ".join(paths)}')
print(f'  optional keys whose removal is refused for what follows ({len(consequences)}): '
      f'{", ".join(consequences)}')
unused = [p for p, parent, _, _ in walk(merged)
          if not (isinstance(parent, list) and is_numbers(parent)) and not uses.get(p, {}).get('used')]
print(f'  keys read by no loader: {len(unused)} {unused}')
for f in fails:
    print('FAIL: ' + f)
sys.exit(1 if fails else 0)
