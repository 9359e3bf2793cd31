#!/usr/bin/python3
"""Writes DIR/summary.json, the figures of a run a user reads first, from DIR/csv/*.csv.

  uvms_summary.py --run DIR --config CONFIG [--plant UVMS_PLANT] --lcm-url URL --wall-time S
  uvms_summary.py --self-test [--plant UVMS_PLANT]

DIR/csv/ is what `uvms_log2csv DIR/run.lcm DIR/csv` wrote (one CSV per channel); CONFIG the
scenario the run used, merged (its `include:` files resolved) by the loader of the processes:
`uvms_plant --config CONFIG --print-config` (the binary: --plant, else $UVMS_PLANT, else
build/plant_sim/uvms_plant of this repository; exit 2 with a clear message when it is missing).
Needs SIM_TRUTH.csv and every follower's <V>_CTRL.csv; SIM_TICK.csv and SIM_EVENT.csv are used
when present. Exit codes: 0 written, 2 bad arguments or config, or a CSV it needs missing,
empty, truncated or corrupted (the message names the file).

Keys of summary.json (SI units, angles in rad):
  reached_goal                    final position error < 0.05 m and orientation error < 0.05 rad
  controlled                      "object", or without an object the leader's end effector
                                  (its pose from <V>_CTRL x_object): what the final_object_*
                                  figures below measure
  final_object_position_error_m   |p_WO(t_end) - p_goal|
  final_object_orientation_error_rad  angle of R_final^T R_goal (rpy ZYX)
  min_obstacle_clearance_m        {team_ball: min over t and spheres of |p_WO - c| - r - R
                                   (null without spheres), per_body: {object, <V>...}: min over
                                   t of SIM_TRUTH's object_clearance / vehicle_clearance}
  collisions                      last collision_count
  rejected_commands               last rejected_cmd_count
  max_estimation_error_ratio      max over followers, axes, t of |estimation_error_j| / rho_j
                                  (null without followers); per vehicle in
                                  estimation_error_ratio_per_vehicle
  max_grasp_constraint_error_m    max over t of max_grasp_error
  sim_time_s, wall_time_s, real_time_factor (sim / wall)
  vehicles, obstacles [{center, radius}] (world.spheres), goal {position, rpy} (leader's
  mission), team_radius_m (+ team_radius_source: "mission" or "computed"), lcm_url,
  events {code: count} (SIM_EVENT.csv; {} without it), plus scenario, config, goal_tolerance,
  final_object_position, final_object_rpy, truth_samples.
  deadline_misses                 real-time runs (null in lockstep): from the plant's SIM_EVENT
                                  REALTIME_REPORT at the end of the run: physics_late_ticks (a
                                  tick whose physics ended after the next tick was due) of ticks,
                                  commands_late {<V>: ticks whose command had not arrived when
                                  the physics started} and commands_late_total, achieved_speed,
                                  target_speed, slowest_window_speed (over 5 s of wall time),
                                  cannot_keep_real_time (the plant said so: REALTIME_OVERRUN),
                                  controller_skipped_ticks {<V>: ticks a controller never stepped,
                                  from DIR/logs/<V>.log}
"""
import argparse
import csv
import glob
import json
import math
import os
import re
import subprocess
import sys

# The process that started this one, taken before the slow imports (numpy): --wait-for ends when
# it is gone, also if it died while this one was still loading.
STARTED_BY = os.getppid()

import numpy as np

POSITION_TOLERANCE_M = 0.05
ORIENTATION_TOLERANCE_RAD = 0.05
ROLE_LEADER = 0  # ctrl_status_t.ROLE_LEADER
ROLE_FOLLOWER = 1  # ctrl_status_t.ROLE_FOLLOWER


class SummaryError(Exception):
    """A problem with the run's data (exit 1)."""


class ConfigProblem(Exception):
    """A problem with the config or the arguments (exit 2)."""


# ---- config: merged by the C++ loader (`uvms_plant --print-config`), not here ---------------

def default_plant():
    """The uvms_plant of the build directory next to this script's repository (build/)."""
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    return os.path.join(repo, "build", "plant_sim", "uvms_plant")


def merged_config(path, plant=None):
    """The merged config of the scenario `path` (its includes resolved by common/config, the
    loader every process uses): the JSON of `uvms_plant --config PATH --print-config`, numbers
    as numbers, true/false as booleans, other scalars as strings (Node::ToJson, config.h).
    `plant`: the uvms_plant binary (default: $UVMS_PLANT, else build/plant_sim/uvms_plant of
    this repository)."""
    plant = plant or os.environ.get("UVMS_PLANT") or default_plant()
    if not (os.path.isfile(plant) and os.access(plant, os.X_OK)):
        raise ConfigProblem(f"{plant}: no uvms_plant binary there, and the config is merged by "
                            "it (`uvms_plant --print-config`); build it (cmake --build build "
                            "--target uvms_plant) or give its path with --plant")
    try:
        p = subprocess.run([plant, "--config", path, "--print-config"], capture_output=True,
                           text=True, check=False)
    except OSError as e:
        raise ConfigProblem(f"{plant}: cannot run it: {e}") from e
    if p.returncode != 0:
        why = p.stderr.strip() or f"exit code {p.returncode}"
        raise ConfigProblem(f"{path}: {why}")
    try:
        cfg = json.loads(p.stdout)
    except ValueError as e:
        raise ConfigProblem(f"{plant} --print-config printed no valid JSON ({e}); a uvms_plant "
                            "from an older build? rebuild it") from e
    if not isinstance(cfg, dict):
        raise ConfigProblem(f"{path}: expected a map of settings at the top level")
    return cfg


def get(cfg, dotted, default=None, required=True):
    node = cfg
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            if required and default is None:
                raise ConfigProblem(f"config has no key '{dotted}'")
            return default
        node = node[part]
    return node


def num(x, what):
    """A number of the config (a float, or a string of one from a hand-written dict)."""
    try:
        return float(x)
    except (TypeError, ValueError) as e:
        raise ConfigProblem(f"config key '{what}': expected a number, got {x!r}") from e


def nums(x, n, what):
    if not isinstance(x, list) or len(x) != n:
        raise ConfigProblem(f"config key '{what}': expected a list of {n} numbers, got {x!r}")
    return [num(v, what) for v in x]


def vehicles_of(cfg):
    """[(name, role)] in config order; defaults as in vehicle_ctrl/src/controller_config.cc."""
    vs = get(cfg, "vehicles")
    if not isinstance(vs, list) or not vs:
        raise ConfigProblem("config key 'vehicles': expected a list of vehicles")
    out = []
    for i, v in enumerate(vs):
        name = str(v.get("name", f"UVMS{i}"))
        role = str(v.get("role", "leader" if i == 0 else "follower"))
        out.append((name, role, v))
    return out


def obstacles_of(cfg):
    spheres = get(cfg, "world.spheres", default=[], required=False) or []
    out = []
    for i, s in enumerate(spheres):
        out.append({"center": nums(s.get("center_m"), 3, f"world.spheres[{i}].center_m"),
                    "radius": num(s.get("radius_m"), f"world.spheres[{i}].radius_m")})
    return out


# ---- kinematics --------------------------------------------------------------------------------

def rot_rpy(rpy):
    """R = Rz(yaw) Ry(pitch) Rx(roll), the paper's eq. (1) (ZYX)."""
    r, p, y = rpy
    cr, sr = math.cos(r), math.sin(r)
    cp, sp = math.cos(p), math.sin(p)
    cy, sy = math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def rotation_angle(R):
    """Angle of a rotation matrix [rad], accurate near 0 and pi."""
    s = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    c = 0.5 * (np.trace(R) - 1.0)
    return float(math.atan2(s, c))


def dh_transform(a, alpha, d, theta):
    """Classic DH: A = Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def arm_points_in_body(arm, q):
    """[p_BM, p_B1, ..., p_Bn, p_BE] in the body frame for joint angles q [rad]: the mount, the
    origin of each DH frame and the end effector (uvms_log2mcap draws the arm through them).

    Mirrors math::ForwardKinematics of common/src/uvms_kinematics.cc with the vehicle at the
    origin: X_BE = X_BM A1(q1) A2(q2) A3(q3) A4(q4) X_4E, X_BM from arm_model.mount_position_m
    and mount_rotation (3 rows of 3, as common/config/src/models.cc reads it), X_4E a pure
    translation by tool_offset_m. Keep the two in step.
    """
    X = np.eye(4)
    X[:3, :3] = np.array([nums(row, 3, "arm_model.mount_rotation")
                          for row in arm["mount_rotation"]])
    X[:3, 3] = nums(arm["mount_position_m"], 3, "arm_model.mount_position_m")
    dh = arm["dh"]
    if not isinstance(dh, list) or len(dh) != len(q):
        raise ConfigProblem(f"config key 'arm_model.dh': expected {len(q)} DH rows")
    points = [X[:3, 3].copy()]
    for k, row in enumerate(dh):
        theta = q[k] + num(row["theta_offset"], "dh.theta_offset")
        X = X @ dh_transform(num(row["a"], "dh.a"), num(row["alpha"], "dh.alpha"),
                             num(row["d"], "dh.d"), theta)
        points.append(X[:3, 3].copy())
    X_4E = np.eye(4)
    X_4E[:3, 3] = nums(arm.get("tool_offset_m", [0.0, 0.0, 0.0]), 3, "arm_model.tool_offset_m")
    points.append((X @ X_4E)[:3, 3])
    return points


def end_effector_in_body(arm, q):
    """p_BE_B, the end effector in the body frame for joint angles q [rad]."""
    return arm_points_in_body(arm, q)[-1]


def team_radius(cfg, leader):
    """(R [m], source): the mission's team_radius_m, else as vehicle_ctrl/src/controller_config.cc
    computes it: R = r_o + r_bar (paper Sec. II.C), r_o = half the object box diagonal, r_bar =
    |end effector to CoG| at the nominal joints + half the hull diagonal."""
    mission = leader.get("mission") or {}
    if "team_radius_m" in mission:
        return num(mission["team_radius_m"], "mission.team_radius_m"), "mission"
    arm = get(cfg, "arm_model")
    m = len(arm["dh"])  # the arm's joints: one per DH row
    q = nums(leader["joints_rad"], m, "joints_rad") if "joints_rad" in leader else \
        nums(arm["nominal_joints_rad"], m, "arm_model.nominal_joints_rad")
    ee_to_cog = float(np.linalg.norm(end_effector_in_body(arm, q)))
    hull = 0.5 * float(np.linalg.norm(nums(get(cfg, "vehicle_model.hull_size_m"), 3,
                                           "vehicle_model.hull_size_m")))
    obj = get(cfg, "object", required=False)
    r_o = 0.5 * float(np.linalg.norm(nums(obj["size_m"], 3, "object.size_m"))) if obj else 0.0
    return r_o + ee_to_cog + hull, "computed"


# ---- CSV -----------------------------------------------------------------------------------

def read_csv(path):
    """{column: numpy float array, or list of str for quoted (string) columns}, row count.

    uvms_log2csv quotes strings and nothing else, so QUOTE_NONNUMERIC gives floats for numbers
    (nan and inf included) and str for strings. The common case (every row with the header's
    cell count, string columns quoted in every row, no empty cell) is parsed by numpy's C reader
    (np.loadtxt: the same exact conversion, the same arrays); anything else by the csv module,
    whose errors name the line."""
    broken = (f"{path}: truncated or corrupted (not as uvms_log2csv writes it); export it again: "
              "uvms_log2csv RUN/run.lcm RUN/csv")
    cached = _read_npy(path)
    if cached is not None:
        return cached
    try:
        with open(path, newline="", encoding="utf-8") as f:
            header = f.readline().rstrip("\r\n").split(",")
            body = f.read()
        lines = body.splitlines()
        fast = _read_csv_fast(header, lines) if lines else None
        if fast is not None:
            return fast, len(lines)
        rows = list(csv.reader(lines, quoting=csv.QUOTE_NONNUMERIC))
        for i, r in enumerate(rows):
            if len(r) != len(header):
                raise ValueError(f"line {i + 2} has {len(r)} cells, the header {len(header)}")
        cols = {}
        for k, name in enumerate(header):
            values = [r[k] for r in rows]
            if values and isinstance(values[0], str):
                cols[name] = [str(v) for v in values]
            else:
                cols[name] = np.array(values, dtype=float)
    except (csv.Error, ValueError, UnicodeDecodeError) as e:
        raise SummaryError(f"{broken} ({e})") from e
    return cols, len(rows)


def npy_paths(path):
    """(DIR/.npy/<file>.npy, DIR/.npy/<file>.json) of a CSV DIR/<file> (uvms_log2csv --npy)."""
    d, f = os.path.split(path)
    base = os.path.join(d, ".npy", f)
    return base + ".npy", base + ".json"


def _read_npy(path):
    """The columns of read_csv from the binary copy uvms_log2csv --npy wrote beside the CSV
    (DIR/.npy/<file>.npy and .json: the numbers parsed back from the CSV's own text), or None
    when there is none or it is not that of this CSV (size, mtime or header differ; then the
    text is read)."""
    npy, meta = npy_paths(path)
    try:
        with open(meta, encoding="utf-8") as f:
            m = json.load(f)
        st = os.stat(path)
        if st.st_size != m["csv_size"] or st.st_mtime_ns != m["csv_mtime_ns"]:
            return None
        with open(path, encoding="utf-8") as f:
            header = f.readline().rstrip("\r\n").split(",")
        names, n = m["columns"], int(m["rows"])
        strings = m["strings"]
        if header != names:
            return None
        data = np.load(npy, allow_pickle=False)
        if data.dtype != np.float64 or data.shape != (n, len(names)) or \
                not data.flags.f_contiguous or \
                any(len(v) != n for v in strings.values()):
            return None
    except (OSError, ValueError, KeyError, TypeError):
        return None
    cols = {}
    for k, name in enumerate(names):
        cols[name] = [str(v) for v in strings[name]] if name in strings else data[:, k]
    return cols, n


def _read_csv_fast(header, lines):
    """The columns of read_csv by np.loadtxt, or None when the rows are not the common case
    (then the csv module reads them)."""
    cells = lines[0].split(",")
    if len(cells) != len(header) or any(c.count('"') not in (0, 2) for c in cells):
        return None
    strings = [k for k, c in enumerate(cells) if c.startswith('"')]
    numbers = [k for k in range(len(header)) if not cells[k].startswith('"')]
    commas = len(header) - 1
    if any(line.count(",") != commas for line in lines):
        return None
    try:
        cols = {}
        if numbers:
            data = np.loadtxt(lines, delimiter=",", dtype=float, usecols=numbers, ndmin=2,
                              quotechar='"' if strings else None, comments=None)
            for j, k in enumerate(numbers):
                cols[header[k]] = np.ascontiguousarray(data[:, j])
        if strings:
            text = np.loadtxt(lines, delimiter=",", dtype=str, usecols=strings, ndmin=2, quotechar='"',
                              comments=None)
            for j, k in enumerate(strings):
                if any(line.split(",")[k][:1] != '"' for line in lines[:1]):
                    return None
                cols[header[k]] = [str(v) for v in text[:, j]]
    except ValueError:
        return None
    return {name: cols[name] for name in header}


def plugin_vehicles(run_dir):
    """The vehicles whose controller was one of the user's own (run_scenario.sh --controller,
    named so in DIR/pids.txt): they may publish no <V>_CTRL."""
    found = set()
    try:
        with open(os.path.join(run_dir, "pids.txt")) as f:
            for line in f:
                if "(--controller) --vehicle " in line:
                    found.add(line.rsplit("--vehicle ", 1)[1].strip())
    except OSError:
        pass
    return found


def need_csv(csv_dir, channel, why):
    path = os.path.join(csv_dir, channel + ".csv")
    if not os.path.isfile(path):
        raise SummaryError(f"{path} not found: needed for {why}. Does the run have a {channel} "
                           f"channel, and did `uvms_log2csv RUN/run.lcm RUN/csv` run?")
    cols, n = read_csv(path)
    if n == 0:
        raise SummaryError(f"{path} has no rows: the log holds no {channel} message")
    return cols


def column(cols, name, path):
    if name not in cols:
        raise SummaryError(f"{path}: no column '{name}' (written by an older uvms_log2csv or "
                           "another message type?)")
    return cols[name]


def finite(x):
    """JSON has no NaN or Infinity: those become null."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


# ---- navigation and internal force --------------------------------------------------------------

def navigation_summary(cfg, csv_dir, truth, truth_names, leader_name):
    """How far each vehicle's navigation (<V>_NAV) was from the truth (SIM_TRUTH at the same
    utime), the leader's own error of the object pose (<V>_CTRL x_object against SIM_TRUTH: what
    no controller can see), and the internal (squeeze) force between the robots: at each tick,
    the rms over the vehicles of |f_i - mean_j f_j|, f_i the F/T force each one measured, in W
    (<V>_CTRL measured_wrench), i.e. the part of the grasp forces that cancels in the object."""
    source = str(get(cfg, "sensors.nav.source", default="plant", required=False))
    t_u = np.rint(truth["utime"]).astype(np.int64)
    row_of = {int(u): i for i, u in enumerate(t_u)}
    per_vehicle = {}
    for vi, name in enumerate(truth_names):
        path = os.path.join(csv_dir, f"{name}_NAV.csv")
        if not os.path.isfile(path):
            continue
        nav, n = read_csv(path)
        if n == 0:
            continue
        rows, idx = [], []
        for k, u in enumerate(np.rint(nav["utime"]).astype(np.int64)):
            if int(u) in row_of:
                rows.append(row_of[int(u)])
                idx.append(k)
        if not rows:
            continue
        p_nav = np.stack([nav[f"position_{j}"][idx] for j in range(3)], axis=1)
        p_true = np.stack([truth[f"vehicle_position_{vi}_{j}"][rows] for j in range(3)], axis=1)
        e = p_nav - p_true
        dyaw = nav["rpy_2"][idx] - truth[f"vehicle_rpy_{vi}_2"][rows]
        dyaw = (dyaw + math.pi) % (2.0 * math.pi) - math.pi
        norm = np.linalg.norm(e, axis=1)
        per_vehicle[name] = {
            "position_error_rms_m": finite(np.sqrt(np.mean(norm ** 2))),
            "position_error_max_m": finite(np.max(norm)),
            "horizontal_error_rms_m": finite(np.sqrt(np.mean(np.sum(e[:, :2] ** 2, axis=1)))),
            "depth_error_rms_m": finite(np.sqrt(np.mean(e[:, 2] ** 2))),
            "heading_error_rms_rad": finite(np.sqrt(np.mean(dyaw ** 2))),
            "final_position_error_m": finite(norm[-1]),
        }
    out = {"source": source, "per_vehicle": per_vehicle}
    worst = [v["position_error_rms_m"] for v in per_vehicle.values() if v["position_error_rms_m"] is not None]
    out["max_position_error_rms_m"] = finite(max(worst)) if worst else None
    # The leader's own error of the object pose at its last tick.
    path = os.path.join(csv_dir, f"{leader_name}_CTRL.csv")
    if os.path.isfile(path) and "object_position_0" in truth:
        ctrl, n = read_csv(path)
        us = np.rint(ctrl["utime"]).astype(np.int64) if n else []
        last = [k for k, u in enumerate(us) if int(u) in row_of]
        if last:
            k, r = last[-1], row_of[int(us[last[-1]])]
            pb = np.array([ctrl[f"x_object_{j}"][k] for j in range(3)])
            pt = np.array([truth[f"object_position_{j}"][r] for j in range(3)])
            Rb = rot_rpy([ctrl[f"x_object_{j}"][k] for j in range(3, 6)])
            Rt = rot_rpy([truth[f"object_rpy_{j}"][r] for j in range(3)])
            out["leader"] = leader_name
            out["leader_final_object_error_m"] = finite(np.linalg.norm(pb - pt))
            out["leader_final_object_error_rad"] = finite(rotation_angle(Rb.T @ Rt))
    return out


def internal_force_summary(csv_dir, names):
    forces, rows = {}, {}
    for name in names:
        path = os.path.join(csv_dir, f"{name}_CTRL.csv")
        if not os.path.isfile(path):
            return None
        ctrl, n = read_csv(path)
        if n == 0 or "measured_wrench_0" not in ctrl:
            return None
        forces[name] = np.stack([ctrl[f"measured_wrench_{j}"] for j in range(3)], axis=1)
        # utime -> its row (the last one of a utime logged twice)
        rows[name] = {int(u): k for k, u in enumerate(np.rint(ctrl["utime"]).astype(np.int64))}
    if len(forces) < 2:
        return None
    common = sorted(set.intersection(*[set(r) for r in rows.values()]))
    if not common:
        return None
    # f[t, vehicle, axis]; per tick the same operations, in the same order, as one tick at a
    # time: the mean over the vehicles, the squares summed over the axes, their mean.
    f = np.stack([forces[nm][[rows[nm][u] for u in common]] for nm in names], axis=1)
    q = np.sqrt(np.mean(np.sum((f - f.mean(axis=1, keepdims=True)) ** 2, axis=2), axis=1))
    return {"rms_n": finite(np.sqrt(np.mean(q ** 2))),
            "median_n": finite(np.median(q)), "p95_n": finite(np.percentile(q, 95)),
            "max_n": finite(np.max(q)), "ticks": len(q)}


# ---- summary ---------------------------------------------------------------------------------

def summarize(run_dir, config_path, lcm_url, wall_time, plant=None, cfg=None):
    """The figures of the run in run_dir. `cfg`: the merged config (default: merged_config of
    config_path with `plant`)."""
    if cfg is None:
        cfg = merged_config(config_path, plant)
    vehicles = vehicles_of(cfg)
    leaders = [v for v in vehicles if v[1] == "leader"]
    if not leaders:
        raise ConfigProblem(f"{config_path}: no vehicle has role 'leader'")
    leader = leaders[0][2]
    mission = leader.get("mission")
    if not isinstance(mission, dict):
        raise ConfigProblem(f"{config_path}: the leader {leaders[0][0]} has no 'mission'")
    goal_p = np.array(nums(mission.get("goal_position_m"), 3, "mission.goal_position_m"))
    goal_rpy = np.array(nums(mission.get("goal_rpy_rad", [0.0, 0.0, 0.0]), 3,
                             "mission.goal_rpy_rad"))
    obstacles = obstacles_of(cfg)
    R_team, R_source = team_radius(cfg, leader)

    csv_dir = os.path.join(run_dir, "csv")
    truth_path = os.path.join(csv_dir, "SIM_TRUTH.csv")
    truth = need_csv(csv_dir, "SIM_TRUTH", "the object's path, clearances and collisions")

    def tcol(name):
        return column(truth, name, truth_path)

    has_object = bool(get(cfg, "object", required=False))
    if has_object:
        controlled = "object"
        p_WO = np.stack([tcol(f"object_position_{i}") for i in range(3)], axis=1)
        rpy_WO = np.stack([tcol(f"object_rpy_{i}") for i in range(3)], axis=1)
    else:
        # No object: the leader's controller steers its own end effector (docs/CONTROL.md), and
        # SIM_TRUTH carries no end-effector pose; its pose as the controller measured it (nav +
        # joints) is <V>_CTRL x_object.
        # A controller of one's own (run_scenario.sh --controller) may publish no <V>_CTRL:
        # then the hull's true pose (SIM_TRUTH) is what is reported.
        name = leaders[0][0]
        lpath = os.path.join(csv_dir, f"{name}_CTRL.csv")
        if os.path.isfile(lpath) or name not in plugin_vehicles(run_dir):
            controlled = f"{name} end effector ({name}_CTRL x_object)"
            lctrl = need_csv(csv_dir, f"{name}_CTRL", "the end-effector path of a run without object")
            p_WO = np.stack([column(lctrl, f"x_object_{i}", lpath) for i in range(3)], axis=1)
            rpy_WO = np.stack([column(lctrl, f"x_object_{i}", lpath) for i in range(3, 6)], axis=1)
        else:
            controlled = f"{name} hull (SIM_TRUTH; its controller of its own publishes no {name}_CTRL)"
            k = [tcol(f"vehicle_name_{i}")[0] for i in range(int(tcol("num_vehicles")[0]))].index(name)
            p_WO = np.stack([tcol(f"vehicle_position_{k}_{i}") for i in range(3)], axis=1)
            rpy_WO = np.stack([tcol(f"vehicle_rpy_{k}_{i}") for i in range(3)], axis=1)
    pos_err = float(np.linalg.norm(p_WO[-1] - goal_p))
    ori_err = rotation_angle(rot_rpy(rpy_WO[-1]).T @ rot_rpy(goal_rpy))

    team_ball = None
    for ob in obstacles:
        d = np.linalg.norm(p_WO - np.array(ob["center"]), axis=1) - ob["radius"] - R_team
        m = float(np.min(d))
        team_ball = m if team_ball is None else min(team_ball, m)
    per_body = {"object": finite(np.min(tcol("object_clearance")))} if has_object else {}
    n_truth = int(tcol("num_vehicles")[0])
    truth_names = [tcol(f"vehicle_name_{i}")[0] for i in range(n_truth)]
    for i, name in enumerate(truth_names):
        per_body[name] = finite(np.min(tcol(f"vehicle_clearance_{i}")))

    ratios = {}
    for name, role, _ in vehicles:
        if role == "leader":
            continue
        path = os.path.join(csv_dir, f"{name}_CTRL.csv")
        if not os.path.isfile(path) and name in plugin_vehicles(run_dir):
            ratios[name] = None  # a controller of its own, without <V>_CTRL: no estimate known
            continue
        ctrl = need_csv(csv_dir, f"{name}_CTRL",
                        f"the estimation error of follower {name} (max_estimation_error_ratio)")
        follower = column(ctrl, "role", path) == ROLE_FOLLOWER
        worst = 0.0
        for j in range(6):
            e = column(ctrl, f"estimation_error_{j}", path)[follower]
            rho = column(ctrl, f"rho_{j}", path)[follower]
            ok = rho > 0
            if np.any(ok):
                worst = max(worst, float(np.max(np.abs(e[ok]) / rho[ok])))
        ratios[name] = worst if np.any(follower) else None
    valid = [r for r in ratios.values() if r is not None]
    max_ratio = max(valid) if valid else None

    t_end = float(tcol("utime")[-1]) * 1e-6
    tick_path = os.path.join(csv_dir, "SIM_TICK.csv")
    if os.path.isfile(tick_path):
        tick, n_ticks = read_csv(tick_path)
        if n_ticks:
            t_end = max(t_end, float(column(tick, "utime", tick_path)[-1]) * 1e-6)

    events = {}
    event_path = os.path.join(csv_dir, "SIM_EVENT.csv")
    if os.path.isfile(event_path):
        ev, n_ev = read_csv(event_path)
        if n_ev:
            for code in column(ev, "code", event_path):
                events[code] = events.get(code, 0) + 1

    wall = float(wall_time)
    navigation = navigation_summary(cfg, csv_dir, truth, truth_names, leaders[0][0])
    squeeze = internal_force_summary(csv_dir, [v[0] for v in vehicles]) if has_object else None
    return {
        "scenario": cfg.get("name", os.path.splitext(os.path.basename(config_path))[0]),
        "config": os.path.abspath(config_path),
        "controlled": controlled,
        "reached_goal": bool(pos_err < POSITION_TOLERANCE_M and
                             ori_err < ORIENTATION_TOLERANCE_RAD),
        "goal_tolerance": {"position_m": POSITION_TOLERANCE_M,
                           "orientation_rad": ORIENTATION_TOLERANCE_RAD},
        "final_object_position_error_m": finite(pos_err),
        "final_object_orientation_error_rad": finite(ori_err),
        "final_object_position": [finite(x) for x in p_WO[-1]],
        "final_object_rpy": [finite(x) for x in rpy_WO[-1]],
        "min_obstacle_clearance_m": {"team_ball": finite(team_ball), "per_body": per_body},
        "collisions": int(tcol("collision_count")[-1]),
        "rejected_commands": int(tcol("rejected_cmd_count")[-1]),
        "max_estimation_error_ratio": finite(max_ratio),
        "estimation_error_ratio_per_vehicle": {k: finite(v) for k, v in ratios.items()},
        "max_grasp_constraint_error_m": finite(np.max(tcol("max_grasp_error"))),
        "sim_time_s": finite(t_end),
        "wall_time_s": finite(wall),
        "real_time_factor": finite(t_end / wall) if wall > 0 else None,
        "truth_samples": int(len(p_WO)),
        "vehicles": [v[0] for v in vehicles],
        "obstacles": obstacles,
        "goal": {"position": [float(x) for x in goal_p], "rpy": [float(x) for x in goal_rpy]},
        "team_radius_m": finite(R_team),
        "team_radius_source": R_source,
        "lcm_url": lcm_url,
        "events": events,
        "leader": leaders[0][0],
        "navigation": navigation,
        "internal_force": squeeze,
        "truth": truth_summary(run_dir),
        "deadline_misses": deadline_summary(run_dir, csv_dir),
        "bus_checks": bus_checks_summary(run_dir),
    }


REALTIME_REPORT = re.compile(
    r"deadline misses: physics (\d+) of (\d+) ticks; commands late or missing:(.*) \(total (\d+)\); "
    r"achieved speed ([-+0-9.e]+)x of ([-+0-9.e]+)x; slowest [0-9.]+ s window (?:([-+0-9.e]+)x|none[^;]*)")


def deadline_summary(run_dir, csv_dir):
    """deadline_misses of summary.json (see the module's doc), None without REALTIME_REPORT."""
    event_path = os.path.join(csv_dir, "SIM_EVENT.csv")
    if not os.path.isfile(event_path):
        return None
    ev, n = read_csv(event_path)
    if not n:
        return None
    codes, texts = column(ev, "code", event_path), column(ev, "text", event_path)
    reports = [t for c, t in zip(codes, texts) if c == "REALTIME_REPORT"]
    if not reports:
        return None
    m = REALTIME_REPORT.search(reports[-1])
    if not m:
        raise SummaryError(f"{event_path}: REALTIME_REPORT text not understood: {reports[-1]!r}")
    parts = m.group(3).split()
    late = {parts[i]: int(parts[i + 1]) for i in range(0, len(parts) - 1, 2)}
    skipped = {}
    for v in late:
        try:
            with open(os.path.join(run_dir, "logs", v + ".log"), encoding="utf-8", errors="replace") as f:
                found = re.findall(r"real time: (\d+) tick\(s\) skipped", f.read())
            skipped[v] = int(found[-1]) if found else 0
        except OSError:
            skipped[v] = None
    return {
        "physics_late_ticks": int(m.group(1)),
        "ticks": int(m.group(2)),
        "commands_late": late,
        "commands_late_total": int(m.group(4)),
        "achieved_speed": finite(float(m.group(5))),
        "target_speed": finite(float(m.group(6))),
        "slowest_window_speed": finite(float(m.group(7))) if m.group(7) else None,
        "cannot_keep_real_time": "REALTIME_OVERRUN" in codes,
        "controller_skipped_ticks": skipped,
    }


BUS_CHECKS = re.compile(r"^(\S+): bus checks: accepted (\d+), dropped (\d+)(?: \((.*)\))?$")


def bus_checks_summary(run_dir):
    """The authenticated bus (docs/SECURITY.md): per process, the messages its receive side
    accepted and those it dropped, per channel and reason, from the "bus checks:" line each
    process prints when it exits (logs/*.log). None when no process checked (authentication and
    the source allowlist off)."""
    out = {}
    for log in sorted(glob.glob(os.path.join(run_dir, "logs", "*.log"))):
        with open(log, encoding="utf-8", errors="replace") as f:
            for line in f:
                m = BUS_CHECKS.match(line.strip())
                if not m:
                    continue
                drops = {}
                for item in (m.group(4) or "").split(", "):
                    if " " in item and "=" in item:
                        channel, rest = item.split(" ", 1)
                        reason, n = rest.split("=", 1)
                        drops.setdefault(channel, {})[reason] = int(n)
                out[m.group(1)] = {"accepted": int(m.group(2)), "dropped": int(m.group(3)),
                                   "drops": drops}
    return out or None


def truth_summary(run_dir):
    """What the plant simulated apart from the controllers' belief (truth.json, written by
    run_scenario.sh from `uvms_plant --print-truth`): whether truth_perturbation was given, the
    largest relative error it applied, the hardware faults per vehicle and the degraded
    vehicles. None for a run directory without truth.json."""
    path = os.path.join(run_dir, "truth.json")
    if not os.path.isfile(path):
        return None
    with open(path, encoding="utf-8") as f:
        t = json.load(f)
    bodies = list(t.get("vehicles", [])) + ([t["object"]] if t.get("object") else [])
    worst = 0.0
    for b in bodies:
        for v in b.get("factors", {}).values():
            for x in (v if isinstance(v, list) else [v]):
                worst = max(worst, abs(float(x) - 1.0))
    return {
        "perturbed": bool(t.get("perturbed")),
        "seed": t.get("seed"),
        "max_relative_error": worst,
        "faults": {v["name"]: v["faults"] for v in t.get("vehicles", []) if v.get("faults")},
        "degraded_vehicles": list(t.get("degraded_vehicles", [])),
    }


# ---- self-test -------------------------------------------------------------------------------

def self_test(plant=None):
    """Checks the rotation helpers, the FK on the repository's arm and the figures of a tiny
    synthetic run; with a built uvms_plant (`plant`, $UVMS_PLANT or build/) also the merged
    config it prints (the merge itself is tested with common/config: test/config)."""
    import tempfile
    failures = []

    def check(ok, what):
        print(f"uvms_summary self-test: {'ok' if ok else 'FAILED'}: {what}")
        if not ok:
            failures.append(what)

    plant = plant or os.environ.get("UVMS_PLANT") or default_plant()
    have_plant = os.path.isfile(plant) and os.access(plant, os.X_OK)
    try:
        merged_config("x.yaml", os.path.join("/nonexistent", "uvms_plant"))
        check(False, "a missing uvms_plant is an error")
    except ConfigProblem as e:
        check("--plant" in str(e), f"a missing uvms_plant is an error: {e}")
    if not have_plant:
        print(f"uvms_summary self-test: skipped: the merged config (no {plant}; give --plant)")
    else:
        with tempfile.TemporaryDirectory() as tmp:
            os.makedirs(os.path.join(tmp, "p"))
            with open(os.path.join(tmp, "p", "a.yaml"), "w") as f:
                f.write("m: {x: 1, y: 2, sub: {k: 1}}\nlist: [1, 2, 3]\nonly_a: 1e-3\n")
            with open(os.path.join(tmp, "p", "b.yaml"), "w") as f:
                f.write("m: {y: 3, sub: {j: 2}}\nlist: [9]\n")
            with open(os.path.join(tmp, "s.yaml"), "w") as f:
                f.write("include: [p/a.yaml, p/b.yaml]\nm: {x: 5}\nanchor: &a [1, 2]\n"
                        "alias: *a\nflag: true\nname: \"x y\"\n")
            c = merged_config(os.path.join(tmp, "s.yaml"), plant)
            check(c == {"m": {"x": 5, "y": 3, "sub": {"k": 1, "j": 2}}, "list": [9],
                        "only_a": 1e-3, "anchor": [1, 2], "alias": [1, 2], "flag": True,
                        "name": "x y"},
                  f"uvms_plant --print-config: merged, typed ({c})")
            check(list(c) == ["m", "list", "only_a", "anchor", "alias", "flag", "name"],
                  "key order: included files first, then the file's own keys")
            with open(os.path.join(tmp, "cycle.yaml"), "w") as f:
                f.write("include: cycle.yaml\n")
            try:
                merged_config(os.path.join(tmp, "cycle.yaml"), plant)
                check(False, "include cycle refused")
            except ConfigProblem as e:
                check("include cycle" in str(e), f"include cycle refused: {e}")

    R = rot_rpy([0.1, -0.2, 0.3])
    check(np.allclose(R, rot_rpy([0, 0, 0.3]) @ rot_rpy([0, -0.2, 0]) @ rot_rpy([0.1, 0, 0])),
          "R = Rz Ry Rx")
    check(abs(rotation_angle(rot_rpy([0, 0, 0.3]).T @ rot_rpy([0, 0, 0.3 + 1e-9])) - 1e-9) < 1e-15,
          "small rotation angle accurate")
    check(abs(rotation_angle(rot_rpy([0, 0, math.pi - 1e-6])) - (math.pi - 1e-6)) < 1e-9,
          "rotation angle near pi")
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    scenario = os.path.join(repo, "config", "scenarios", "paper_4uvms.yaml")
    # FK on the arm file alone (one file, no includes: read as YAML without the loader).
    import yaml
    with open(os.path.join(repo, "config", "params", "reach_alpha5.yaml"), encoding="utf-8") as f:
        arm = yaml.safe_load(f)["arm_model"]
    # Reference: math::ForwardKinematics (common/src/uvms_kinematics.cc) on the same arm at
    # q = (0, 2.5, 1.5, 0), printed with %.17g by a scratch C++ program.
    p = end_effector_in_body(arm, [0.0, 2.5, 1.5, 0.0])
    ref = SELF_TEST_P_BE
    check(np.allclose(p, ref, atol=1e-9), f"FK p_BE {p.tolist()} matches C++ {ref}")
    if have_plant and os.path.isfile(scenario):
        cfg = merged_config(scenario, plant)
        leader = [v for v in vehicles_of(cfg) if v[1] == "leader"][0][2]
        arm = cfg["arm_model"]
        # Reference: math::ForwardKinematics (common/src/uvms_kinematics.cc) on the same arm at
        # q = (0, 2.5, 1.5, 0), printed with %.17g by a scratch C++ program.
        p = end_effector_in_body(arm, [0.0, 2.5, 1.5, 0.0])
        ref = SELF_TEST_P_BE
        check(np.allclose(p, ref, atol=1e-9), f"FK p_BE {p.tolist()} matches C++ {ref}")
        R_team, src = team_radius(cfg, leader)
        check(src == "computed" and 1.0 < R_team < 3.0,
              f"team radius of paper_4uvms: {R_team:.6f} m")

    # A tiny run in uvms_log2csv's format: 2 vehicles, the object moving along x past a sphere.
    with tempfile.TemporaryDirectory() as tmp:
        # Merged configs as uvms_plant --print-config gives them.
        s_cfg = {"object": {"size_m": [1.0, 1.0, 0.2]},
                 "world": {"spheres": [{"center_m": [1.0, 3.0, 0.0], "radius_m": 0.5}]},
                 "vehicles": [{"name": "A", "mission": {"goal_position_m": [2.0, 0.0, 0.0],
                                                        "goal_rpy_rad": [0, 0, 0.01],
                                                        "team_radius_m": 1.0}},
                              {"name": "B", "role": "follower"}]}
        os.makedirs(os.path.join(tmp, "csv"))
        cols = (["utime", "object_position_0", "object_position_1", "object_position_2",
                 "object_rpy_0", "object_rpy_1", "object_rpy_2", "num_vehicles",
                 "vehicle_name_0", "vehicle_name_1", "vehicle_clearance_0", "vehicle_clearance_1",
                 "object_clearance", "collision_count", "max_grasp_error", "rejected_cmd_count"])
        rows = [[0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2, '"A"', '"B"', 2.0, 1.5, 2.2, 0, 1e-4, 0],
                [1000000, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2, '"A"', '"B"', 1.0, 0.7, 2.0, 1, 3e-4, 0],
                [2000000, 1.99, 0.0, 0.0, 0.0, 0.0, 0.02, 2, '"A"', '"B"', 1.2, 0.9, 2.1, 1, 2e-4,
                 2]]
        with open(os.path.join(tmp, "csv", "SIM_TRUTH.csv"), "w") as f:
            f.write(",".join(cols) + "\n" + "".join(",".join(map(str, r)) + "\n" for r in rows))
        ctrl = "utime,role," + ",".join(f"estimation_error_{j}" for j in range(6)) + "," + \
            ",".join(f"rho_{j}" for j in range(6)) + "\n"
        ctrl += "0,1,0.5,0,0,0,0,-0.2," + "1,1,1,1,1,1\n"
        ctrl += "100000,1,0.01,0,0,0,0,-0.09," + "0.1,0.1,0.1,0.1,0.1,0.1\n"
        with open(os.path.join(tmp, "csv", "B_CTRL.csv"), "w") as f:
            f.write(ctrl)
        with open(os.path.join(tmp, "csv", "SIM_EVENT.csv"), "w") as f:
            f.write('utime,severity,source,code,vehicle,text\n0,1,"p","X","","a, ""b"""\n'
                    '5,2,"p","Y","B","c"\n7,1,"p","X","","d"\n')
        s = summarize(tmp, os.path.join(tmp, "s.yaml"), "udpm://x", 4.0, cfg=s_cfg)
        check(abs(s["final_object_position_error_m"] - 0.01) < 1e-12, "final position error")
        check(abs(s["final_object_orientation_error_rad"] - 0.01) < 1e-12,
              "final orientation error")
        check(s["reached_goal"] is True, "reached_goal")
        check(abs(s["min_obstacle_clearance_m"]["team_ball"] - (3.0 - 0.5 - 1.0)) < 1e-12,
              "team-ball clearance = |p_O - c| - r - R at the closest point")
        check(s["min_obstacle_clearance_m"]["per_body"] == {"object": 2.0, "A": 1.0, "B": 0.7},
              "per-body clearances")
        check(abs(s["max_estimation_error_ratio"] - 0.9) < 1e-12, "max |e| / rho")
        check(s["collisions"] == 1 and s["rejected_commands"] == 2, "collisions, rejected commands")
        check(s["events"] == {"X": 2, "Y": 1}, "events per code")
        check(abs(s["max_grasp_constraint_error_m"] - 3e-4) < 1e-15, "max grasp error")
        check(s["sim_time_s"] == 2.0 and s["real_time_factor"] == 0.5, "sim time, real-time factor")
        check(s["team_radius_m"] == 1.0 and s["team_radius_source"] == "mission",
              "team radius from mission")
        check(s["vehicles"] == ["A", "B"] and s["goal"]["rpy"] == [0.0, 0.0, 0.01],
              "vehicles, goal")
        json.loads(to_json(s))
        # Without an object (the config has none): the leader's end effector from A_CTRL.
        s1_cfg = {"vehicles": [{"name": "A", "mission": {"goal_position_m": [1.0, 2.0, 3.0],
                                                         "team_radius_m": 1.0}}]}
        with open(os.path.join(tmp, "csv", "A_CTRL.csv"), "w") as f:
            f.write("utime,role," + ",".join(f"x_object_{j}" for j in range(6)) + "\n"
                    "0,0,0,0,0,0,0,0\n100000,0,1.0,2.0,3.03,0,0,0.02\n")
        s1 = summarize(tmp, os.path.join(tmp, "s1.yaml"), "udpm://x", 4.0, cfg=s1_cfg)
        check(abs(s1["final_object_position_error_m"] - 0.03) < 1e-12 and
              abs(s1["final_object_orientation_error_rad"] - 0.02) < 1e-12 and
              s1["reached_goal"] is True, "no object: the leader's end effector is the goal point")
        check(s1["controlled"].startswith("A end effector") and
              "object" not in s1["min_obstacle_clearance_m"]["per_body"],
              "no object: named, and no object clearance")
        check(s["controlled"] == "object", "with an object: the object")
        # uvms_log2csv --npy: read_csv takes the .npy while it is that CSV's (here its numbers
        # differ from the text on purpose, to tell which was read), the text once the CSV changed.
        ft_path = os.path.join(tmp, "csv", "Z_FT.csv")
        with open(ft_path, "w") as f:
            f.write('utime,name,force_0\n0,"a",1.5\n100,"b",-2\n')
        npy, meta = npy_paths(ft_path)
        os.makedirs(os.path.dirname(npy))
        np.save(npy, np.asfortranarray([[0.0, math.nan, 7.0], [100.0, math.nan, 8.0]]))
        st = os.stat(ft_path)

        def write_meta(columns):
            with open(meta, "w") as f:
                json.dump({"csv": "Z_FT.csv", "rows": 2, "csv_size": st.st_size,
                           "csv_mtime_ns": st.st_mtime_ns, "columns": columns,
                           "strings": {"name": ["a", "b"]}}, f)
        write_meta(["utime", "name", "force_0"])
        c, n = read_csv(ft_path)
        check(n == 2 and c["force_0"].tolist() == [7.0, 8.0] and c["name"] == ["a", "b"] and
              c["force_0"].flags.c_contiguous, "read_csv takes a matching --npy copy")
        write_meta(["utime", "name", "force_1"])
        c, n = read_csv(ft_path)
        check(c["force_0"].tolist() == [1.5, -2.0], "read_csv: a --npy copy of another header is ignored")
        write_meta(["utime", "name", "force_0"])
        with open(ft_path, "a") as f:
            f.write('200,"c",3\n')
        c, n = read_csv(ft_path)
        check(n == 3 and c["force_0"].tolist() == [1.5, -2.0, 3.0] and c["name"] == ["a", "b", "c"],
              "read_csv: a --npy copy of an older CSV is ignored")
        os.remove(os.path.join(tmp, "csv", "B_CTRL.csv"))
        try:
            summarize(tmp, os.path.join(tmp, "s.yaml"), "udpm://x", 4.0, cfg=s_cfg)
            check(False, "a missing follower CTRL CSV is an error")
        except SummaryError as e:
            check("B_CTRL.csv" in str(e), f"a missing follower CTRL CSV is an error: {e}")
    return 1 if failures else 0


# p_BE_B of the Reach Alpha 5 arm of config/params/reach_alpha5.yaml at q = (0, 2.5, 1.5, 0),
# from math::ForwardKinematics (C++, math::ReachAlpha5Default(), the same table) for the
# self-test; the YAML rounds pi/2 to 10 digits, hence the 1e-9 tolerance.
SELF_TEST_P_BE = [0.6159648511051915, -1.3626151424109283e-17, 0.20005731056249368]


def to_json(s):
    """Indented JSON with short lists of numbers ([x, y, z]) kept on one line."""
    text = json.dumps(s, indent=2, allow_nan=False)
    item = r"(?:-?[0-9][0-9.eE+-]*|null)"
    flat = re.compile(r"\[\s*(" + item + r"(?:,\s*" + item + r")*)\s*\]")
    return flat.sub(lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]",
                    text) + "\n"


# What a run directory's CSVs can make go wrong: a SummaryError names the file; a KeyError,
# IndexError or ValueError is a CSV without the columns or rows the figures need.
INPUT_PROBLEMS = (SummaryError, KeyError, IndexError, ValueError)


def wait_for_go(path, tool, parent=None):
    """--wait-for FIFO (scripts/run_scenario.sh starts the exports while the run goes on, so
    that Python, numpy and matplotlib are loaded and the config merged by the time the CSVs are
    there): blocks until a line comes through the FIFO `path` and returns its words after "go"
    (["4.310"]: the run's wall time for the summary), or None on "stop", on the FIFO's end
    (every writer gone) or when the process that started this one is gone (checked twice a
    second; `parent`: its pid, default STARTED_BY; orphaned, this one has init's pid 1 as its
    parent)."""
    import select
    parent = STARTED_BY if parent is None else parent

    def orphaned():
        return os.getppid() != parent or os.getppid() == 1

    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as e:
        print(f"{tool}: error: --wait-for {path}: {e}", file=sys.stderr)
        return None
    data = b""
    try:
        while b"\n" not in data:
            ready, _, _ = select.select([fd], [], [], 0.5)
            if not ready:
                if orphaned():
                    return None
                continue
            try:
                chunk = os.read(fd, 4096)
            except BlockingIOError:
                continue
            if not chunk:
                # No writer yet (or no more): a FIFO opened before its writer reads as ended.
                if orphaned():
                    return None
                import time
                time.sleep(0.05)
                continue
            data += chunk
    finally:
        os.close(fd)
    words = data.split(b"\n", 1)[0].decode("utf-8", "replace").split()
    if not words or words[0] != "go":
        return None
    try:  # started on the logger's CPUs (run_scenario.sh --affinity shared): every CPU now
        os.sched_setaffinity(0, range(os.cpu_count() or 1))
    except (AttributeError, OSError, ValueError):
        pass
    return words[1:]


def report_input_problem(tool, run_dir, e):
    """Prints one clear line for an INPUT_PROBLEMS exception; returns the exit code, 2."""
    if isinstance(e, SummaryError):
        print(f"{tool}: error: {e}", file=sys.stderr)
    else:
        print(f"{tool}: error: {run_dir}/csv: a CSV lacks what is needed ({e!r}): truncated or "
              "corrupted? export it again with uvms_log2csv", file=sys.stderr)
    return 2


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", help="run directory (with csv/); summary.json is written there")
    ap.add_argument("--config", help="the scenario YAML the run used")
    ap.add_argument("--lcm-url", default="", help="the run's LCM URL, recorded as is")
    ap.add_argument("--wall-time", type=float, help="wall-clock duration of the run [s]")
    ap.add_argument("--plant", help="the uvms_plant binary that merges the config "
                    "(--print-config); default $UVMS_PLANT, else build/plant_sim/uvms_plant")
    ap.add_argument("--wait-for", metavar="FIFO",
                    help="merge the config, then wait for a line 'go WALL_TIME' on FIFO before "
                    "reading the run (scripts/run_scenario.sh: started while the run goes on); "
                    "'stop' or the FIFO's end: exit 0 without a summary")
    ap.add_argument("--self-test", action="store_true", help="check this script and exit")
    a = ap.parse_args()
    if a.self_test:
        return self_test(a.plant)
    missing = [o for o, v in (("--run", a.run), ("--config", a.config),
                              ("--wall-time", a.wall_time or a.wait_for)) if v is None]
    if missing:
        print(f"uvms_summary: error: missing {', '.join(missing)} (see --help)", file=sys.stderr)
        return 2
    try:
        cfg = merged_config(a.config, a.plant)
    except ConfigProblem as e:
        print(f"uvms_summary: error: {e}", file=sys.stderr)
        return 2
    if a.wait_for:
        go = wait_for_go(a.wait_for, "uvms_summary")
        if go is None:
            return 0
        if a.wall_time is None:
            try:
                a.wall_time = float(go[0])
            except (IndexError, ValueError):
                print(f"uvms_summary: error: --wait-for {a.wait_for}: expected 'go WALL_TIME', "
                      f"got 'go {' '.join(go)}'", file=sys.stderr)
                return 2
    if not os.path.isdir(a.run):
        print(f"uvms_summary: error: run directory '{a.run}' does not exist", file=sys.stderr)
        return 2
    try:
        s = summarize(a.run, a.config, a.lcm_url, a.wall_time, plant=a.plant, cfg=cfg)
    except ConfigProblem as e:
        print(f"uvms_summary: error: {e}", file=sys.stderr)
        return 2
    except INPUT_PROBLEMS as e:
        return report_input_problem("uvms_summary", a.run, e)
    out = os.path.join(a.run, "summary.json")
    tmp = out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(to_json(s))
    os.replace(tmp, out)
    print(f"uvms_summary: wrote {out}: reached_goal={s['reached_goal']}, final error "
          f"{s['final_object_position_error_m']:.4f} m / "
          f"{s['final_object_orientation_error_rad']:.4f} rad, collisions {s['collisions']}, "
          f"sim {s['sim_time_s']:.1f} s in {s['wall_time_s']:.1f} s wall")
    return 0


if __name__ == "__main__":
    sys.exit(main())
