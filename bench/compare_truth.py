#!/usr/bin/python3
"""Compares the object trajectories of two runs (SIM_TRUTH.csv written by uvms_log2csv).

Usage: bench/compare_truth.py A/csv/SIM_TRUTH.csv B/csv/SIM_TRUTH.csv

Matches the samples of both files by utime (only the instants present in both count; give both
runs the same truth rate, one that divides both physics steps, e.g. sim.truth_rate_hz: 10) and
prints one JSON object: the number of common samples, the largest distance between the two
object positions and when it occurred, and the largest orientation difference (angle of
R_A^T R_B). Exit code 2 for a missing file or column, or no common instant.
"""
import csv
import json
import math
import sys


def fail(msg):
    print(f"compare_truth.py: error: {msg}", file=sys.stderr)
    sys.exit(2)


def rot(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def load(path):
    cols = ["utime"] + [f"object_position_{i}" for i in range(3)] + [f"object_rpy_{i}" for i in range(3)]
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in cols if c not in (reader.fieldnames or [])]
            if missing:
                fail(f"{path}: column(s) {', '.join(missing)} missing; expected SIM_TRUTH.csv of uvms_log2csv")
            out = {}
            for row in reader:
                v = [float(row[c]) for c in cols[1:]]
                out[int(row["utime"])] = v
            return out
    except OSError as e:
        fail(f"{path}: {e.strerror}")


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    a, b = load(sys.argv[1]), load(sys.argv[2])
    common = sorted(set(a) & set(b))
    if not common:
        fail(f"{sys.argv[1]} and {sys.argv[2]} share no utime; give both runs the same truth rate")
    worst, worst_t, worst_rot = 0.0, 0.0, 0.0
    for t in common:
        pa, pb = a[t][:3], b[t][:3]
        d = math.dist(pa, pb)
        if d > worst:
            worst, worst_t = d, t * 1e-6
        ra, rb = rot(*a[t][3:]), rot(*b[t][3:])
        # |R_A - R_B|_F = 2 sqrt(2) sin(angle / 2): exact near zero, unlike acos of the trace.
        fro = math.sqrt(sum((ra[k][i] - rb[k][i]) ** 2 for i in range(3) for k in range(3)))
        worst_rot = max(worst_rot, 2.0 * math.asin(min(1.0, fro / (2.0 * math.sqrt(2.0)))))
    print(json.dumps({"samples": len(common), "max_object_position_diff_m": worst,
                      "at_t_s": worst_t, "max_object_orientation_diff_rad": worst_rot}))


if __name__ == "__main__":
    main()
