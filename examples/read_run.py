#!/usr/bin/env python3
"""Reading a run in Python (docs/PLUGIN.md): the object's path against the goal, the followers'
worst estimation error against their bounds, and a plot of the object's distance to the goal.

    PYTHONPATH=build/python .venv/bin/python examples/read_run.py out/paper_4uvms
"""

import sys

import numpy as np

from uvms_coop import Run


def main(run_dir):
    run = Run(run_dir)
    truth = run.series("SIM_TRUTH")
    t = truth["utime"] * 1e-6
    leader = next(v for v in run.config["vehicles"] if v.get("role") == "leader")
    goal = np.array(leader["mission"]["goal_position_m"])
    dist = np.linalg.norm(truth["object_position"] - goal, axis=1)
    print("%s: %d SIM_TRUTH messages over %.1f s; object %.3f m from the goal at the end"
          % (run_dir, len(t), t[-1], dist[-1]))
    for v in run.config["vehicles"]:
        if v.get("role") != "follower":
            continue
        ctrl = run.series(v["name"] + "_CTRL")
        e, rho = np.abs(ctrl["estimation_error"]), ctrl["rho"]
        ok = rho > 0
        print("  %s: worst |e|/rho %.3f over %d ticks" % (v["name"], float(np.max(e[ok] / rho[ok])),
                                                          len(ctrl["tick"])))
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return 0
    fig, ax = plt.subplots(figsize=(6, 3))
    ax.plot(t, dist)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("object to goal [m]")
    fig.tight_layout()
    fig.savefig(run_dir.rstrip("/") + "/object_to_goal.png", dpi=100)
    print("  plot: %s/object_to_goal.png" % run_dir.rstrip("/"))
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
