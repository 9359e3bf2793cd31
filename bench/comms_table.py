#!/usr/bin/env python3
"""The table (markdown) and the plot of bench/compare_comms.sh's results.jsonl: per scenario,
mode, preset and loss, the mean over the seeds (and the spread, min..max) of each figure."""
import argparse
import json
from collections import OrderedDict

import numpy as np

FIGURES = [("tracking_rms_m", "tracking rms vs plan [m]", 3),
           ("final30_max_m", "final 30 s max vs goal [m]", 3),
           ("internal_force_rms_n", "squeeze rms [N]", 1),
           ("arrival_s", "arrival [s]", 1),
           ("bytes_sent", "bytes sent", 0),
           ("frames_lost", "receptions lost", 0),
           ("leader_frame_share", "follower ticks on a frame", 2)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("results")
    ap.add_argument("--table", required=True)
    ap.add_argument("--plot")
    a = ap.parse_args()
    rows = [json.loads(l) for l in open(a.results) if l.strip()]
    groups = OrderedDict()
    for r in rows:
        key = (r["scenario"], r["mode"], r["preset"], r["loss"])
        groups.setdefault(key, []).append(r)
    order = {"4800bps": 0, "640bps": 1, "200bps": 2}
    scen = list(OrderedDict.fromkeys(k[0] for k in groups))
    groups = OrderedDict(sorted(groups.items(), key=lambda kv: (
        scen.index(kv[0][0]), kv[0][1] != "lean", order.get(kv[0][2], -1), float(kv[0][3]))))
    lines = ["| scenario | mode | modem | extra loss | seeds | " +
             " | ".join(f[1] for f in FIGURES) + " |",
             "|---|---|---|---|---|" + "---|" * len(FIGURES)]
    stats = {}
    for key, rs in groups.items():
        ok = [r["m"] for r in rs if "error" not in r["m"]]
        cells = []
        for f, _, digits in FIGURES:
            vals = [m[f] for m in ok if m.get(f) is not None]
            missing = len(ok) - len(vals)
            if not vals:
                cells.append("-")
                continue
            mean = float(np.mean(vals))
            stats.setdefault(key, {})[f] = mean
            cell = f"{mean:.{digits}f}"
            if len(vals) > 1 and digits > 0:
                cell += f" ({min(vals):.{digits}f}..{max(vals):.{digits}f})"
            if missing:
                cell += f" [{missing} never]"
            cells.append(cell)
        failed = len(rs) - len(ok)
        seeds = f"{len(ok)}" + (f" (+{failed} failed)" if failed else "")
        sc, mode, preset, loss = key
        lines.append(f"| {sc} | {mode} | {preset} | {100 * float(loss):.0f} % | {seeds} | " +
                     " | ".join(cells) + " |")
    with open(a.table, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        scenarios = list(OrderedDict.fromkeys(k[0] for k in groups))
        fig, axes = plt.subplots(len(scenarios), 3, figsize=(13, 3.6 * len(scenarios)), squeeze=False)
        for i, sc in enumerate(scenarios):
            for j, (f, label, _) in enumerate([FIGURES[0], FIGURES[1], FIGURES[2]]):
                ax = axes[i][j]
                lean = stats.get((sc, "lean", "-", 0), {}).get(f)
                presets = list(OrderedDict.fromkeys(k[2] for k in groups if k[0] == sc and k[1] == "explicit"))
                for p in presets:
                    losses = sorted({float(k[3]) for k in groups if k[0] == sc and k[2] == p})
                    ys = [stats.get((sc, "explicit", p, l), {}).get(f) for l in losses]
                    ys2 = [np.nan if y is None else y for y in ys]
                    ax.plot([100 * l for l in losses], ys2, "o-", label=f"explicit {p}")
                if lean is not None:
                    ax.axhline(lean, color="k", ls="--", label="lean")
                ax.set_title(f"{sc}: {label}")
                ax.set_xlabel("extra loss [%]")
                ax.grid(True, alpha=0.3)
                if i == 0 and j == 0:
                    ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=110)


if __name__ == "__main__":
    main()
