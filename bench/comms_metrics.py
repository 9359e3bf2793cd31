#!/usr/bin/env python3
"""The comparison's figures of one run directory (run_scenario.sh output), as one JSON object.

  tracking_rms_m      rms over the ticks of |p_O(t_k) - p_d(t_k)|: the object (SIM_TRUTH) against
                      the leader's plan (its <V>_CTRL x_desired), position part
  final30_max_m       max over the final 30 s of |p_O - goal| (SIM_TRUTH against the goal)
  final30_median_m    the median of the same
  internal_force_rms_n  rms of the squeeze force (summary.json internal_force.rms_n)
  arrival_s           first time from which the object stays within 0.1 m of the goal (null: never)
  frames_sent, bytes_sent, delivered, frames_lost (receptions lost: collisions, half duplex,
  random, outage), from uvms_acomms's last log line (0 without a channel)
  leader_frame_share  followers' ticks whose desired trajectory came from a leader frame
"""
import json
import math
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
from uvms_summary import read_csv  # noqa: E402

ARRIVAL_RADIUS_M = 0.1


def metrics(run):
    csv_dir = os.path.join(run, "csv")
    with open(os.path.join(run, "summary.json")) as f:
        summary = json.load(f)
    truth, _ = read_csv(os.path.join(csv_dir, "SIM_TRUTH.csv"))
    tu = np.rint(truth["utime"]).astype(np.int64)
    p = np.stack([truth[f"object_position_{i}"] for i in range(3)], axis=1)
    goal = np.array(summary["goal"]["position"])
    t = tu * 1e-6
    d_goal = np.linalg.norm(p - goal, axis=1)
    t_end = t[-1]
    final = t >= t_end - 30.0
    out = {"final30_max_m": float(np.max(d_goal[final])),
           "final30_median_m": float(np.median(d_goal[final]))}
    outside = np.nonzero(d_goal >= ARRIVAL_RADIUS_M)[0]
    if len(outside) == 0:
        out["arrival_s"] = float(t[0])
    elif outside[-1] + 1 < len(t):
        out["arrival_s"] = float(t[outside[-1] + 1])
    else:
        out["arrival_s"] = None
    leader = summary["leader"]
    ctrl, _ = read_csv(os.path.join(csv_dir, f"{leader}_CTRL.csv"))
    cu = np.rint(ctrl["utime"]).astype(np.int64)
    xd = np.stack([ctrl[f"x_desired_{i}"] for i in range(3)], axis=1)
    row = {int(u): i for i, u in enumerate(tu)}
    err = [np.linalg.norm(p[row[int(u)]] - xd[k]) for k, u in enumerate(cu) if int(u) in row]
    out["tracking_rms_m"] = float(np.sqrt(np.mean(np.square(err)))) if err else None
    sq = summary.get("internal_force") or {}
    out["internal_force_rms_n"] = sq.get("rms_n")
    share = []
    for v in summary["vehicles"]:
        if v == leader:
            continue
        c, n = read_csv(os.path.join(csv_dir, f"{v}_CTRL.csv"))
        if n and "desired_source" in c:
            share.append(float(np.mean(np.asarray(c["desired_source"]) == 2)))
    out["leader_frame_share"] = float(np.mean(share)) if share else 0.0
    out.update({"frames_sent": 0, "bytes_sent": 0, "delivered": 0, "frames_lost": 0})
    log = os.path.join(run, "logs", "acomms.log")
    if os.path.isfile(log):
        with open(log) as f:
            text = f.read()
        def num(key):
            m = re.findall(rf"\b{key} (\d+)", text)
            return int(m[-1]) if m else 0
        out["frames_sent"] = num("frames_sent")
        out["bytes_sent"] = num("bytes_sent")
        out["delivered"] = num("delivered")
        out["frames_lost"] = sum(num(k) for k in ("lost_collision", "lost_half_duplex",
                                                 "lost_random", "lost_outage"))
    out["collisions"] = summary.get("collisions")
    out["reached_goal"] = summary.get("reached_goal")
    for k, v in list(out.items()):
        if isinstance(v, float) and not math.isfinite(v):
            out[k] = None
    return out


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: comms_metrics.py RUN_DIR")
    print(json.dumps(metrics(sys.argv[1]), sort_keys=True))
