#!/usr/bin/python3
"""The benchmarks of issue 7 (docs/PERFORMANCE.md); run through bench/run_benchmarks.sh.

1. stack: the paper scenario in lockstep through the whole stack (scripts/run_scenario.sh
   --no-video: uvms_logger, uvms_plant, one uvms_ctrl per vehicle): wall time, real-time factor,
   CPU seconds per process, the lockstep round trip per tick (median, p99).
2. plant alone: uvms_plant --commands-from the log of run 1 (the commands of run 1, nothing
   awaited, no other process): the stack's overhead is wall(1) / wall(2).
3. teams of 2, 4, 8, 16 UVMSs (bench/make_team.py) through the whole stack.
4. OctoMap resolution 0.2, 0.1, 0.05 m of the paper's world: us per physics step and peak RSS
   (build/bench/uvms_bench_plant --teams 0).
5. accuracy: the paper scenario through the stack at the default physics step and at a 4x finer
   one (both with SIM_TRUTH at 10 Hz so that their instants coincide): the largest distance
   between the two object trajectories (bench/compare_truth.py).
Figures are printed as a table and written to bench/results.json (or --json FILE). Every figure
carries the load average (/proc/loadavg, 1 min) read just before and after it.
"""
import argparse
import datetime
import json
import os
import re
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PAPER = os.path.join(ROOT, "config", "scenarios", "paper_4uvms.yaml")


PROG = os.path.splitext(os.path.basename(sys.argv[0]))[0]  # run_benchmarks or ab_bench


def fail(msg, code=1):
    print(f"{PROG}: error: {msg}", file=sys.stderr)
    sys.exit(code)


def load1():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def run(cmd, log=None, **kw):
    """CMD's output (stdout and stderr), also written to `log` if given; fails on a non-zero exit."""
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    if log:
        with open(log, "w") as fh:
            fh.write(r.stdout)
    if r.returncode != 0:
        fail(f"{' '.join(cmd)} exited with {r.returncode}:\n{r.stdout[-3000:]}")
    return r.stdout


def write_results(path, res, print_table):
    """Writes res as JSON to path, then prints its table (print_table(res))."""
    with open(path, "w") as fh:
        json.dump(res, fh, indent=2)
        fh.write("\n")
    print_table(res)
    print(f"written: {path}")


def last_line(path, pattern):
    with open(path) as f:
        lines = [l for l in f if re.search(pattern, l)]
    if not lines:
        fail(f"{path}: no line matching '{pattern}'")
    return lines[-1]


def num(pattern, text, what):
    m = re.search(pattern, text)
    if not m:
        fail(f"cannot find {what} in: {text.strip()}")
    return float(m.group(1))


def plant_figures(line):
    """Parses uvms_plant's final line."""
    f = {"sim_s": num(r"at t = ([0-9.e+-]+) s", line, "sim time"),
         "loop_wall_s": num(r"in ([0-9.e+-]+) s wall", line, "wall time"),
         "plant_cpu_s": num(r"cpu ([0-9.e+-]+) s", line, "cpu")}
    f["loop_rtf"] = f["sim_s"] / f["loop_wall_s"]
    m = re.search(r"round trip median ([0-9.e+-]+) us, p99 ([0-9.e+-]+) us, total ([0-9.e+-]+) s", line)
    if m:
        f["round_trip_median_us"], f["round_trip_p99_us"] = float(m.group(1)), float(m.group(2))
        f["round_trip_total_s"] = float(m.group(3))
    return f


def scenario_config(base, out, **sim):
    """A scenario that includes `base` and overrides keys of sim."""
    body = ", ".join(f"{k}: {v}" for k, v in sim.items())
    with open(out, "w") as f:
        f.write(f"include: [{base}]\n")
        if body:
            f.write(f"sim: {{{body}}}\n")
    return out


def stack_run(config, out, build, affinity, duration=None):
    """scripts/run_scenario.sh --no-video --affinity AFFINITY; returns the figures of the run."""
    l0, c0 = load1(), time.time()
    cmd = [os.path.join(ROOT, "scripts", "run_scenario.sh"), config, "--out", out, "--no-video",
           "--build-dir", build, "--affinity", affinity]
    if duration:
        cmd += ["--duration", str(duration)]
    run(cmd)
    f = plant_figures(last_line(os.path.join(out, "logs", "plant.log"), r"finished at"))
    with open(os.path.join(out, "wall_time_s.txt")) as fh:
        f["wall_s"] = float(fh.read())
    f["rtf"] = f["sim_s"] / f["wall_s"]
    cpu = {"uvms_plant": f.pop("plant_cpu_s")}
    logs = os.path.join(out, "logs")
    for name in sorted(os.listdir(logs)):
        if name.startswith("UVMS") and name.endswith(".log"):
            cpu["uvms_ctrl " + name[:-4]] = num(r"cpu ([0-9.e+-]+) s", last_line(os.path.join(logs, name), "end of run"),
                                                 "controller cpu")
    with open(os.path.join(logs, "logger.cpu_s")) as fh:
        cpu["uvms_logger"] = float(fh.read())
    f["cpu_s"] = cpu
    f["cpu_total_s"] = sum(cpu.values())
    with open(os.path.join(logs, "affinity.txt")) as fh:
        f["affinity"] = fh.read().strip()
    f["load_before"], f["load_after"] = l0, load1()
    f["elapsed_with_exports_s"] = time.time() - c0
    return f


def plant_alone(config, log, out, build):
    l0 = load1()
    port = 20000 + (os.getpid() * 7 + 13) % 20000
    line = run([os.path.join(build, "plant_sim", "uvms_plant"), "--config", config, "--commands-from", log,
                "--world-out", "", "--lcm-url", f"udpm://239.255.76.67:{port}?ttl=0"])
    with open(os.path.join(out, "plant_alone.log"), "w") as fh:
        fh.write(line)
    f = plant_figures([l for l in line.splitlines() if "finished at" in l][-1])
    f["load_before"], f["load_after"] = l0, load1()
    return f


def bench_plant(config, build):
    l0 = load1()
    out = run([os.path.join(build, "bench", "uvms_bench_plant"), "--config", config, "--teams", "0"])
    rows = [l.split() for l in out.splitlines() if l and not l.startswith("#") and not l.startswith("scene")]
    if not rows or len(rows[0]) < 11:
        fail(f"uvms_bench_plant: unexpected output:\n{out}")
    r = rows[0]
    return {"us_per_step": float(r[2]), "cpu_us_per_step": float(r[3]), "hydro_us": float(r[4]),
            "bullet_us": float(r[5]), "grasps_us": float(r[6]), "other_us": float(r[7]),
            "build_ms": float(r[8]), "peak_rss_mb": float(r[9]), "load_before": l0, "load_after": load1()}


def machine():
    model = "unknown"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    return {"nproc": os.cpu_count(), "cpu": model, "uname": " ".join(os.uname()[2:5]),
            "date_utc": datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M")}


def main():
    ap = argparse.ArgumentParser(description="issue 7 benchmarks (see docs/PERFORMANCE.md)")
    ap.add_argument("--out", default="/tmp/uvms_bench", help="run directories (default /tmp/uvms_bench)")
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build"))
    ap.add_argument("--json", default=os.path.join(HERE, "results.json"))
    ap.add_argument("--repeat", type=int, default=5, help="pairs of runs 1 and 2 (median reported; default 5)")
    ap.add_argument("--teams", default="2,4,8,16")
    ap.add_argument("--team-duration", type=float, default=120.0, help="simulated s per team run")
    ap.add_argument("--resolutions", default="0.2,0.1,0.05")
    ap.add_argument("--affinity", default="auto", choices=["auto", "shared", "none"],
                    help="CPU placement of the whole-stack runs (scripts/run_scenario.sh --affinity)")
    ap.add_argument("--skip", default="", help="comma list of parts to skip: stack,alone,teams,resolution,accuracy")
    a = ap.parse_args()
    skip = set(filter(None, a.skip.split(",")))
    os.makedirs(a.out, exist_ok=True)
    out = os.path.abspath(a.out)
    build = os.path.abspath(a.build_dir)
    res = {"machine": machine(), "scenario": PAPER}
    # The sim keys the plant runs with (its merged config is what --check validates).
    text = open(os.path.join(ROOT, "config", "params", "sim_defaults.yaml")).read()
    h = float(re.search(r"physics_step_s:\s*([0-9.e-]+)", text).group(1))
    res["physics_step_s"] = h

    if "stack" not in skip:
        # Runs 1 and 2 alternate (--repeat times), so that both see the same load; the figures
        # are those of the pair with the median overhead.
        pairs = []
        for i in range(a.repeat):
            print(f"1. paper scenario through the stack ({i + 1}/{a.repeat}) ...", flush=True)
            d = os.path.join(out, f"paper_stack_{i}")
            s1 = stack_run(PAPER, d, build, a.affinity)
            s2 = None
            if "alone" not in skip:
                print(f"2. the plant alone with the commands of run 1 ({i + 1}/{a.repeat}) ...", flush=True)
                s2 = plant_alone(PAPER, os.path.join(d, "run.lcm"), d, build)
            pairs.append((s1["loop_wall_s"] / s2["loop_wall_s"] if s2 else s1["loop_wall_s"], s1, s2))
        pairs.sort(key=lambda p: p[0])
        _, res["stack"], alone = pairs[len(pairs) // 2]
        res["stack"]["repeats_wall_s"] = sorted(p[1]["wall_s"] for p in pairs)
        if alone:
            res["plant_alone"] = alone
            res["stack_overhead"] = res["stack"]["loop_wall_s"] / alone["loop_wall_s"]
            res["stack_overhead_repeats"] = [p[0] for p in pairs]
            # The speed of this virtual machine's cores drifts by up to ~30% between two runs
            # ten seconds apart, so single pairs scatter (below 1 too); a steadier figure is the
            # ratio of the medians of all runs 1 and of all runs 2.
            med = statistics.median
            res["stack_overhead_of_medians"] = (med(p[1]["loop_wall_s"] for p in pairs) /
                                                med(p[2]["loop_wall_s"] for p in pairs))
    if "teams" not in skip:
        res["teams"] = {}
        for n in [int(x) for x in a.teams.split(",")]:
            print(f"3. team of {n} through the stack ...", flush=True)
            cfg = os.path.join(out, f"team_{n}.yaml")
            run([os.path.join(HERE, "make_team.py"), str(n), cfg, "--duration", str(a.team_duration)])
            f = stack_run(cfg, os.path.join(out, f"team_{n}"), build, a.affinity)
            f["wall_per_sim_s"] = f["wall_s"] / f["sim_s"]
            res["teams"][str(n)] = f
    if "resolution" not in skip:
        res["resolution"] = {}
        for r in a.resolutions.split(","):
            print(f"4. OctoMap resolution {r} m ...", flush=True)
            cfg = os.path.join(out, f"paper_res{r}.yaml")
            with open(cfg, "w") as fh:
                fh.write(f"include: [{PAPER}]\nworld: {{resolution_m: {r}}}\n")
            res["resolution"][r] = bench_plant(cfg, build)
    if "accuracy" not in skip:
        print(f"5. accuracy: physics step {h:g} s against {h / 4:g} s ...", flush=True)
        runs = {}
        for tag, step in (("default", h), ("fine", h / 4)):
            cfg = scenario_config(PAPER, os.path.join(out, f"paper_{tag}_step.yaml"), physics_step_s=f"{step:.10g}",
                                  truth_rate_hz=10.0)
            d = os.path.join(out, f"paper_{tag}_step")
            runs[tag] = stack_run(cfg, d, build, a.affinity)
        cmp = json.loads(run([os.path.join(HERE, "compare_truth.py"),
                              os.path.join(out, "paper_default_step", "csv", "SIM_TRUTH.csv"),
                              os.path.join(out, "paper_fine_step", "csv", "SIM_TRUTH.csv")]))
        cmp["physics_step_s"], cmp["fine_step_s"] = h, h / 4
        cmp["fine_run_wall_s"] = runs["fine"]["wall_s"]
        res["accuracy"] = cmp

    write_results(a.json, res, print_table)


def print_table(res):
    def line(label, wall=None, rtf=None, cpu=None, fig=None, fmt="8.2f"):
        cols = [f"{label:44s}", f"{wall:{fmt}}" if wall is not None else " " * 8,
                f"{rtf:7.1f}" if rtf is not None else " " * 7, f"{cpu:8.2f}" if cpu is not None else " " * 8]
        if fig is not None:
            cols.append(f" {fig['load_before']:.1f}/{fig['load_after']:.1f}")
        print(" ".join(cols).rstrip())

    m = res["machine"]
    print(f"\nmachine: {m['nproc']} cores, {m['cpu']}; physics step {res['physics_step_s']:g} s; {m['date_utc']} UTC")
    print(f"{'measurement':44s} {'wall s':>8s} {'RTF':>7s} {'cpu s':>8s}  load")
    if "stack" in res:
        s = res["stack"]
        line("1. paper, whole stack (end to end)", s["wall_s"], s["rtf"], s["cpu_total_s"], s)
        line("   plant loop (after the hellos)", s["loop_wall_s"], s["loop_rtf"])
        print("     " + s["affinity"])
        for p, c in s["cpu_s"].items():
            line("     cpu " + p, cpu=c)
        if "round_trip_median_us" in s:
            line("5. lockstep round trip median [us]", s["round_trip_median_us"], fmt="8.0f")
            line("   p99 [us]", s["round_trip_p99_us"], fmt="8.0f")
            line("   waiting for commands, total [s]", s["round_trip_total_s"])
    if "plant_alone" in res:
        p = res["plant_alone"]
        line("2. plant alone, commands of run 1", p["loop_wall_s"], p["loop_rtf"], p["plant_cpu_s"], p)
        line("   stack overhead = loop wall 1 / wall 2", res["stack_overhead"], fmt="8.3f")
        if len(res["stack_overhead_repeats"]) > 1:
            print("     every pair: " + ", ".join(f"{x:.3f}" for x in res["stack_overhead_repeats"]))
            line("   median of runs 1 / median of runs 2", res["stack_overhead_of_medians"], fmt="8.3f")
    for n, t in res.get("teams", {}).items():
        line(f"3. team of {n}: wall s per sim s", t["wall_per_sim_s"], t["rtf"], t["cpu_total_s"], t, fmt="8.4f")
    for r, b in res.get("resolution", {}).items():
        line(f"4. OctoMap {r} m: us/step", b["us_per_step"], fig=b, fmt="8.1f")
        line("   peak RSS [MB]", b["peak_rss_mb"], fmt="8.1f")
    if "accuracy" in res:
        line("accuracy: max |p_O(h) - p_O(h/4)| [m]", res["accuracy"]["max_object_position_diff_m"], fmt="8.4f")


if __name__ == "__main__":
    main()
