#!/usr/bin/python3
"""The report of a campaign (`uvms_campaign report DIR`, docs/CAMPAIGNS.md): success rates with
their 95% Wilson intervals per parameter value, the metrics' distributions, the claims not met,
the failed runs, and one plot of the success rate and the metrics against each parameter
(report/report.md, report/vs_*.png). Reads only the campaign directory (campaign.json,
results.csv)."""
import json
import math
import os
import re

from uvms_campaign import ROOT, SpecError

# ---- report ---------------------------------------------------------------------------------

def wilson(k, n, z=1.96):
    if n == 0:
        return (float("nan"),) * 2
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def as_number(s):
    try:
        v = float(s)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def fmt(v, digits=4):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return f"{v:.{digits}g}"


def cmd_report(a):
    import csv
    import numpy as np
    out = os.path.abspath(a.dir)
    try:
        with open(os.path.join(out, "campaign.json")) as f:
            meta = json.load(f)
        with open(os.path.join(out, "results.csv")) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise SpecError(f"{out}: not a campaign directory ({e.filename}: {e.strerror}); run `uvms_campaign run` first")
    rep = os.path.join(out, "report")
    os.makedirs(rep, exist_ok=True)
    params, metrics = meta["parameters"], meta["metrics"]
    n, ok = len(rows), [r for r in rows if r["status"] == "ok"]
    succ = sum(r["success"] == "1" for r in rows)
    lines = [f"# Campaign `{meta['name']}`", "",
             f"Base `{os.path.relpath(meta['base'], ROOT)}`, {meta['samples']} samples"
             + (f", {meta['duration_s']} s each" if meta.get("duration_s") else ", each its scenario's duration")
             + (f", draws seeded {meta['seed']}" if any("distribution" in p for p in meta["parameters"]) else "")
             + f"; success = the paper's claims ({'--reach-only' if meta['success'] == 'reach' else 'all'}, tools/uvms_claims.py).", "",
             f"- rows: {n} of {meta['samples']}; runs that ended normally: {len(ok)}; failed: "
             f"{sum(r['status'] in ('failed', 'timeout') for r in rows)}; lost tasks: {sum(r['status'] == 'error' for r in rows)}",
             f"- success: {succ} of {n} ({fmt(100.0 * succ / n if n else float('nan'), 3)} %, "
             f"95% Wilson interval {fmt(100 * wilson(succ, n)[0], 3)}-{fmt(100 * wilson(succ, n)[1], 3)} %)", ""]
    wall = [as_number(r.get("wall_time_s")) for r in rows if as_number(r.get("wall_time_s")) is not None]
    if wall:
        lines += [f"- wall time per sample: median {fmt(float(np.median(wall)), 3)} s, total {fmt(sum(wall), 4)} s "
                  f"(not part of the deterministic table)", ""]
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    for p in params:
        name = p["name"]
        raw = [r[name] for r in rows]
        numeric = all(as_number(v) is not None for v in raw)
        if "grid" in p or not numeric or len(set(raw)) <= 5 or len(rows) < 10:
            levels = sorted(set(raw), key=lambda v: (as_number(v) is None, as_number(v) or 0.0, v))
            groups = [(v, [r for r in rows if r[name] == v]) for v in levels]
        else:  # drawn: five bins of equal counts
            vals = np.array([as_number(v) for v in raw])
            edges = np.unique(np.quantile(vals, np.linspace(0, 1, 6)))
            groups = []
            for lo, hi in zip(edges[:-1], edges[1:]):
                sel = [r for r in rows if lo <= as_number(r[name]) <= hi and (hi == edges[-1] or as_number(r[name]) < hi)]
                if sel:
                    groups.append((f"{lo:.4g}..{hi:.4g}", sel))
        lines += [f"## Against `{name}` ({', '.join(p['keys'])})", "",
                  "| " + name + " | runs | failed | success | 95% interval | " + " | ".join(f"median {m}" for m in metrics) + " |",
                  "|---" * (5 + len(metrics)) + "|"]
        for v, g in groups:
            k = sum(r["success"] == "1" for r in g)
            lo, hi = wilson(k, len(g))
            med = []
            for m in metrics:
                xs = [as_number(r[m]) for r in g if as_number(r[m]) is not None]
                med.append(fmt(float(np.median(xs))) if xs else "-")
            lines.append(f"| {os.path.basename(v) if p['keys'] == ['include'] else v} | {len(g)} | "
                         f"{sum(r['status'] != 'ok' for r in g)} | {k}/{len(g)} | {fmt(lo, 2)}-{fmt(hi, 2)} | " + " | ".join(med) + " |")
        lines.append("")
        # The plot: success rate, then each metric, against the parameter.
        fig, axes = plt.subplots(1 + len(metrics), 1, figsize=(6.4, 1.9 * (1 + len(metrics))), sharex=True)
        xpos = {v: i for i, (v, _) in enumerate(groups)}
        binned = numeric and not all(v in raw for v, _ in groups)
        xnum = numeric and not binned
        def x_of(r, v):
            return as_number(r[name]) if numeric else xpos[v]
        xs = [as_number(v) if xnum else i for i, (v, _) in enumerate(groups)]
        if not xnum and not numeric:
            xs = list(range(len(groups)))
        rate = [sum(r["success"] == "1" for r in g) / len(g) if g else float("nan") for _, g in groups]
        ci = [wilson(sum(r["success"] == "1" for r in g), len(g)) for _, g in groups]
        if binned:  # bins: plot at the median of the bin
            xs = [float(np.median([as_number(r[name]) for r in g])) if g else float("nan") for _, g in groups]
        ax = axes[0]
        ax.errorbar(xs, rate, yerr=[[max(0.0, r_ - c[0]) for r_, c in zip(rate, ci)], [max(0.0, c[1] - r_) for r_, c in zip(rate, ci)]],
                    fmt="o-", color="tab:blue", capsize=3)
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel("success")
        ax.set_title(f"{meta['name']}: {n} runs", fontsize=9)
        ax.grid(alpha=0.3)
        for ax, m in zip(axes[1:], metrics):
            for v, g in groups:
                for r in g:
                    y = as_number(r[m])
                    if y is None:
                        continue
                    x = x_of(r, v) if numeric else xpos[v]
                    ax.plot(x, y, "o", ms=3.5, alpha=0.7, color="tab:green" if r["success"] == "1" else "tab:red")
            med = [float(np.median([as_number(r[m]) for r in g if as_number(r[m]) is not None]))
                   if any(as_number(r[m]) is not None for r in g) else float("nan") for _, g in groups]
            ax.plot(xs, med, "-", color="0.3", lw=1)
            ys = [as_number(r[m]) for r in rows if as_number(r[m]) is not None]
            if ys and min(ys) > 0 and max(ys) > 100 * min(ys):  # spans decades: log scale
                ax.set_yscale("log")
            ax.set_ylabel(m.replace("claims.", "").replace("_", " "), fontsize=7)
            ax.grid(alpha=0.3)
        if not numeric:
            axes[-1].set_xticks(range(len(groups)))
            axes[-1].set_xticklabels([os.path.basename(v) for v, _ in groups], fontsize=7, rotation=15)
        axes[-1].set_xlabel(name + "  (green: claims met, red: not met; line: median)")
        fig.tight_layout()
        png = os.path.join(rep, f"vs_{re.sub(r'[^A-Za-z0-9_.-]', '_', name)}.png")
        fig.savefig(png, dpi=80)
        plt.close(fig)
        lines += [f"![{name}]({os.path.basename(png)})", ""]
    lines += ["## Metrics over every run that ended normally", "",
              "| metric | n | mean | std | min | p5 | median | p95 | max |", "|---|---|---|---|---|---|---|---|---|"]
    for m in metrics:
        xs = np.array([as_number(r[m]) for r in ok if as_number(r[m]) is not None])
        if len(xs):
            q = np.quantile(xs, [0.05, 0.5, 0.95])
            lines.append(f"| {m} | {len(xs)} | {fmt(xs.mean())} | {fmt(xs.std())} | {fmt(xs.min())} | {fmt(q[0])} | "
                         f"{fmt(q[1])} | {fmt(q[2])} | {fmt(xs.max())} |")
        else:
            lines.append(f"| {m} | 0 | - | - | - | - | - | - | - |")
    fails = {}
    for r in rows:
        for c in filter(None, r["claims_failed"].split("; ")):
            key = re.sub(r"[-0-9.]+(e[-+]?\d+)?", "#", c)
            fails[key] = fails.get(key, 0) + 1
    if fails:
        lines += ["", "## Claims not met (runs)", ""] + [f"- {v}: {k}" for k, v in sorted(fails.items(), key=lambda x: -x[1])]
    bad = [r for r in rows if r["status"] != "ok"]
    if bad:
        lines += ["", "## Runs that failed", "", "| sample | status | exit code | process | log tail |", "|---|---|---|---|---|"]
        for r in bad:
            lines.append(f"| {r['sample']} | {r['status']} | {r['exit_code']} | {r['failed_process']} | "
                         f"{r['log_tail'][-200:].replace('|', '/')} |")
    parquet = os.path.exists(os.path.join(out, "results.parquet"))
    lines += ["", f"Table: `results.csv`" + (" and `results.parquet`" if parquet else
              " (no `results.parquet`: pyarrow is not importable here)") + "."]
    with open(os.path.join(rep, "report.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"uvms_campaign: wrote {rep}/report.md and {len(params)} plot(s)")
    return 0
