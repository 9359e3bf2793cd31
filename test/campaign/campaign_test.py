#!/usr/bin/python3
"""ctest -L campaign: tools/uvms_campaign through the real stack (short runs of team_2uvms).

Usage: campaign_test.py SOURCE BUILD TMP MODE [PORT_BASE] [REFERENCE_TMP]
MODE:
  local        test/campaign/small.yaml (6 runs) on a LocalCluster of 2 workers: every row, each
               run's merged config holds its parameters, one multicast port per sample, the
               paper-claims verdict and the metrics agree with each run's own files; the report.
  distributed  the same spec through `dask scheduler` + two `dask worker` processes started here on
               loopback (--scheduler): every row, both workers ran samples, and the table equals
               the local campaign's (REFERENCE_TMP) but for the wall-time and worker columns.
  failing      test/campaign/one_fails.yaml: the sample the plant refuses is a row (exit code 2, the
               failing process and its log tail naming the key); the others finish.
  resume       small.yaml killed (SIGKILL of the campaign process) after two rows: no process of it
               is left; --resume runs only the missing samples (the finished runs untouched) and
               the table equals the local campaign's (REFERENCE_TMP).
  bad_spec     bad specs (unknown key path, bad distribution, ...) exit 2 naming file and key.
"""
import csv
import json
import os
import signal
import subprocess
import sys
import time

src, build, tmp, mode = sys.argv[1:5]
import shutil
shutil.rmtree(os.path.join(tmp, "c"), ignore_errors=True)  # each test starts clean
extra = sys.argv[5:]
tool = os.path.join(src, "tools", "uvms_campaign")
small = os.path.join(src, "test", "campaign", "small.yaml")
fails = []
os.makedirs(tmp, exist_ok=True)
env = dict(os.environ, MPLCONFIGDIR=os.path.join(tmp, "mpl"))


def check(cond, what):
    print(("ok: " if cond else "FAIL: ") + what, flush=True)
    if not cond:
        fails.append(what)
    return cond


def finish():
    print("campaign_test %s: %s" % (mode, "FAILED: " + "; ".join(fails) if fails else "passed"))
    sys.exit(1 if fails else 0)


def campaign(args, out, timeout=170):
    t0 = time.monotonic()
    p = subprocess.run([tool, "run"] + args + ["--out", out, "--build-dir", build, "--no-progress"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout, env=env)
    print(p.stdout[-3000:])
    print("campaign exit code %d in %.1f s" % (p.returncode, time.monotonic() - t0), flush=True)
    return p


def table(out):
    with open(os.path.join(out, "results.csv")) as f:
        return list(csv.DictReader(f))


def deterministic(rows):
    meta_cols = ("wall_time_s", "worker")
    return [{k: v for k, v in r.items() if k not in meta_cols} for r in rows]


def check_small_table(out, n=6):
    rows = table(out)
    check(len(rows) == n and [int(r["sample"]) for r in rows] == list(range(n)),
          "results.csv has the %d rows in sample order (got %s)" % (n, [r["sample"] for r in rows]))
    expect = [(a, s) for a in (0.0, 0.3, 0.6) for s in (11, 12)]
    ports = set()
    for r, (amp, seed) in zip(rows, expect):
        run = os.path.join(out, r["run"])
        check(r["status"] == "ok" and r["exit_code"] == "0", "sample %s ran (status %s, exit %s)"
              % (r["sample"], r["status"], r["exit_code"]))
        check(float(r["amplitude"]) == amp and int(r["seed"]) == seed,
              "sample %s has amplitude %s, seed %s (expected %s, %s)" % (r["sample"], r["amplitude"], r["seed"], amp, seed))
        try:
            cfg = json.load(open(os.path.join(run, "config.json")))
            summary = json.load(open(os.path.join(run, "summary.json")))
        except OSError as e:
            check(False, "sample %s: %s" % (r["sample"], e))
            continue
        a = cfg["current"]["amplitude_m_s"]
        check(a == [amp, amp, 0.0] and cfg["seed"] == seed and cfg["current"]["half_period_s"] == [15.0, 15.0, 15.0],
              "sample %s: the run's merged config has amplitude %s, seed %s, the base's other keys" % (r["sample"], a, cfg["seed"]))
        check(abs(summary["sim_time_s"] - 20.0) < 0.2, "sample %s ran 20 s (sim_time_s %s)" % (r["sample"], summary["sim_time_s"]))
        check(float(r["final_object_position_error_m"]) == summary["final_object_position_error_m"],
              "sample %s: the metric is the run's summary.json figure (%s)" % (r["sample"], r["final_object_position_error_m"]))
        claims = open(os.path.join(run, "claims.txt")).read()
        check((r["success"] == "1") == ("FAIL" not in claims) and r["claims_failed"].count(";") + 1 ==
              (claims.count("FAIL: ") or 1), "sample %s: the verdict is uvms_claims.py's (success %s)" % (r["sample"], r["success"]))
        ports.add(open(os.path.join(run, "lcm_url.txt")).read().strip())
    check(len(ports) == n, "every sample had its own multicast port (%d distinct)" % len(ports))
    # After 20 s of a 120 s scenario no run is at the goal: the claims fail, for a reason named.
    check(all(r["success"] == "0" and "final error is outside" in r["claims_failed"] for r in rows),
          "20 s runs do not meet the paper's claims and say why")
    return rows


if mode == "local":
    out = os.path.join(tmp, "c")
    p = campaign([small, "--workers", "2", "--port-base", extra[0]], out)
    check(p.returncode == 0, "the campaign exits 0")
    check("LocalCluster of 2 workers" in p.stdout, "it ran on a LocalCluster of 2 workers")
    rows = check_small_table(out)
    check(len({r["worker"] for r in rows}) == 2, "both workers ran samples (%s)" % sorted({r["worker"] for r in rows}))
    rp = subprocess.run([tool, "report", out], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    print(rp.stdout)
    md = open(os.path.join(out, "report", "report.md")).read() if rp.returncode == 0 else ""
    check(rp.returncode == 0 and "| 0.3 | 2 | 0 | 0/2 |" in md and "| 11 | 3 | 0 | 0/3 |" in md,
          "the report has the success rate per amplitude and per seed")
    for name in ("amplitude", "seed"):
        png = os.path.join(out, "report", "vs_%s.png" % name)
        check(os.path.exists(png) and open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n", "plot %s" % png)
    finish()

if mode == "distributed":
    out = os.path.join(tmp, "c")
    sched_file = os.path.join(tmp, "scheduler.json")
    for f in (sched_file,):
        if os.path.exists(f):
            os.remove(f)
    procs = []
    logs = [open(os.path.join(tmp, n + ".log"), "w") for n in ("scheduler", "worker1", "worker2")]
    try:
        procs.append(subprocess.Popen(["dask", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                       "--scheduler-file", sched_file], stdout=logs[0], stderr=subprocess.STDOUT))
        for _ in range(200):
            if os.path.exists(sched_file) and os.path.getsize(sched_file) > 0:
                break
            time.sleep(0.1)
        addr = json.load(open(sched_file))["address"]
        print("scheduler at", addr)
        for i in (1, 2):
            procs.append(subprocess.Popen(["dask", "worker", addr, "--nthreads", "1", "--nworkers", "1",
                                           "--name", "w%d" % i, "--no-dashboard", "--local-directory",
                                           os.path.join(tmp, "w%d" % i)], stdout=logs[i], stderr=subprocess.STDOUT))
        sys.path.insert(0, "/usr/lib/python3/dist-packages")
        from distributed import Client
        with Client(addr, timeout=30) as c:
            c.wait_for_workers(2, timeout=60)
            check(len(c.scheduler_info()["workers"]) == 2, "two dask workers joined the scheduler")
        p = campaign([small, "--scheduler", addr, "--port-base", extra[0]], out)
        check(p.returncode == 0, "the campaign exits 0")
        check("(2 workers)" in p.stdout, "it ran on the scheduler's 2 workers")
        rows = check_small_table(out)
        workers = sorted({r["worker"].split("/")[-1] for r in rows})
        check(workers == ["w1", "w2"], "both dask workers ran samples (%s)" % workers)
        ref = table(os.path.join(extra[1], "c"))
        check(deterministic(rows) == deterministic(ref),
              "the table equals the local campaign's (%s) but for wall_time_s and worker" % extra[1])
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
    finish()

if mode == "failing":
    out = os.path.join(tmp, "c")
    p = campaign([os.path.join(src, "test", "campaign", "one_fails.yaml"), "--workers", "2", "--port-base", extra[0]], out)
    check(p.returncode == 0, "the campaign exits 0 (a failed run is data)")
    rows = table(out)
    check(len(rows) == 3, "three rows (%d)" % len(rows))
    if len(rows) == 3:
        good, bad, good2 = rows
        check(good["status"] == "ok" and good2["status"] == "ok", "the other samples finished (%s, %s)"
              % (good["status"], good2["status"]))
        check(bad["status"] == "failed" and bad["exit_code"] == "2", "the refused sample: status %s, exit code %s"
              % (bad["status"], bad["exit_code"]))
        check(bad["failed_process"].startswith("uvms_plant"), "the failing process is named (%r)" % bad["failed_process"])
        check("object.mass_kg" in bad["log_tail"] and "RUN/sample.yaml" in bad["log_tail"],
              "the log tail names the key and the file (%r)" % bad["log_tail"][:300])
        check(bad["final_object_position_error_m"] == "" and good["final_object_position_error_m"] != "",
              "no metrics for the failed run, metrics for the others")
        shares = [float(r["follower_load_share"]) for r in rows]
        check(all(0.4 <= s < 0.6 for s in shares) and len(set(shares)) == 3, "drawn load shares %s" % shares)
        cfg = json.load(open(os.path.join(out, good2["run"], "config.json")))
        check(cfg["vehicles"][1]["controller"]["load_share"] == shares[2] and cfg["object"]["mass_kg"] == 24.0
              and cfg["vehicles"][0]["mission"]["goal_position_m"] == [8.0, 0.0, 10.0],
              "the third run's config has its load share and mass, and the rest of the vehicles list")
    finish()

if mode == "resume":
    out = os.path.join(tmp, "c")
    args = [tool, "run", small, "--out", out, "--build-dir", build, "--workers", "2", "--port-base", extra[0], "--no-progress"]
    log = open(os.path.join(tmp, "first.log"), "w")
    first = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=env)
    rows_path = os.path.join(out, "rows.jsonl")
    t0 = time.monotonic()
    def running_runs():  # runs whose plant has started and not ended (no wall_time_s.txt yet)
        runs = os.path.join(out, "runs")
        busy = []
        for d in (sorted(os.listdir(runs)) if os.path.isdir(runs) else []):
            try:
                started = "uvms_plant" in open(os.path.join(runs, d, "pids.txt")).read()
            except OSError:
                continue
            if started and not os.path.exists(os.path.join(runs, d, "wall_time_s.txt")):
                busy.append(d)
        return busy
    while time.monotonic() - t0 < 150:
        if os.path.exists(rows_path) and sum(1 for _ in open(rows_path)) >= 2 and running_runs():
            break
        time.sleep(0.02)
    busy = running_runs()
    first.send_signal(signal.SIGKILL)
    first.wait()
    done = [json.loads(l)["sample"] for l in open(rows_path)]
    print("killed after the rows of samples", done, "with runs", busy, "running")
    check(2 <= len(done) < 6 and busy, "killed with 2-5 of 6 rows (%d) and runs running (%s)" % (len(done), busy))
    # Nothing of the killed campaign is left running: every run's processes were stopped
    # (run_scenario.sh gets SIGTERM when the campaign dies: PR_SET_PDEATHSIG).
    time.sleep(8)
    check(not any(os.path.exists(os.path.join(out, "runs", d, f)) for d in busy for f in ("wall_time_s.txt", "summary.json")),
          "the runs that were running were stopped, not finished (%s)" % busy)
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open("/proc/%s/cmdline" % pid, "rb") as f:
                if out.encode() + b"/" in f.read() and int(pid) != os.getpid():
                    check(False, "process %s of the killed campaign is alive" % pid)
        except OSError:
            pass
    alive = []
    for d in sorted(os.listdir(os.path.join(out, "runs"))):
        pf = os.path.join(out, "runs", d, "pids.txt")
        for line in (open(pf) if os.path.exists(pf) else []):
            pid = int(line.split()[0])
            try:
                os.kill(pid, 0)
                with open("/proc/%d/cmdline" % pid, "rb") as f:
                    if b"uvms_" in f.read():
                        alive.append((d, line.strip()))
            except (OSError, ProcessLookupError):
                pass
    check(not alive, "no process of the killed campaign is alive (%s)" % alive)
    stamps = {s: os.stat(os.path.join(out, "runs", "s%05d" % s, "summary.json")).st_mtime_ns for s in done}
    p = campaign([small, "--workers", "2", "--port-base", extra[0], "--resume"], out)
    check(p.returncode == 0, "--resume exits 0")
    check("%d with a row, %d to run" % (len(done), 6 - len(done)) in p.stdout,
          "--resume runs only the %d missing samples" % (6 - len(done)))
    ran = [l for l in p.stdout.splitlines() if l.startswith("uvms_campaign: sample ")]
    check(len(ran) == 6 - len(done) and not any("sample %d:" % s in l for s in done for l in ran),
          "the finished samples did not run again (%d ran)" % len(ran))
    check(all(os.stat(os.path.join(out, "runs", "s%05d" % s, "summary.json")).st_mtime_ns == stamps[s] for s in done),
          "the finished runs' files are untouched")
    rows = check_small_table(out)
    ref = table(os.path.join(extra[1], "c"))
    check(deterministic(rows) == deterministic(ref), "the resumed table equals the local campaign's")
    again = campaign([small, "--workers", "2", "--port-base", extra[0]], out)
    check(again.returncode == 2 and "--resume" in again.stdout, "a second run into the same --out without --resume exits 2")
    finish()

if mode == "bad_spec":
    base = os.path.join(src, "config", "scenarios", "team_2uvms.yaml")
    cases = [
        ("unknown_key", "parameters: [{key: 'current.amplitud_m_s[0]', grid: [0.1]}]",
         ["parameters[0]", "current.amplitud_m_s[0]", "unknown key path", "did you mean", "current.amplitude_m_s"]),
        ("unknown_vehicle_key", "parameters: [{key: 'vehicles[1].controller.load_shar', grid: [0.5]}]",
         ["parameters[0]", "vehicles[1].controller.load_shar", "no loader", "load_share"]),
        ("index_out_of_range", "parameters: [{key: 'vehicles[5].grasp_point_m', grid: [[0, 0, 0]]}]",
         ["vehicles[5].grasp_point_m", "vehicles has 2 elements"]),
        ("bad_distribution", "parameters: [{key: object.mass_kg, distribution: {name: gaussian, mean: 20, std: 1}}]",
         ["parameters[0] (object.mass_kg)", "unknown distribution 'gaussian'", "normal"]),
        ("bad_bounds", "parameters: [{key: object.mass_kg, distribution: {name: uniform, low: 30, high: 10}}]",
         ["parameters[0] (object.mass_kg)", "low (30) must be below high (10)"]),
        ("scalar_for_list", "parameters: [{key: current.amplitude_m_s, grid: [0.3]}]",
         ["current.amplitude_m_s is a list", "current.amplitude_m_s[0]"]),
        ("unknown_spec_key", "parameter: [{key: seed, grid: [1]}]", ["unknown key parameter"]),
        ("no_grid", "parameters: [{key: seed}]", ["parameters[0] (seed)", "grid"]),
        ("bad_metric", "parameters: [{key: seed, grid: [1]}]\nmetrics: [final_error]", ["unknown metric 'final_error'"]),
        ("missing_include", "parameters: [{key: include, grid: [nosuch.yaml]}]", ["include: no file 'nosuch.yaml'"]),
    ]
    for name, body, needles in cases:
        spec = os.path.join(tmp, name + ".yaml")
        with open(spec, "w") as f:
            f.write("base: %s\n%s\n" % (base, body))
        p = subprocess.run([tool, "run", spec, "--out", os.path.join(tmp, "out_" + name), "--build-dir", build],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60, env=env)
        msg = p.stderr.strip()
        check(p.returncode == 2 and spec in msg and all(n in msg for n in needles),
              "%s: exit %d, %s" % (name, p.returncode, msg[:400]))
        check(not os.path.exists(os.path.join(tmp, "out_" + name, "runs")), "%s: nothing ran" % name)
    finish()

print("campaign_test: unknown mode", mode)
sys.exit(2)
