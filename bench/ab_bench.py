#!/usr/bin/python3
"""A/B benchmarks of issue 22 (docs/PERFORMANCE.md, "Results now"): this tree (B) against a
baseline tree (A), interleaved; run through `bench/run_benchmarks.sh --baseline REV`.

Each pair runs every measurement once with A and once with B, right after each other (the order
alternates from pair to pair: A B, B A, A B, ...), so that both see the same load; every figure
is reported as the ratio B/A (or A/B: always "how many times better B is") with its median,
min and max over the pairs. Absolute figures of every run are in the JSON too.

Measurements (each tree with its own scripts/run_scenario.sh, build and tools):
  paper       the paper scenario through the whole stack in lockstep (run_scenario.sh
              --no-video). run = from the script's start (config checks, process starts, world
              build, hellos, the loop, the shutdown) to the moment it writes wall_time_s.txt,
              i.e. before the exports; RTF = simulated s / run. startup = from the script's
              start to the plant's first tick (the plant's last log line minus its loop wall).
              exports = the rest of the script (CSV, summary, plots), as a fraction of run.
  team16      16 UVMSs (each tree's bench/make_team.py 16, --team-duration simulated s),
              run_scenario.sh --log-only: run as above.
  team8       the same with 8 UVMSs (B only; linearity: run(16) / run(8)).
  onboard     B only: config/scenarios/paper_4uvms_onboard.yaml (sensors.nav.source: onboard)
              against B's paper run of the same pair, both --log-only: run(onboard) / run(plant).
  video       each tree's uvms_render on its own paper run.lcm, --from/--to (the same range),
              1280x720: frames / wall of the whole process.
  accuracy    B only, once: a paper run at a 4x finer physics step; every paper run of B is
              compared with it (bench/compare_truth.py, the instants both have): largest object
              position difference.
  campaign    B only, once at the end: tools/uvms_campaign on --campaign-runs paper runs with
              2 workers: runs per hour.
"""
import argparse
import datetime
import json
import os
import re
import shutil
import statistics
import subprocess
import time

from run_benchmarks import HERE, ROOT, fail, last_line, load1, plant_figures, run, write_results

TARGETS = {  # measurement -> (ratio key, target, "ge" / "le")
    "paper_rtf": (3.0, "ge"),
    "team16_rtf": (2.5, "ge"),
    "video_fps": (2.0, "ge"),
}


def plant_line(out):
    """(sim s, loop wall s, plant cpu s, the time its log was last written) of a run's plant."""
    path = os.path.join(out, "logs", "plant.log")
    f = plant_figures(last_line(path, "finished at"))
    return f["sim_s"], f["loop_wall_s"], f["plant_cpu_s"], os.stat(path).st_mtime_ns * 1e-9


class Tree:
    def __init__(self, tag, root, build):
        self.tag, self.root, self.build = tag, os.path.abspath(root), os.path.abspath(build)
        self.script = os.path.join(self.root, "scripts", "run_scenario.sh")
        self.paper = os.path.join(self.root, "config", "scenarios", "paper_4uvms.yaml")
        for p in (self.script, self.paper, os.path.join(self.build, "plant_sim", "uvms_plant")):
            if not os.path.exists(p):
                fail(f"tree {tag}: {p} missing")

    def scenario(self, config, out, extra=()):
        """run_scenario.sh CONFIG --out OUT EXTRA...; the phases of the run from its files."""
        shutil.rmtree(out, ignore_errors=True)
        l0 = load1()
        t0 = time.time()
        run([self.script, config, "--out", out, "--build-dir", self.build, *extra],
            log=out + ".stdout")
        t2 = time.time()
        sim, loop, cpu, t_plant_end = plant_line(out)
        t1 = os.stat(os.path.join(out, "wall_time_s.txt")).st_mtime_ns * 1e-9
        f = {"sim_s": sim, "loop_wall_s": loop, "plant_cpu_s": cpu,
             "run_s": t1 - t0, "startup_s": t_plant_end - loop - t0, "shutdown_s": t1 - t_plant_end,
             "exports_s": t2 - t1, "load_before": l0, "load_after": load1()}
        f["rtf"] = sim / f["run_s"]
        f["exports_fraction"] = f["exports_s"] / f["run_s"]
        return f

    def render(self, log, config, out, t_from, t_to):
        l0 = load1()
        t0 = time.time()
        run([os.path.join(self.build, "tools", "uvms_render"), log, "--config", config, "--from", str(t_from),
             "--to", str(t_to), "--out", out], log=out + ".log")
        wall = time.time() - t0
        frames = int(round((t_to - t_from) * 30.0))
        return {"wall_s": wall, "frames": frames, "fps": frames / wall, "load_before": l0, "load_after": load1()}


def stats(xs):
    return {"median": statistics.median(xs), "min": min(xs), "max": max(xs), "n": len(xs), "values": xs}


def main():
    ap = argparse.ArgumentParser(description="A/B benchmarks against a baseline tree (docs/PERFORMANCE.md)")
    ap.add_argument("--baseline-root", required=True, help="the baseline's source tree")
    ap.add_argument("--baseline-build", required=True, help="the baseline's build directory")
    ap.add_argument("--baseline-rev", default="", help="the baseline's commit (for the JSON)")
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default="/tmp/uvms_ab")
    ap.add_argument("--json", default=os.path.join(HERE, "results.json"))
    ap.add_argument("--pairs", type=int, default=None, help="interleaved pairs (default 5; --quick: 3)")
    ap.add_argument("--team-duration", type=float, default=60.0)
    ap.add_argument("--video-from", type=float, default=100.0)
    ap.add_argument("--video-to", type=float, default=110.0)
    ap.add_argument("--campaign-runs", type=int, default=4)
    ap.add_argument("--skip", default="", help="comma list: paper,team16,team8,onboard,video,accuracy,campaign")
    ap.add_argument("--quick", action="store_true",
                    help="3 pairs (unless --pairs), 30 s teams, 151 frames, 2 campaign runs (a check, not the figures)")
    a = ap.parse_args()
    if a.quick:
        a.team_duration, a.video_to, a.campaign_runs = 30.0, a.video_from + 5.0, 2
    if a.pairs is None:
        a.pairs = 3 if a.quick else 5
    if a.pairs < 1:
        fail("--pairs must be at least 1", 2)
    skip = set(filter(None, a.skip.split(",")))
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    A = Tree("A", a.baseline_root, a.baseline_build)
    B = Tree("B", ROOT, a.build_dir)
    res = {"date_utc": datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"), "nproc": os.cpu_count(),
           "baseline": {"rev": a.baseline_rev, "root": A.root, "build": A.build},
           "this": {"rev": subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD"], stdout=subprocess.PIPE,
                                          text=True).stdout.strip(), "build": B.build},
           "pairs": a.pairs, "runs": []}

    teams = {}
    if not {"team16", "team8"} <= skip:
        for t in (A, B):
            for n in (8, 16):
                cfg = os.path.join(out, f"team{n}_{t.tag}.yaml")
                run([os.path.join(t.root, "bench", "make_team.py"), str(n), cfg, "--duration", str(a.team_duration)])
                teams[(t.tag, n)] = cfg

    fine = None
    if "accuracy" not in skip and "paper" not in skip:
        print("accuracy: B's paper scenario at a 4x finer physics step ...", flush=True)
        text = open(os.path.join(ROOT, "config", "params", "sim_defaults.yaml")).read()
        h = float(re.search(r"physics_step_s:\s*([0-9.e-]+)", text).group(1))
        cfg = os.path.join(out, "paper_fine.yaml")
        with open(cfg, "w") as fh:
            fh.write(f"include: [{B.paper}]\nsim: {{physics_step_s: {h / 4:.10g}}}\n")
        d = os.path.join(out, "paper_fine")
        f = B.scenario(cfg, d, ["--no-video", "--no-plots"])
        fine = os.path.join(d, "csv", "SIM_TRUTH.csv")
        res["accuracy_fine_run"] = {"physics_step_s": h / 4, **f}

    for i in range(a.pairs):
        order = (A, B) if i % 2 == 0 else (B, A)
        pr = {}
        for t in order:
            r = {}
            tag = t.tag
            if "paper" not in skip:
                print(f"pair {i + 1}/{a.pairs} {tag}: paper scenario ...", flush=True)
                d = os.path.join(out, f"paper_{tag}_{i}")
                r["paper"] = t.scenario(t.paper, d, ["--no-video"])
                if tag == "B" and fine:
                    cmp = json.loads(run([os.path.join(HERE, "compare_truth.py"), os.path.join(d, "csv", "SIM_TRUTH.csv"),
                                          fine]))
                    r["paper"]["accuracy"] = cmp
                if tag == "B" and "onboard" not in skip:
                    print(f"pair {i + 1}/{a.pairs} B: plant and onboard navigation (log only) ...", flush=True)
                    r["plant_nav"] = t.scenario(t.paper, d + "_lo", ["--log-only"])
                    r["onboard_nav"] = t.scenario(os.path.join(t.root, "config", "scenarios", "paper_4uvms_onboard.yaml"),
                                                  d + "_onboard", ["--log-only"])
                if "video" not in skip:
                    print(f"pair {i + 1}/{a.pairs} {tag}: video ...", flush=True)
                    r["video"] = t.render(os.path.join(d, "run.lcm"), t.paper, os.path.join(out, f"video_{tag}_{i}.mp4"),
                                          a.video_from, a.video_to)
            for n in (16, 8):
                if f"team{n}" in skip or (n == 8 and tag == "A"):
                    continue
                print(f"pair {i + 1}/{a.pairs} {tag}: {n} UVMSs ...", flush=True)
                r[f"team{n}"] = t.scenario(teams[(tag, n)], os.path.join(out, f"team{n}_{tag}_{i}"), ["--log-only"])
            pr[tag] = r
        res["runs"].append(pr)

    ratios = {}
    runs = res["runs"]

    def collect(key, fn):
        xs = [fn(p) for p in runs]
        xs = [x for x in xs if x is not None]
        if xs:
            ratios[key] = stats(xs)

    if "paper" not in skip:
        collect("paper_rtf", lambda p: p["B"]["paper"]["rtf"] / p["A"]["paper"]["rtf"])
        collect("paper_loop_speedup", lambda p: p["A"]["paper"]["loop_wall_s"] / p["B"]["paper"]["loop_wall_s"])
        collect("startup_s_B", lambda p: p["B"]["paper"]["startup_s"])
        collect("startup_s_A", lambda p: p["A"]["paper"]["startup_s"])
        collect("exports_fraction_B", lambda p: p["B"]["paper"]["exports_fraction"])
        collect("exports_fraction_A", lambda p: p["A"]["paper"]["exports_fraction"])
        collect("exports_speedup", lambda p: p["A"]["paper"]["exports_s"] / p["B"]["paper"]["exports_s"])
        if fine:
            collect("accuracy_max_m", lambda p: p["B"]["paper"]["accuracy"]["max_object_position_diff_m"])
        if "onboard" not in skip:
            collect("onboard_over_plant_nav_B", lambda p: p["B"]["onboard_nav"]["run_s"] / p["B"]["plant_nav"]["run_s"])
        if "video" not in skip:
            collect("video_fps", lambda p: p["B"]["video"]["fps"] / p["A"]["video"]["fps"])
    if "team16" not in skip:
        collect("team16_rtf", lambda p: p["B"]["team16"]["rtf"] / p["A"]["team16"]["rtf"])
        if "team8" not in skip:
            collect("team16_over_team8_loop_B", lambda p: p["B"]["team16"]["loop_wall_s"] / p["B"]["team8"]["loop_wall_s"])

    if "campaign" not in skip:
        print(f"campaign: {a.campaign_runs} paper runs, 2 workers ...", flush=True)
        spec = os.path.join(out, "campaign_paper.yaml")
        with open(spec, "w") as fh:
            seeds = ", ".join(str(k + 1) for k in range(a.campaign_runs))
            fh.write(f"name: bench_paper\nbase: {B.paper}\nparameters:\n  - {{name: seed, key: seed, grid: [{seeds}]}}\n")
        cdir = os.path.join(out, "campaign")
        shutil.rmtree(cdir, ignore_errors=True)
        l0 = load1()
        t0 = time.time()
        run([os.path.join(ROOT, "tools", "uvms_campaign"), "run", spec, "--out", cdir, "--workers", "2",
             "--build-dir", B.build, "--no-progress"], log=cdir + ".log")
        wall = time.time() - t0
        res["campaign"] = {"runs": a.campaign_runs, "wall_s": wall, "runs_per_hour": a.campaign_runs * 3600.0 / wall,
                           "workers": 2, "load_before": l0, "load_after": load1()}

    res["ratios"] = ratios
    write_results(a.json, res, print_table)


def print_table(res):
    r = res["ratios"]
    print(f"\n{res['date_utc']} UTC, {res['nproc']} cores; A = baseline {res['baseline']['rev'] or res['baseline']['root']},"
          f" B = this tree {res['this']['rev'][:7]}; {res['pairs']} interleaved pairs")
    print(f"{'figure':52s} {'median':>8s} {'min':>8s} {'max':>8s}  target")
    rows = [
        ("paper_rtf", "paper, end-to-end RTF, B/A", ">= 3", lambda m: m >= 3.0),
        ("paper_loop_speedup", "  the plant's loop alone, A/B", "", None),
        ("startup_s_B", "start-up of B [s]", "<= 1 s", lambda m: m <= 1.0),
        ("startup_s_A", "start-up of A [s]", "", None),
        ("exports_fraction_B", "exports / run wall, B", "<= 0.25", lambda m: m <= 0.25),
        ("exports_fraction_A", "exports / run wall, A", "", None),
        ("exports_speedup", "  exports, A/B", "", None),
        ("team16_rtf", "16 UVMSs, RTF B/A", ">= 2.5", lambda m: m >= 2.5),
        ("team16_over_team8_loop_B", "  B: loop(16) / loop(8)", "<= ~2", None),
        ("video_fps", "video frames/s, B/A", ">= 2", lambda m: m >= 2.0),
        ("onboard_over_plant_nav_B", "B: onboard / plant navigation, run wall", "<= 1.2", lambda m: m <= 1.2),
        ("accuracy_max_m", "B: max |p_O(h) - p_O(h/4)| [m] (every run)", "< 0.01", None),
    ]
    for key, label, target, ok in rows:
        if key not in r:
            continue
        s = r[key]
        verdict = ""
        if ok is not None:
            verdict = "met" if ok(s["median"]) else "NOT met"
        if key == "accuracy_max_m":
            verdict = "met" if s["max"] < 0.01 else "NOT met"
        print(f"{label:52s} {s['median']:8.3f} {s['min']:8.3f} {s['max']:8.3f}  {target} {verdict}  (n={s['n']})")
    if "campaign" in res:
        c = res["campaign"]
        print(f"campaign: {c['runs']} paper runs on 2 workers in {c['wall_s']:.1f} s: {c['runs_per_hour']:.0f} runs/hour")


if __name__ == "__main__":
    main()
