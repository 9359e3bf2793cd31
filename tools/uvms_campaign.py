"""uvms_campaign: Monte Carlo and parameter sweeps of whole runs, on Dask distributed.

  uvms_campaign run SPEC.yaml --out DIR [--workers N | --scheduler tcp://HOST:8786] [--resume]
                [--build-dir B] [--port-base P] [--no-progress] [--dry-run]
  uvms_campaign report DIR
  uvms_campaign --self-test

`run` expands the spec into samples (a grid and/or seeded random draws), runs each sample as one
`scripts/run_scenario.sh SAMPLE.yaml --out DIR/runs/sNNNNN --no-video --no-plots` on a Dask
cluster (default: a LocalCluster on this machine, one worker per core: a lockstep run uses about
one core; --scheduler: an existing cluster whose workers have this repository and its build at
the same path), each with its own multicast port, and collects one row per sample into
DIR/results.csv (and DIR/results.parquet when pyarrow is importable): its parameters, exit code,
failing process and log tail, the paper-claims verdict (tools/uvms_claims.py on the run, from
SIM_TRUTH) and the metrics of summary.json. A failed run is a row; the campaign goes on.
DIR/rows.jsonl is written as each sample ends; `--resume` runs only the samples without a row
(and those whose row says the task itself was lost, status `error`). The same spec gives the
same table: every column but the last two (wall_time_s, worker) is deterministic.

`report` writes DIR/report/: report.md (success rates per parameter value, the metrics'
distributions), vs_<parameter>.png (success rate and each metric against the parameter).

The spec (YAML; docs/CAMPAIGNS.md):
  name: paper_currents                  # default: the file's name
  base: ../scenarios/paper_4uvms.yaml   # the scenario (relative to the spec file)
  seed: 1                               # the random draws' seed (default 0)
  duration_s: 240                       # optional: run_scenario.sh --duration
  samples: 1                            # random draws per grid point (default 1)
  overrides: {...}                      # optional: keys set in every sample
  parameters:
    - key: current.amplitude_m_s[0]     # a config key path; a list of paths gets one value
      name: amplitude                   # the column (default: the key)
      grid: [0.0, 0.1, 0.2]             # or distribution: {name: uniform, low: 0, high: 0.6}
    - {key: include, grid: [../params/sensors_poor.yaml]}   # extra files to include
  metrics: [final_object_position_error_m, claims.final_window_max_m]
  success: claims                       # claims (uvms_claims.py) or reach (--reach-only)
  run_options: [--affinity, none]       # extra run_scenario.sh options (default this)
  timeout_s: 3600                       # a sample's wall-time limit
  keep: results                         # results: drop run.lcm and csv/ of a run that ended well; all
Distributions: uniform {low, high}, loguniform {low, high}, normal {mean, std}, lognormal
{mean, sigma}, integers {low, high} (both included), choice {values}.
Exit codes: 0 every sample has its row (failed runs included), 1 some task was lost (status
error: --resume retries it), 2 a bad spec or arguments (naming the file and key), 130
interrupted (--resume goes on).
"""
import argparse
import copy
import difflib
import hashlib
import itertools
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import zlib

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PYTHON = "/usr/bin/python3"
MCAST_GROUP = "239.255.76.67"
# Columns of results.csv that differ between two campaigns of one spec (the rest is identical).
NONDETERMINISTIC = ("wall_time_s", "worker")
FIXED_COLUMNS = ("sample", "run", "status", "exit_code", "failed_process", "success", "claims_failed")
STATUSES_DONE = ("ok", "failed", "timeout")  # a row with these is not run again by --resume
SPEC_KEYS = {"name", "base", "seed", "duration_s", "samples", "overrides", "parameters", "metrics",
             "success", "run_options", "timeout_s", "keep", "description"}
PARAM_KEYS = {"key", "name", "grid", "distribution"}
DISTRIBUTIONS = {"uniform": ("low", "high"), "loguniform": ("low", "high"),
                 "normal": ("mean", "std"), "lognormal": ("mean", "sigma"),
                 "integers": ("low", "high"), "choice": ("values",)}
# Top-level keys of summary.json (tools/uvms_summary.py) a metric may start with.
SUMMARY_KEYS = {"reached_goal", "controlled", "final_object_position_error_m",
                "final_object_orientation_error_rad", "min_obstacle_clearance_m", "collisions",
                "rejected_commands", "max_estimation_error_ratio",
                "estimation_error_ratio_per_vehicle", "max_grasp_constraint_error_m", "sim_time_s",
                "wall_time_s", "real_time_factor", "team_radius_m", "events", "navigation",
                "internal_force", "truth", "final_object_position", "final_object_rpy",
                "truth_samples"}
# Figures of tools/uvms_claims.py's output (metric names claims.*).
CLAIMS_METRICS = {
    "claims.final_window_max_m": (r"final \d+ s \(\d+ samples\): max ([-0-9.e+]+) m", 1),
    "claims.final_window_max_rad": (r"final \d+ s \(\d+ samples\): max [-0-9.e+]+ m / ([-0-9.e+]+) rad", 1),
    "claims.final_10s_median_m": (r"median over the final 10 s: ([-0-9.e+]+) m", 1),
    "claims.final_10s_median_rad": (r"median over the final 10 s: [-0-9.e+]+ m / ([-0-9.e+]+) rad", 1),
}
DEFAULT_METRICS = ["final_object_position_error_m", "final_object_orientation_error_rad",
                   "claims.final_window_max_m", "min_obstacle_clearance_m.team_ball",
                   "max_estimation_error_ratio", "collisions"]


class SpecError(Exception):
    """A bad spec or bad arguments (exit 2); the message names the file and the key."""


# ---- key paths ------------------------------------------------------------------------------

_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[[0-9]+\])*)$")


def parse_path(text):
    """'vehicles[2].controller.load_share' -> ['vehicles', 2, 'controller', 'load_share']."""
    if not isinstance(text, str) or not text:
        raise ValueError("a key path is a non-empty string like current.amplitude_m_s[0]")
    out = []
    for part in text.split("."):
        m = _SEGMENT.match(part)
        if not m:
            raise ValueError(f"'{part}' is not a key (letters, digits, _ and [INDEX] suffixes)")
        out.append(m.group(1))
        out += [int(i) for i in re.findall(r"\[([0-9]+)\]", m.group(2))]
    return out


def format_path(path):
    s = ""
    for p in path:
        s += f"[{p}]" if isinstance(p, int) else (("." if s else "") + p)
    return s


def lookup(tree, path):
    """The value at `path`; raises KeyError(message) naming the first part that is missing."""
    node = tree
    for depth, p in enumerate(path):
        where = format_path(path[:depth]) or "the top level"
        if isinstance(p, int):
            if not isinstance(node, list):
                raise KeyError(f"{where} is not a list")
            if p >= len(node):
                raise KeyError(f"{where} has {len(node)} elements, no [{p}]")
            node = node[p]
        else:
            if not isinstance(node, dict):
                raise KeyError(f"{where} is not a map")
            if p not in node:
                keys = ", ".join(sorted(node)) or "none"
                raise KeyError(f"no '{p}' in {where} (keys there: {keys})")
            node = node[p]
    return node


def set_value(overrides, merged, path, value):
    """Sets `path` to `value` in the override document `overrides` (merged key by key over the
    base by the config loader). Lists are replaced whole by the loader, so a path through a list
    writes the whole list: the one already in `overrides`, else a copy of `merged`'s."""
    first_index = next((i for i, p in enumerate(path) if isinstance(p, int)), None)
    head = path if first_index is None else path[:first_index]
    node = overrides
    for p in head[:-1]:
        if not isinstance(node.get(p), dict):
            node[p] = {}
        node = node[p]
    if first_index is None:
        node[head[-1]] = value
        return
    if not isinstance(node.get(head[-1]), list):
        node[head[-1]] = copy.deepcopy(lookup(merged, head))
    node = node[head[-1]]
    rest = path[first_index:]
    for p in rest[:-1]:
        if isinstance(p, str) and not isinstance(node.get(p), dict):
            node[p] = {}
        node = node[p]
    node[rest[-1]] = value


def kind(v):
    return "list" if isinstance(v, list) else "map" if isinstance(v, dict) else "scalar"


# ---- the spec -------------------------------------------------------------------------------

def plant_binary(build):
    return os.path.join(build, "plant_sim", "uvms_plant")


def print_config(build, path):
    p = subprocess.run([plant_binary(build), "--config", path, "--print-config"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise SpecError(p.stderr.strip() or f"uvms_plant --print-config {path} failed ({p.returncode})")
    return json.loads(p.stdout)


def loader_keys(build, config_path, tmp):
    """Every key path the loaders of the plant and the controllers (and navigation and acoustic
    channel, when built) read or probe on this config (`--check --key-report`)."""
    keys = set()
    progs = [plant_binary(build), os.path.join(build, "vehicle_ctrl", "uvms_ctrl"),
             os.path.join(build, "vehicle_ctrl", "uvms_nav"), os.path.join(build, "plant_sim", "uvms_acomms")]
    for i, prog in enumerate(progs):
        if not os.access(prog, os.X_OK):
            continue
        report = os.path.join(tmp, f"keys{i}.tsv")
        subprocess.run([prog, "--config", config_path, "--check", "--key-report", report],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if os.path.exists(report):
            with open(report) as f:
                keys.update(line.split("\t")[0] for line in f if line.strip())
    return keys


def all_paths(tree, prefix=()):
    yield format_path(list(prefix))
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from all_paths(v, prefix + (k,))
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from all_paths(v, prefix + (i,))


def check_distribution(where, d):
    if not isinstance(d, dict) or "name" not in d:
        raise SpecError(f"{where}: distribution: expected a map with name: one of "
                        f"{', '.join(DISTRIBUTIONS)} and its arguments, got {d!r}")
    name = d["name"]
    if name not in DISTRIBUTIONS:
        raise SpecError(f"{where}: unknown distribution '{name}'; expected one of "
                        f"{', '.join(DISTRIBUTIONS)}")
    args = DISTRIBUTIONS[name]
    extra = set(d) - set(args) - {"name"}
    missing = [a for a in args if a not in d]
    if missing or extra:
        raise SpecError(f"{where}: distribution {name} takes {', '.join(args)}"
                        + (f"; missing {', '.join(missing)}" if missing else "")
                        + (f"; unknown {', '.join(sorted(extra))}" if extra else ""))
    if name == "choice":
        if not isinstance(d["values"], list) or not d["values"]:
            raise SpecError(f"{where}: distribution choice: values must be a non-empty list")
        return
    for a in args:
        if isinstance(d[a], bool) or not isinstance(d[a], (int, float)) or not math.isfinite(d[a]):
            raise SpecError(f"{where}: distribution {name}: {a} must be a finite number, got {d[a]!r}")
    if name in ("uniform", "loguniform", "integers") and not d["low"] < d["high"]:
        raise SpecError(f"{where}: distribution {name}: low ({d['low']}) must be below high ({d['high']})")
    if name == "loguniform" and d["low"] <= 0:
        raise SpecError(f"{where}: distribution loguniform: low must be > 0, got {d['low']}")
    if name == "integers" and (int(d["low"]) != d["low"] or int(d["high"]) != d["high"]):
        raise SpecError(f"{where}: distribution integers: low and high must be integers")
    if name == "normal" and d["std"] < 0 or name == "lognormal" and d["sigma"] < 0:
        raise SpecError(f"{where}: distribution {name}: the spread must be >= 0")


def draw(rng, d):
    n = d["name"]
    if n == "uniform":
        return float(rng.uniform(d["low"], d["high"]))
    if n == "loguniform":
        return float(math.exp(rng.uniform(math.log(d["low"]), math.log(d["high"]))))
    if n == "normal":
        return float(rng.normal(d["mean"], d["std"]))
    if n == "lognormal":
        return float(rng.lognormal(d["mean"], d["sigma"]))
    if n == "integers":
        return int(rng.integers(int(d["low"]), int(d["high"]) + 1))
    return copy.deepcopy(d["values"][int(rng.integers(len(d["values"])))])


def load_spec(spec_path, build):
    """The validated spec: raises SpecError naming the file and the key."""
    spec_path = os.path.abspath(spec_path)
    where = spec_path
    try:
        with open(spec_path) as f:
            raw = yaml.safe_load(f)
    except OSError as e:
        raise SpecError(f"{where}: cannot read the spec: {e.strerror}")
    except yaml.YAMLError as e:
        raise SpecError(f"{where}: not valid YAML: {e}")
    if not isinstance(raw, dict):
        raise SpecError(f"{where}: expected a map with base: and parameters:")
    unknown = set(raw) - SPEC_KEYS
    if unknown:
        raise SpecError(f"{where}: unknown key {', '.join(sorted(unknown))}; the keys of a spec are "
                        f"{', '.join(sorted(SPEC_KEYS))}")
    here = os.path.dirname(spec_path)
    spec = {"file": spec_path, "name": raw.get("name") or os.path.splitext(os.path.basename(spec_path))[0]}
    if not isinstance(raw.get("base"), str):
        raise SpecError(f"{where}: base: give the scenario file to vary (e.g. ../scenarios/paper_4uvms.yaml)")
    spec["base"] = os.path.normpath(os.path.join(here, raw["base"]))
    if not os.path.isfile(spec["base"]):
        raise SpecError(f"{where}: base: no file {spec['base']}")
    for key, default, lo in (("seed", 0, 0), ("samples", 1, 1)):
        v = raw.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise SpecError(f"{where}: {key}: expected an integer >= {lo}, got {v!r}")
        spec[key] = v
    for key, default in (("duration_s", None), ("timeout_s", 3600)):
        v = raw.get(key, default)
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0):
            raise SpecError(f"{where}: {key}: expected a number of seconds > 0, got {v!r}")
        spec[key] = v
    spec["keep"] = raw.get("keep", "results")
    if spec["keep"] not in ("results", "all"):
        raise SpecError(f"{where}: keep: expected results (a finished run keeps its config, truth, summary, "
                        f"claims and logs; run.lcm and csv/ go) or all, got {spec['keep']!r}")
    spec["success"] = raw.get("success", "claims")
    if spec["success"] not in ("claims", "reach"):
        raise SpecError(f"{where}: success: expected claims (every claim of tools/uvms_claims.py) or "
                        f"reach (uvms_claims.py --reach-only), got {spec['success']!r}")
    ro = raw.get("run_options", ["--affinity", "none"])
    if not isinstance(ro, list) or not all(isinstance(x, (str, int, float)) for x in ro):
        raise SpecError(f"{where}: run_options: expected a list of run_scenario.sh options")
    spec["run_options"] = [str(x) for x in ro]
    overrides = raw.get("overrides") or {}
    if not isinstance(overrides, dict):
        raise SpecError(f"{where}: overrides: expected a map of config keys")
    spec["overrides"] = overrides
    metrics = raw.get("metrics", DEFAULT_METRICS)
    if not isinstance(metrics, list) or not metrics:
        raise SpecError(f"{where}: metrics: expected a non-empty list of summary.json keys")
    for m in metrics:
        if not isinstance(m, str) or not (m in CLAIMS_METRICS or m.split(".")[0] in SUMMARY_KEYS):
            raise SpecError(f"{where}: metrics: unknown metric {m!r}; expected a key path of summary.json "
                            f"(top level one of {', '.join(sorted(SUMMARY_KEYS))}) or one of "
                            f"{', '.join(CLAIMS_METRICS)}")
    spec["metrics"] = metrics

    # The base merged with the overrides, by the loader itself.
    with tempfile.TemporaryDirectory(prefix="uvms_campaign_") as tmp:
        probe = os.path.join(tmp, "base.yaml")
        write_sample_yaml(probe, spec["base"], [], overrides, "spec check")
        try:
            merged = print_config(build, probe)
        except SpecError as e:
            raise SpecError(f"{where}: the base scenario with the spec's overrides does not load: {e}")
        params = raw.get("parameters")
        if not isinstance(params, list) or not params:
            raise SpecError(f"{where}: parameters: expected a non-empty list of {{key, grid | distribution}}")
        spec["parameters"], names, loaders = [], set(), None
        for i, p in enumerate(params):
            pw = f"{where}: parameters[{i}]"
            if not isinstance(p, dict) or "key" not in p:
                raise SpecError(f"{pw}: expected a map with key: (a config key path) and grid: or distribution:")
            extra = set(p) - PARAM_KEYS
            if extra:
                raise SpecError(f"{pw}: unknown {', '.join(sorted(extra))}; a parameter has "
                                f"{', '.join(sorted(PARAM_KEYS))}")
            keys = p["key"] if isinstance(p["key"], list) else [p["key"]]
            pw = f"{pw} ({', '.join(map(str, keys))})"
            if ("grid" in p) == ("distribution" in p):
                raise SpecError(f"{pw}: give exactly one of grid: [values] or distribution: {{name: ...}}")
            if "grid" in p and (not isinstance(p["grid"], list) or not p["grid"]):
                raise SpecError(f"{pw}: grid: expected a non-empty list of values")
            if "distribution" in p:
                check_distribution(pw, p["distribution"])
            values = p["grid"] if "grid" in p else (p["distribution"]["values"] if p["distribution"]["name"] == "choice" else [0.0])
            paths = []
            for k in keys:
                if k == "include":
                    if len(keys) != 1:
                        raise SpecError(f"{pw}: include is a parameter of its own")
                    for v in values:
                        if not isinstance(v, str) or not os.path.isfile(os.path.join(here, v)):
                            raise SpecError(f"{pw}: include: no file {v!r} (relative to {here})")
                    paths.append("include")
                    continue
                try:
                    path = parse_path(k)
                except ValueError as e:
                    raise SpecError(f"{pw}: bad key path {k!r}: {e}")
                try:
                    current = lookup(merged, path)
                except KeyError as e:
                    if loaders is None:
                        loaders = loader_keys(build, probe, tmp)
                    if format_path(path) not in loaders:
                        known = sorted(set(all_paths(merged)) | loaders)
                        near = difflib.get_close_matches(format_path(path), known, n=3)
                        raise SpecError(
                            f"{pw}: unknown key path '{k}': {e.args[0]}, and no loader of the stack "
                            f"reads it" + (f"; did you mean {', '.join(near)}?" if near else "")
                            + f". Fix the key, or give its section under overrides: (base {spec['base']})")
                    # A key the loaders read that the base leaves out: the maps on its way are
                    # created, the list elements on its way must exist.
                    last = max((j for j, q in enumerate(path) if isinstance(q, int)), default=None)
                    try:
                        if last is not None:
                            lookup(merged, path[:last + 1])
                    except KeyError as e2:
                        raise SpecError(f"{pw}: key path '{k}': {e2.args[0]}; give the section under overrides:")
                    current = None
                if current is not None:
                    for v in values:
                        if v is not None and kind(v) != kind(current):
                            hint = (f"; set one element, e.g. {k}[0], or give lists of {len(current)}"
                                    if isinstance(current, list) else "")
                            raise SpecError(f"{pw}: key {k} is a {kind(current)} in the base "
                                            f"({json.dumps(current)}), the value {json.dumps(v)} a {kind(v)}{hint}")
                paths.append(path)
            name = str(p.get("name") or keys[0])
            if name in names or name in FIXED_COLUMNS or name in NONDETERMINISTIC or name in metrics:
                raise SpecError(f"{pw}: name {name!r} is used twice (or is a column of the table); give name:")
            names.add(name)
            spec["parameters"].append({"name": name, "keys": keys, "paths": paths,
                                       **({"grid": p["grid"]} if "grid" in p else {"distribution": p["distribution"]})})
        if spec["samples"] > 1 and not any("distribution" in p for p in spec["parameters"]):
            raise SpecError(f"{where}: samples: {spec['samples']} draws per grid point but no parameter has a "
                            f"distribution: the draws would be {spec['samples']} identical runs (vary a seed)")
    spec["merged"] = merged
    return spec


def expand(spec):
    """The samples, in a fixed order: the grid (the first parameter varies slowest), and for each
    grid point `samples` draws of the distributions from numpy's generator seeded by
    (seed, grid point, draw)."""
    import numpy as np
    grid = [p for p in spec["parameters"] if "grid" in p]
    dist = [p for p in spec["parameters"] if "distribution" in p]
    out = []
    for g, point in enumerate(itertools.product(*[p["grid"] for p in grid])):
        for d in range(spec["samples"]):
            rng = np.random.default_rng([spec["seed"], g, d])
            values = {p["name"]: copy.deepcopy(v) for p, v in zip(grid, point)}
            for p in dist:
                values[p["name"]] = draw(rng, p["distribution"])
            out.append({"index": len(out), "values": {p["name"]: values[p["name"]] for p in spec["parameters"]}})
    return out


def sample_document(spec, sample):
    """(extra include files, override document) of one sample."""
    overrides = copy.deepcopy(spec["overrides"])
    includes = []
    here = os.path.dirname(spec["file"])
    for p in spec["parameters"]:
        v = sample["values"][p["name"]]
        for path in p["paths"]:
            if path == "include":
                includes.append(os.path.normpath(os.path.join(here, v)))
            else:
                set_value(overrides, spec["merged"], path, copy.deepcopy(v))
    return includes, overrides


def write_sample_yaml(path, base, includes, overrides, comment):
    doc = {"include": [base] + list(includes)}
    doc.update(overrides)
    text = f"# {comment}\n" + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)
    with open(path, "w") as f:
        f.write(text)
    return text


def fingerprint(spec):
    keep = {k: spec[k] for k in ("name", "base", "seed", "duration_s", "samples", "overrides", "metrics",
                                 "success", "run_options")}
    keep["parameters"] = [{k: v for k, v in p.items() if k != "paths"} for p in spec["parameters"]]
    return hashlib.sha256(json.dumps(keep, sort_keys=True).encode()).hexdigest()


# ---- one sample (on a Dask worker) ----------------------------------------------------------

_running = {}  # Popen of the samples running in this process (local cluster), by sample index
_running_lock = threading.Lock()


def _die_with_parent():
    """In the child: SIGTERM when the thread that started it dies (the worker or the client
    killed): run_scenario.sh then stops every process it started."""
    import ctypes
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def parse_failure(text, run_dir):
    """(failing process, log tail) from run_scenario.sh's output, with the pids and the run
    directory taken out (so that the table is the same in another campaign)."""
    lines = [ln for ln in text.splitlines() if ln.strip()]
    proc = ""
    for ln in lines:
        m = re.match(r"run_scenario\.sh: error: (.+?) \(pid \d+\) (exited|was killed)", ln)
        if m:
            proc = m.group(1)
            break
    if not proc:
        for ln in lines:
            m = re.match(r"(uvms_\w+|run_scenario\.sh|uvms_summary|uvms_log2csv)\b[^:]*: (config )?error", ln)
            if m:
                proc = m.group(1) + (" (config check)" if m.group(2) else "")
                break
    tail = []
    for ln in lines[-12:]:
        ln = re.sub(r"\(pid \d+\)", "(pid *)", ln.replace(run_dir, "RUN"))
        tail.append(ln[:300])
    return proc, " | ".join(tail)


def metric_value(summary, claims_text, name):
    if name in CLAIMS_METRICS:
        m = re.search(CLAIMS_METRICS[name][0], claims_text or "")
        return float(m.group(1)) if m else None
    node = summary
    for p in name.split("."):
        if not isinstance(node, dict) or p not in node:
            return None
        node = node[p]
    if isinstance(node, bool):
        return int(node)
    return node if isinstance(node, (int, float, str)) or node is None else json.dumps(node, sort_keys=True)


def run_sample(task):
    """Runs one sample through scripts/run_scenario.sh and returns its row (a dict)."""
    t0 = time.monotonic()
    rd = task["run_dir"]
    if os.path.isdir(rd):
        shutil.rmtree(rd)  # a sample that is run again (a lost worker, --resume) starts clean
    os.makedirs(rd)
    sample_yaml = os.path.join(rd, "sample.yaml")
    with open(sample_yaml, "w") as f:
        f.write(task["yaml"])
    cmd = [os.path.join(task["root"], "scripts", "run_scenario.sh"), sample_yaml, "--out", rd, "--no-video",
           "--no-plots", "--build-dir", task["build"], "--lcm-url", task["lcm_url"]]
    if task["duration_s"] is not None:
        cmd += ["--duration", str(task["duration_s"])]
    cmd += task["run_options"]
    row = {"sample": task["index"], "run": os.path.relpath(rd, task["out"]), "status": "ok", "exit_code": 0,
           "failed_process": "", "success": 0, "claims_failed": ""}
    row.update(task["values_row"])
    log_path = os.path.join(rd, "run_scenario.log")
    with open(log_path, "w") as log:
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                             preexec_fn=_die_with_parent)
        with _running_lock:
            _running[task["index"]] = p
        try:
            rc = p.wait(timeout=task["timeout_s"])
        except subprocess.TimeoutExpired:
            p.terminate()
            try:
                p.wait(timeout=40)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
            rc = None
        finally:
            with _running_lock:
                _running.pop(task["index"], None)
    with open(log_path, errors="replace") as f:
        text = f.read()
    claims_text = ""
    summary = {}
    if rc != 0:
        row["status"] = "timeout" if rc is None else "failed"
        row["exit_code"] = -1 if rc is None else rc
        row["failed_process"], row["log_tail"] = parse_failure(text, rd)
        if rc is None:
            row["failed_process"] = f"timeout after {task['timeout_s']} s"
    else:
        try:
            with open(os.path.join(rd, "summary.json")) as f:
                summary = json.load(f)
            flag = ["--reach-only"] if task["success"] == "reach" else []
            c = subprocess.run([PYTHON, os.path.join(task["root"], "tools", "uvms_claims.py"), rd] + flag,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            claims_text = c.stdout
            with open(os.path.join(rd, "claims.txt"), "w") as f:
                f.write(claims_text)
            if c.returncode not in (0, 1):
                row["status"], row["exit_code"], row["failed_process"] = "failed", c.returncode, "uvms_claims.py"
                row["log_tail"] = parse_failure(claims_text, rd)[1]
            else:
                row["success"] = int(c.returncode == 0)
                row["claims_failed"] = "; ".join(ln[6:] for ln in claims_text.splitlines() if ln.startswith("FAIL: "))
        except (OSError, ValueError) as e:
            row["status"], row["exit_code"], row["failed_process"] = "failed", 1, "summary.json"
            row["log_tail"] = f"{type(e).__name__}: {e}".replace(rd, "RUN")
    for m in task["metrics"]:
        row[m] = metric_value(summary, claims_text, m) if row["status"] == "ok" else None
    row.setdefault("log_tail", "")
    if task["keep"] == "results" and row["status"] == "ok":
        # The row is made: drop the bulk (run.lcm, csv/: ~60 MB for a paper run), keep the
        # sample, its merged config, truth, belief, summary, claims and logs.
        for bulk in ("run.lcm", "csv", "world.bt"):
            target = os.path.join(rd, bulk)
            if os.path.isdir(target):
                shutil.rmtree(target, ignore_errors=True)
            elif os.path.exists(target):
                os.remove(target)
    row["wall_time_s"] = round(time.monotonic() - t0, 3)
    try:
        from distributed import get_worker
        w = get_worker()
        row["worker"] = f"{os.uname().nodename}/{w.name}"
    except Exception:  # not on a Dask worker (the self-test)
        row["worker"] = os.uname().nodename
    with open(os.path.join(rd, "row.json"), "w") as f:
        json.dump(row, f, indent=1)
    return row


def remote_entry(root):
    """The task a worker runs: this module imported from `root`/tools on the worker (the same
    repository at the same path on every worker), then run_sample. A closure, so that Dask ships
    it by value and the worker needs nothing on its Python path."""
    def entry(task):
        tools = os.path.join(root, "tools")
        if tools not in sys.path:
            sys.path.insert(0, tools)
        import uvms_campaign
        return uvms_campaign.run_sample(task)
    return entry


def stop_running():
    """SIGTERM every sample running in this process (run_scenario.sh stops its processes)."""
    with _running_lock:
        procs = list(_running.values())
    for p in procs:
        try:
            p.terminate()
        except OSError:
            pass
    for p in procs:
        try:
            p.wait(timeout=40)
        except subprocess.TimeoutExpired:
            p.kill()


# ---- the campaign (client) ------------------------------------------------------------------

def columns(spec):
    return (list(FIXED_COLUMNS) + [p["name"] for p in spec["parameters"]] + spec["metrics"]
            + ["log_tail"] + list(NONDETERMINISTIC))


def cell(v):
    if v is None:
        return ""
    if isinstance(v, (list, dict)):
        return json.dumps(v, sort_keys=True)
    return repr(v) if isinstance(v, float) else str(v)


def read_rows(path):
    rows = {}
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                try:
                    r = json.loads(line)
                except ValueError:
                    continue  # a line cut short by a kill
                rows[r["sample"]] = r
    return rows


def write_table(out, spec, rows):
    import csv
    cols = columns(spec)
    tmp = os.path.join(out, "results.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for i in sorted(rows):
            w.writerow([cell(rows[i].get(c)) for c in cols])
    os.replace(tmp, os.path.join(out, "results.csv"))
    try:
        import pyarrow  # noqa: F401
        import pandas as pd
        df = pd.DataFrame([{c: (json.dumps(rows[i].get(c)) if isinstance(rows[i].get(c), (list, dict))
                                else rows[i].get(c)) for c in cols} for i in sorted(rows)], columns=cols)
        df.to_parquet(os.path.join(out, "results.parquet"), index=False)
        return "results.parquet written"
    except ImportError:
        return "no results.parquet: pyarrow is not importable (Debian bookworm has no python3-pyarrow)"


def dry_run(spec, samples, build):
    """Prints the samples and checks each one's config with `uvms_plant --check` (no run)."""
    bad = 0
    with tempfile.TemporaryDirectory(prefix="uvms_campaign_") as tmp:
        for s in samples:
            includes, overrides = sample_document(spec, s)
            path = os.path.join(tmp, f"s{s['index']:05d}.yaml")
            write_sample_yaml(path, spec["base"], includes, overrides, "dry run")
            p = subprocess.run([plant_binary(build), "--config", path, "--check"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
            vals = ", ".join(f"{k}={json.dumps(v)}" for k, v in s["values"].items())
            print(f"sample {s['index']}: {vals}: " + ("config ok" if p.returncode == 0 else
                  "config refused: " + p.stderr.strip().replace(path, "SAMPLE.yaml")))
            bad += p.returncode != 0
    print(f"uvms_campaign: {spec['name']}: {len(samples)} samples, {bad} refused by uvms_plant --check (dry run)")
    return 0


def default_workers():
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:
        return max(1, os.cpu_count() or 1)


def default_port_base(out):
    return 20000 + zlib.crc32(out.encode()) % 20000


def sample_port(base, index, explicit):
    if explicit:
        return base + index
    return 20000 + (base - 20000 + index) % 45000


def cmd_run(a):
    build = os.path.abspath(a.build_dir or os.path.join(ROOT, "build"))
    if not os.access(plant_binary(build), os.X_OK):
        raise SpecError(f"{plant_binary(build)} is not built: cmake --build {build} (or give --build-dir)")
    spec = load_spec(a.spec, build)
    samples = expand(spec)
    if a.dry_run:
        return dry_run(spec, samples, build)
    out = os.path.abspath(a.out)
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    fp = fingerprint(spec)
    meta_path = os.path.join(out, "campaign.json")
    if os.path.exists(meta_path):
        with open(meta_path) as f:
            meta = json.load(f)
        if not a.resume:
            raise SpecError(f"{out} already holds campaign {meta.get('name')!r}: give --resume to finish it, "
                            f"or another --out")
        if meta.get("fingerprint") != fp:
            raise SpecError(f"{a.spec}: the spec differs from the one {out} was started with "
                            f"({meta.get('spec_file')}); --resume needs the same spec, or give another --out")
    n = len(samples)
    port_base = a.port_base if a.port_base is not None else default_port_base(out)
    if a.port_base is not None and not (1024 <= a.port_base and a.port_base + n - 1 <= 65535):
        raise SpecError(f"--port-base {a.port_base}: the {n} samples need ports {a.port_base}..{a.port_base + n - 1} "
                        f"within 1024..65535")
    meta = {"name": spec["name"], "spec_file": spec["file"], "fingerprint": fp, "base": spec["base"],
            "seed": spec["seed"], "samples": n, "columns": columns(spec),
            "parameters": [{k: v for k, v in p.items() if k != "paths"} for p in spec["parameters"]],
            "metrics": spec["metrics"], "success": spec["success"], "duration_s": spec["duration_s"],
            "nondeterministic_columns": list(NONDETERMINISTIC),
            "values": [s["values"] for s in samples]}
    with open(meta_path + ".tmp", "w") as f:
        json.dump(meta, f, indent=1)
    os.replace(meta_path + ".tmp", meta_path)
    shutil.copyfile(spec["file"], os.path.join(out, "spec.yaml"))
    rows_path = os.path.join(out, "rows.jsonl")
    rows = read_rows(rows_path)
    todo = [s for s in samples if rows.get(s["index"], {}).get("status") not in STATUSES_DONE]
    print(f"uvms_campaign: {spec['name']}: {n} samples, {n - len(todo)} with a row, {len(todo)} to run", flush=True)
    if not todo:
        msg = write_table(out, spec, rows)
        print(f"uvms_campaign: {out}/results.csv ({msg})")
        return 0

    tasks = []
    for s in todo:
        includes, overrides = sample_document(spec, s)
        rd = os.path.join(out, "runs", f"s{s['index']:05d}")
        vals = ", ".join(f"{k}={json.dumps(v)}" for k, v in s["values"].items())
        doc = {"include": [spec["base"]] + includes}
        doc.update(overrides)
        text = (f"# campaign {spec['name']}, sample {s['index']}: {vals}\n"
                + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100))
        tasks.append({"index": s["index"], "run_dir": rd, "out": out, "yaml": text, "root": ROOT, "build": build,
                      "lcm_url": f"udpm://{MCAST_GROUP}:{sample_port(port_base, s['index'], a.port_base is not None)}?ttl=0",
                      "duration_s": spec["duration_s"], "run_options": spec["run_options"],
                      "timeout_s": spec["timeout_s"], "success": spec["success"], "metrics": spec["metrics"],
                      "values_row": s["values"], "keep": spec["keep"]})

    import logging
    from distributed import Client, LocalCluster, wait
    cluster = None
    if a.scheduler:
        try:
            client = Client(a.scheduler, timeout=30)
        except OSError as e:
            raise SpecError(f"--scheduler {a.scheduler}: cannot connect: {e}")
        nworkers = len(client.scheduler_info()["workers"])
        where = f"the Dask scheduler {a.scheduler} ({nworkers} workers)"
    else:
        nworkers = min(a.workers or default_workers(), len(todo))
        # Threads: the work of a sample is in its processes (run_scenario.sh), not in Python.
        cluster = LocalCluster(n_workers=nworkers, threads_per_worker=1, processes=False,
                               dashboard_address=":0", silence_logs=logging.ERROR)  # any free port
        client = Client(cluster)
        where = f"a LocalCluster of {nworkers} workers"
    print(f"uvms_campaign: running on {where}; runs in {out}/runs", flush=True)

    interrupted = []
    def on_term(signum, frame):
        interrupted.append(signum)
        raise KeyboardInterrupt
    old_term = signal.signal(signal.SIGTERM, on_term)
    entry = remote_entry(ROOT)
    token = fp[:8] + "-" + hashlib.sha1(f"{time.time()}{os.getpid()}".encode()).hexdigest()[:8]
    futures = {}
    counts = {"failed": 0, "met": 0, "lost": 0}
    bar = None
    rc = 0
    try:
        for t in tasks:
            f = client.submit(entry, t, key=f"uvms-sample-{t['index']:05d}-{token}", pure=False)
            futures[f] = t
        from tqdm import tqdm
        bar = tqdm(total=n, initial=n - len(todo), unit="run", file=sys.stderr, dynamic_ncols=True,
                   disable=a.no_progress, mininterval=0.5, desc=spec["name"])
        pending = set(futures)
        with open(rows_path, "a") as rows_file:
            while pending:
                try:
                    done, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
                except Exception as e:  # no sample ended within the second
                    if "Timeout" not in type(e).__name__:
                        raise
                    done = set()
                for f in done:
                    t = futures[f]
                    try:
                        row = f.result()
                    except Exception as e:  # the task itself was lost (e.g. a worker died each time)
                        row = {"sample": t["index"], "run": os.path.relpath(t["run_dir"], out), "status": "error",
                               "exit_code": -1, "failed_process": "dask task",
                               "log_tail": f"{type(e).__name__}: {e}"[:600], **t["values_row"]}
                    rows[row["sample"]] = row
                    rows_file.write(json.dumps(row, sort_keys=True) + "\n")
                    rows_file.flush()
                    os.fsync(rows_file.fileno())
                    counts["failed"] += row["status"] in ("failed", "timeout")
                    counts["lost"] += row["status"] == "error"
                    counts["met"] += row.get("success") == 1
                    bar.update(1)
                    if a.no_progress:
                        print(f"uvms_campaign: sample {row['sample']}: {row['status']}"
                              + (f" (exit {row['exit_code']}, {row['failed_process']})" if row["status"] != "ok" else
                                 f", claims {'met' if row.get('success') else 'not met'}"), flush=True)
                try:
                    # A worker holds more tasks than it has threads: count what its threads run.
                    threads = client.nthreads()
                    running = sum(min(len(v), threads.get(w, 1)) for w, v in client.processing().items())
                except Exception:
                    running = -1
                bar.set_postfix_str(f"running {running}, failed {counts['failed']}, lost {counts['lost']}, "
                                    f"claims met {counts['met']}", refresh=False)
    except KeyboardInterrupt:
        rc = 130
        if bar is not None:
            bar.close()
        print(f"uvms_campaign: interrupted ({'SIGTERM' if interrupted else 'Ctrl-C'}): stopping the runs; "
              f"{len(rows)} of {n} samples have a row; `uvms_campaign run {a.spec} --out {a.out} --resume` "
              f"goes on", file=sys.stderr, flush=True)
        for f in futures:
            f.cancel()
        stop_running()
    finally:
        signal.signal(signal.SIGTERM, old_term)
        if bar is not None:
            bar.close()
        try:
            client.close()
            if cluster is not None:
                cluster.close()
        except Exception:
            pass
    msg = write_table(out, spec, rows)
    ran = [r for r in rows.values()]
    print(f"uvms_campaign: {spec['name']}: {len(ran)}/{n} rows: "
          f"{sum(r['status'] == 'ok' for r in ran)} ran, {sum(r['status'] in ('failed', 'timeout') for r in ran)} failed, "
          f"{sum(r['status'] == 'error' for r in ran)} lost; claims met {sum(r.get('success') == 1 for r in ran)}; "
          f"{out}/results.csv ({msg})", flush=True)
    if rc == 0 and any(r["status"] == "error" for r in ran):
        rc = 1
    return rc


# ---- self-test ------------------------------------------------------------------------------

def self_test():
    ok = True
    def check(cond, what):
        nonlocal ok
        ok &= bool(cond)
        print(f"uvms_campaign self-test: {'ok' if cond else 'FAILED'}: {what}")
    check(parse_path("vehicles[2].controller.load_share") == ["vehicles", 2, "controller", "load_share"],
          "parse_path with a list index")
    check(format_path(["current", "amplitude_m_s", 0]) == "current.amplitude_m_s[0]", "format_path")
    for bad in ("a..b", "a[x]", "1a", "a[0", ""):
        try:
            parse_path(bad)
            check(False, f"parse_path refuses {bad!r}")
        except ValueError:
            check(True, f"parse_path refuses {bad!r}")
    merged = {"current": {"amplitude_m_s": [0.3, 0.3, 0.0], "model": "sinusoidal"},
              "vehicles": [{"name": "A", "role": "leader"}, {"name": "B"}]}
    o = {}
    set_value(o, merged, ["current", "amplitude_m_s", 0], 0.5)
    set_value(o, merged, ["current", "amplitude_m_s", 1], 0.6)
    set_value(o, merged, ["vehicles", 1, "controller", "load_share"], 0.25)
    set_value(o, merged, ["object", "mass_kg"], 21.0)
    check(o == {"current": {"amplitude_m_s": [0.5, 0.6, 0.0]},
                "vehicles": [{"name": "A", "role": "leader"}, {"name": "B", "controller": {"load_share": 0.25}}],
                "object": {"mass_kg": 21.0}}, "set_value writes whole lists, maps key by key")
    check(merged["current"]["amplitude_m_s"] == [0.3, 0.3, 0.0], "set_value leaves the merged base alone")
    try:
        lookup(merged, ["current", "amplitud"])
        check(False, "lookup names a missing key")
    except KeyError as e:
        check("no 'amplitud' in current" in e.args[0], "lookup names a missing key")
    spec = {"seed": 3, "samples": 4, "parameters": [
        {"name": "a", "grid": [1, 2]},
        {"name": "u", "distribution": {"name": "uniform", "low": 0.0, "high": 0.5}},
        {"name": "k", "distribution": {"name": "integers", "low": 1, "high": 3}},
        {"name": "c", "distribution": {"name": "choice", "values": ["x", "y"]}}]}
    s1, s2 = expand(spec), expand(spec)
    check(len(s1) == 8 and s1 == s2, "expand: 2 grid points x 4 draws, the same twice")
    check(all(0.0 <= s["values"]["u"] < 0.5 and s["values"]["k"] in (1, 2, 3) and s["values"]["c"] in ("x", "y")
              for s in s1), "draws within their distributions")
    check(len({s["values"]["u"] for s in s1}) == 8, "every draw its own")
    spec["seed"] = 4
    check(expand(spec) != s1, "another seed, other draws")
    for d, good in (({"name": "gauss", "mean": 0}, False), ({"name": "uniform", "low": 1, "high": 0}, False),
                    ({"name": "normal", "mean": 0}, False), ({"name": "normal", "mean": 0, "std": 1}, True),
                    ({"name": "integers", "low": 0.5, "high": 3}, False), ({"name": "choice", "values": []}, False)):
        try:
            check_distribution("x", d)
            check(good, f"check_distribution accepts {d}")
        except SpecError as e:
            check(not good and str(e).startswith("x: "), f"check_distribution refuses {d}: {e}")
    text = ("run_scenario.sh: error: uvms_ctrl --vehicle UVMS1 (pid 4242) was killed by signal SIGKILL (code 137); "
            "last lines of its log:\n/tmp/c/runs/s00001/logs/UVMS1.log: tick 12\n")
    proc, tail = parse_failure(text, "/tmp/c/runs/s00001")
    check(proc == "uvms_ctrl --vehicle UVMS1" and "(pid *)" in tail and "RUN/logs" in tail and "4242" not in tail,
          f"parse_failure: {proc!r}, {tail!r}")
    proc, _ = parse_failure("uvms_plant: config error: x.yaml: object.mass_kg: expected > 0\n", "/x")
    check(proc == "uvms_plant (config check)", f"parse_failure of a config error: {proc!r}")
    check(metric_value({"a": {"b": 2.5}, "r": True}, "", "a.b") == 2.5 and metric_value({"r": True}, "", "r") == 1,
          "metric_value")
    claims = "x: final 30 s (300 samples): max 0.0213 m / 0.0200 rad; ...\nmedian over the final 10 s: 0.0100 m / 0.0050 rad\n"
    check(metric_value({}, claims, "claims.final_window_max_rad") == 0.02 and
          metric_value({}, claims, "claims.final_10s_median_m") == 0.01, "claims metrics")
    check(sample_port(20000, 3, True) == 20003 and 20000 <= sample_port(64990, 10, False) < 65000, "ports")
    print(f"uvms_campaign self-test: {'all ok' if ok else 'FAILED'}")
    return 0 if ok else 1


def main(argv=None):
    ap = argparse.ArgumentParser(prog="uvms_campaign", description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--self-test", action="store_true", help="unit checks of the spec and the table (no runs)")
    sub = ap.add_subparsers(dest="cmd")
    r = sub.add_parser("run", help="run a campaign")
    r.add_argument("spec")
    r.add_argument("--out", required=True, help="the campaign directory")
    g = r.add_mutually_exclusive_group()
    g.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    g.add_argument("--scheduler", help="an existing Dask scheduler, e.g. tcp://HOST:8786")
    r.add_argument("--resume", action="store_true", help="finish the campaign in --out (samples without a row)")
    r.add_argument("--build-dir", help="the build (default: build/ of this repository; the same path on every worker)")
    r.add_argument("--port-base", type=int, help="sample i runs on UDP port P+i (default: from the --out path)")
    r.add_argument("--no-progress", action="store_true", help="a line per sample instead of the progress bar")
    r.add_argument("--dry-run", action="store_true", help="print the samples, check each config, run nothing")
    p = sub.add_parser("report", help="report.md and plots of a campaign")
    p.add_argument("dir")
    a = ap.parse_args(argv)
    try:
        if a.self_test:
            return self_test()
        if a.cmd == "run":
            if a.workers is not None and a.workers < 1:
                raise SpecError(f"--workers {a.workers}: expected >= 1")
            return cmd_run(a)
        if a.cmd == "report":
            from uvms_campaign_report import cmd_report  # the report (matplotlib) only when asked
            return cmd_report(a)
        ap.print_help(sys.stderr)
        return 2
    except SpecError as e:
        print(f"uvms_campaign: error: {e}", file=sys.stderr)
        return 2
