"""ecosystem_test.py SOURCE BUILD TMP CASE PORT: the `ecosystem` tests (docs/PLUGIN.md).

Cases:
  python_controller  examples/python_controller/station_keeper.py as UVMS0's controller in a
                     lockstep run of examples/station_keeping.yaml (0.1 m/s current, 40 s)
  cpp_controller     `cmake --install` into TMP/prefix, the C++ example configured and built
                     from outside the source tree with find_package(uvms_coop), run as above
  reader             uvms_coop.Run on a short paper_4uvms run against its CSV export
  mcap               tools/uvms_log2mcap on a short paper_4uvms run, read back with the mcap
                     library: per-channel message counts and the object pose against SIM_TRUTH
  bad_controller     --controller for a vehicle that does not exist, and a controller that
                     dies: both named, non-zero exit, no process left
  python_auth        the Python controller on an authenticated bus (--bus-key new): it and the
                     plant accept each other's messages and drop none, every recorded UVMS0_CMD
                     is signed by ctrl:UVMS0, SIM_TRUTH's payloads equal those of the same run
                     unauthenticated; uvms_coop.auth's checks (a flipped bit, a wrong sender, a
                     replay, a wrong key, a key file others may read) each refused
Station keeping passes when, over [20, 40] s, the hull stays within HOLD_POSITION_M of where it
started and its attitude within HOLD_ATTITUDE_RAD of the start (roll, pitch 0; yaw as started);
for scale, the current alone would carry a free vehicle about 4 m in 40 s.
"""

import json
import math
import os
import shutil
import subprocess
import sys
import time

import numpy as np

from uvms_coop import Run, channel_counts

HOLD_POSITION_M = 0.05
HOLD_ATTITUDE_RAD = 0.05
SETTLE_S = 20.0

SRC, BUILD, TMP, CASE, PORT = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5]
URL = "udpm://239.255.76.67:%s?ttl=0" % PORT
failures = []


def check(ok, text):
    print(("ok   " if ok else "FAIL ") + text, flush=True)
    if not ok:
        failures.append(text)


def run(cmd, **kw):
    print("$ " + " ".join(cmd), flush=True)
    return subprocess.run(cmd, text=True, capture_output=True, **kw)


def scenario(config, out, *extra):
    if os.path.exists(out):
        shutil.rmtree(out)
    return run([os.path.join(SRC, "scripts/run_scenario.sh"), config, "--out", out,
                "--lcm-url", URL, "--build-dir", BUILD, "--no-video", "--no-plots", *extra])


def check_station_keeping(out, who):
    r = Run(out)
    truth = r.series("SIM_TRUTH")
    t = truth["utime"] * 1e-6
    p = truth["vehicle_position"][:, 0, :]
    rpy = truth["vehicle_rpy"][:, 0, :]
    start = r.config["vehicles"][0]
    p0 = np.array(start["position_m"])
    yaw0 = start.get("heading_rad", 0.0)
    late = t >= SETTLE_S
    check(t[-1] >= 39.9, "%s: the run lasted 40 s of simulation (%.2f s)" % (who, t[-1]))
    dp = float(np.max(np.linalg.norm(p[late] - p0, axis=1)))
    att = np.abs(np.column_stack([rpy[late, 0], rpy[late, 1],
                                  np.remainder(rpy[late, 2] - yaw0 + math.pi, 2 * math.pi) - math.pi]))
    check(dp <= HOLD_POSITION_M, "%s: max distance from the start over [%.0f, 40] s %.4f m <= %.2f m"
          % (who, SETTLE_S, dp, HOLD_POSITION_M))
    check(float(att.max()) <= HOLD_ATTITUDE_RAD,
          "%s: max attitude error over [%.0f, 40] s %.4f rad <= %.2f rad"
          % (who, SETTLE_S, float(att.max()), HOLD_ATTITUDE_RAD))
    answers = [m for m in r.messages("UVMS0_CMD") if m.tick >= 0]  # the hellos have tick -1
    ticks = sorted({m.tick for m in answers})
    check(ticks == list(range(400)), "%s: a command for each of the 400 ticks (%d distinct)"
          % (who, len(ticks)))
    thrust = max(abs(x) for m in answers for x in m.thrust)
    check(thrust > 0.5, "%s: the thrusters were used (max |thrust| %.2f N)" % (who, thrust))
    return p, rpy


def case_python_controller():
    out = os.path.join(TMP, "run")
    ctrl = os.path.join(SRC, "examples/python_controller/station_keeper.py")
    res = scenario(os.path.join(SRC, "examples/station_keeping.yaml"), out,
                   "--controller", "UVMS0=" + ctrl)
    check(res.returncode == 0, "run_scenario.sh with the Python controller exits 0 (%d): %s"
          % (res.returncode, res.stderr[-2000:]))
    if res.returncode != 0:
        return
    log = open(os.path.join(out, "logs/UVMS0.log")).read()
    check("400 ticks stepped" in log, "the Python controller stepped 400 ticks: " + log.strip()[-200:])
    check_station_keeping(out, "Python controller")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    check(summary["controlled"].startswith("UVMS0 hull"),
          "summary.json reports the hull of a vehicle without UVMS0_CTRL: " + summary["controlled"])


def case_cpp_controller():
    prefix = os.path.join(TMP, "prefix")
    example_build = os.path.join(TMP, "example_build")
    for d in (prefix, example_build):
        shutil.rmtree(d, ignore_errors=True)
    res = run(["cmake", "--install", BUILD, "--prefix", prefix])
    check(res.returncode == 0, "cmake --install exits 0: " + res.stderr[-1000:])
    for f in ("lib/cmake/uvms_coop/uvms_coopConfig.cmake", "lib/libuvms_bus.a",
              "include/uvms/bus/lockstep.h", "include/uvms/actuator_cmd_t.hpp", "bin/uvms_plant",
              "bin/uvms_ctrl", "share/uvms_coop/lcmtypes/truth_t.lcm",
              "share/uvms_coop/python/uvms/truth_t.py", "share/uvms_coop/python/uvms_coop/run.py"):
        check(os.path.exists(os.path.join(prefix, f)), "installed: " + f)
    # Configured from a copy outside the source tree, so that nothing can reach the sources.
    example_src = os.path.join(TMP, "example_src")
    shutil.rmtree(example_src, ignore_errors=True)
    shutil.copytree(os.path.join(SRC, "examples/cpp_controller"), example_src)
    res = run(["cmake", "-S", example_src, "-B", example_build, "-G", "Ninja",
               "-DCMAKE_PREFIX_PATH=" + prefix])
    check(res.returncode == 0, "the example configures with find_package(uvms_coop): "
          + (res.stdout + res.stderr)[-2000:])
    if res.returncode != 0:
        return
    res = run(["cmake", "--build", example_build])
    check(res.returncode == 0, "the example builds: " + (res.stdout + res.stderr)[-2000:])
    exe = os.path.join(example_build, "uvms_station_keeper")
    if res.returncode != 0 or not os.path.exists(exe):
        return
    with open(os.path.join(example_build, "CMakeCache.txt")) as f:
        cache = f.read()
    outside = cache.replace(TMP, "<TMP>")
    check(SRC not in outside and BUILD not in outside,
          "the example's build refers to no path of the source or build tree (only the prefix)")
    out = os.path.join(TMP, "run")
    res = scenario(os.path.join(SRC, "examples/station_keeping.yaml"), out,
                   "--controller", "UVMS0=" + exe)
    check(res.returncode == 0, "run_scenario.sh with the C++ controller exits 0 (%d): %s"
          % (res.returncode, res.stderr[-2000:]))
    if res.returncode == 0:
        check_station_keeping(out, "C++ controller")


def short_paper_run(out):
    res = scenario(os.path.join(SRC, "config/scenarios/paper_4uvms.yaml"), out, "--duration", "8")
    check(res.returncode == 0, "a short paper_4uvms run exits 0: " + res.stderr[-2000:])
    return res.returncode == 0


def read_csv_last(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        last = None
        n = 0
        for line in f:
            last = line
            n += 1
    return header, last.strip().split(","), n


def case_reader():
    out = os.path.join(TMP, "run")
    if not short_paper_run(out):
        return
    r = Run(out)
    p, rpy = r.final_object_pose()
    header, row, n = read_csv_last(os.path.join(out, "csv/SIM_TRUTH.csv"))
    col = {h: i for i, h in enumerate(header)}
    p_csv = np.array([float(row[col["object_position_%d" % i]]) for i in range(3)])
    rpy_csv = np.array([float(row[col["object_rpy_%d" % i]]) for i in range(3)])
    truth = r.series("SIM_TRUTH")
    check(len(truth["utime"]) == n, "SIM_TRUTH: %d messages read, %d CSV rows" % (len(truth["utime"]), n))
    # The CSV has 17 significant digits: a double read back exactly.
    check(np.array_equal(p, p_csv) and np.array_equal(rpy, rpy_csv),
          "final object pose: reader %s %s, CSV %s %s (equal to the last bit)"
          % (p.tolist(), rpy.tolist(), p_csv.tolist(), rpy_csv.tolist()))
    check(abs(p[0]) > 0.05, "the object moved in 8 s (x %.3f m), so the pose says something" % p[0])
    check(truth["vehicle_position"].shape == (n, 4, 3),
          "vehicle_position as an (n, 4, 3) array: %s" % (truth["vehicle_position"].shape,))
    counts = r.channels()
    for ch in ("SIM_TICK", "UVMS1_CTRL", "UVMS0_NAV", "SIM_TRUTH"):
        check(counts.get(ch, 0) > 0, "channel %s read (%d messages)" % (ch, counts.get(ch, 0)))
    check(r.summary is not None and r.truth is not None and r.belief is not None,
          "summary.json, truth.json, belief.json loaded")
    # The worked example of docs/PLUGIN.md on the same run.
    res = run([sys.executable, os.path.join(SRC, "examples/read_run.py"), out])
    want = "object %.3f m from the goal" % float(np.linalg.norm(
        p - np.array(r.config["vehicles"][0]["mission"]["goal_position_m"])))
    check(res.returncode == 0 and want in res.stdout and "UVMS3: worst |e|/rho" in res.stdout,
          "examples/read_run.py prints the final distance to the goal (%s): %s"
          % (want, (res.stdout + res.stderr).strip()[-400:]))


def rpy_from_quat(x, y, z, w):
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def case_mcap():
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    out = os.path.join(TMP, "run")
    if not short_paper_run(out):
        return
    mcap_path = os.path.join(out, "run.mcap")
    res = run([os.path.join(SRC, "tools/uvms_log2mcap"), os.path.join(out, "run.lcm"), mcap_path],
              env=dict(os.environ, UVMS_BUILD_DIR=BUILD))
    check(res.returncode == 0, "uvms_log2mcap exits 0: " + res.stderr[-1500:])
    check("100%" in res.stderr, "uvms_log2mcap shows its progress (plain lines off a terminal)")
    if res.returncode != 0:
        return
    lcm_counts = channel_counts(os.path.join(out, "run.lcm"))
    mcap_counts = {}
    tf_poses = []
    scene_ids = set()
    last_truth_json = None
    with open(mcap_path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        schemas = {c.topic: reader.get_summary().schemas[c.schema_id].name
                   for c in reader.get_summary().channels.values()}
        for _schema, channel, message in reader.iter_messages():
            mcap_counts[channel.topic] = mcap_counts.get(channel.topic, 0) + 1
            if channel.topic == "/SIM_TRUTH":
                last_truth_json = json.loads(message.data)
        f.seek(0)
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _schema, channel, message, decoded in reader.iter_decoded_messages(topics=["/tf", "/scene"]):
            if channel.topic == "/tf":
                for tf in decoded.transforms:
                    if tf.child_frame_id == "object":
                        q = tf.rotation
                        tf_poses.append((message.log_time, [tf.translation.x, tf.translation.y,
                                                            tf.translation.z],
                                         rpy_from_quat(q.x, q.y, q.z, q.w)))
            elif channel.topic == "/scene":
                scene_ids.update(e.id for e in decoded.entities)
    check(schemas.get("/tf") == "foxglove.FrameTransforms" and
          schemas.get("/scene") == "foxglove.SceneUpdate",
          "Foxglove well-known schemas on /tf and /scene: %s %s" % (schemas.get("/tf"), schemas.get("/scene")))
    for ch, n in sorted(lcm_counts.items()):
        check(mcap_counts.get("/" + ch) == n, "/%s: %s messages in the MCAP, %d in run.lcm"
              % (ch, mcap_counts.get("/" + ch), n))
    truth = Run(out).series("SIM_TRUTH")
    check(len(tf_poses) == len(truth["utime"]), "/tf: an object transform per SIM_TRUTH (%d, %d)"
          % (len(tf_poses), len(truth["utime"])))
    worst_p = worst_a = 0.0
    for k in (0, len(tf_poses) // 2, len(tf_poses) - 1):
        t_ns, p, rpy = tf_poses[k]
        check(t_ns == int(truth["utime"][k]) * 1000, "/tf[%d] log time %d ns = SIM_TRUTH utime" % (k, t_ns))
        worst_p = max(worst_p, float(np.max(np.abs(np.array(p) - truth["object_position"][k]))))
        worst_a = max(worst_a, float(np.max(np.abs(np.array(rpy) - truth["object_rpy"][k]))))
    check(worst_p < 1e-12 and worst_a < 1e-9,
          "object pose in /tf vs SIM_TRUTH: position %.2e m, rpy %.2e rad (first, middle, last)"
          % (worst_p, worst_a))
    check(last_truth_json is not None and
          last_truth_json["object_position"] == truth["object_position"][-1].tolist(),
          "/SIM_TRUTH (JSON) last object_position equals SIM_TRUTH's: %s"
          % (last_truth_json or {}).get("object_position"))
    want = {"hull/UVMS0", "hull/UVMS3", "object", "obstacles", "goal", "arm/UVMS2"}
    check(want <= scene_ids, "/scene entities include %s: %s" % (sorted(want), sorted(scene_ids)))

    # Onboard navigation: the raw sensor channels too (dvl_t and usbl_t carry boolean arrays).
    out = os.path.join(TMP, "onboard")
    res = scenario(os.path.join(SRC, "config/scenarios/team_2uvms_onboard.yaml"), out, "--duration", "3")
    check(res.returncode == 0, "a short team_2uvms_onboard run exits 0: " + res.stderr[-2000:])
    if res.returncode != 0:
        return
    mcap_path = os.path.join(out, "run.mcap")
    res = run([os.path.join(SRC, "tools/uvms_log2mcap"), os.path.join(out, "run.lcm"), mcap_path],
              env=dict(os.environ, UVMS_BUILD_DIR=BUILD))
    check(res.returncode == 0, "uvms_log2mcap of the onboard run exits 0: " + res.stderr[-1500:])
    if res.returncode != 0:
        return
    lcm_counts = channel_counts(os.path.join(out, "run.lcm"))
    mcap_counts, dvl_json = {}, []
    with open(mcap_path, "rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages():
            mcap_counts[channel.topic] = mcap_counts.get(channel.topic, 0) + 1
            if channel.topic == "/UVMS1_DVL":
                dvl_json.append(json.loads(message.data))
    raw = [ch for ch in lcm_counts if ch.endswith(("_IMU", "_DVL", "_DEPTH", "_AHRS", "_USBL"))]
    check(len(raw) == 10, "the onboard log has 5 raw channels per vehicle: %s" % sorted(raw))
    for ch, n in sorted(lcm_counts.items()):
        check(mcap_counts.get("/" + ch) == n, "onboard: /%s: %s messages in the MCAP, %d in run.lcm"
              % (ch, mcap_counts.get("/" + ch), n))
    dvl = Run(out).messages("UVMS1_DVL")
    check(len(dvl) == len(dvl_json) > 0 and
          all(m.beam_valid == j["beam_valid"] and all(isinstance(b, bool) for b in m.beam_valid)
              for m, j in zip(dvl, dvl_json)),
          "UVMS1_DVL beam_valid: lists of booleans, the same in the reader and the MCAP (%d messages)"
          % len(dvl))


def case_bad_controller():
    out = os.path.join(TMP, "run")
    config = os.path.join(SRC, "examples/station_keeping.yaml")
    res = scenario(config, out, "--controller", "UVMS7=/bin/true")
    check(res.returncode == 2 and "no vehicle UVMS7" in res.stderr,
          "--controller for a missing vehicle: exit 2 naming it (%d): %s" % (res.returncode, res.stderr.strip()))
    res = scenario(config, out, "--controller", "UVMS0=/nonexistent/ctrl")
    check(res.returncode == 2 and "/nonexistent/ctrl" in res.stderr,
          "--controller with a missing program: exit 2 naming it (%d)" % res.returncode)
    # A controller that dies at once: the plant gets no hello and the run fails naming it.
    crash = os.path.join(TMP, "crash.sh")
    with open(crash, "w") as f:
        f.write("#!/bin/sh\necho 'crash.sh: giving up' >&2\nexit 7\n")
    os.chmod(crash, 0o755)
    env_timeout = os.path.join(TMP, "short_hello.yaml")
    with open(env_timeout, "w") as f:
        f.write("include: [%s]\nsim: {lockstep: {hello_timeout_s: 3.0}}\n" % config)
    t0 = time.monotonic()
    res = scenario(env_timeout, out, "--controller", "UVMS0=" + crash)
    check(res.returncode != 0 and "crash.sh (--controller) --vehicle UVMS0" in res.stderr
          and "exited with code 7" in res.stderr,
          "a dying controller: non-zero exit (%d), named with its exit code: %s"
          % (res.returncode, res.stderr.strip()[-600:]))
    check(time.monotonic() - t0 < 60, "and the run ended within 60 s (%.1f s)" % (time.monotonic() - t0))
    pids = [int(line.split()[0]) for line in open(os.path.join(out, "pids.txt")) if line.strip()]
    alive = [p for p in pids if os.path.exists("/proc/%d" % p)
             and open("/proc/%d/stat" % p).read().split()[2] != "Z"]
    check(not alive, "no process of the run is left (%s)" % alive)


def bus_checks(text):
    """(accepted, dropped) of the last 'bus checks: accepted N, dropped M' line, or None."""
    import re
    found = re.findall(r"bus checks: accepted (\d+), dropped (\d+)", text)
    return tuple(int(x) for x in found[-1]) if found else None


def case_python_auth():
    from uvms_coop import auth
    from uvms_coop.log import open_log

    def raw_events(path):
        log = open_log(path)
        try:
            for event in log:
                yield event.channel, bytes(event.data)
        finally:
            log.close()
    # The checks of uvms_coop.auth on their own.
    key = bytes(range(32))
    plant = auth.BusAuth(key, "plant", first_seq=100)
    ctrl = auth.BusAuth(key, auth.ctrl_sender("UVMS0"), first_seq=5)
    wire = plant.sign("SIM_TICK", b"tick payload")
    ok, payload, sender = ctrl.verify("SIM_TICK", wire)
    check(ok and payload == b"tick payload" and sender == "plant", "auth: a signed tick is accepted")
    check(not ctrl.verify("SIM_TICK", wire)[0] and ctrl.verify("SIM_TICK", wire)[1] == "replay",
          "auth: the same tick again is a replay")
    flipped = bytearray(plant.sign("SIM_TICK", b"tick payload"))
    flipped[3] ^= 0x10
    check(ctrl.verify("SIM_TICK", bytes(flipped))[1] == "bad_mac", "auth: a flipped payload bit is a bad MAC")
    check(ctrl.verify("SIM_TICK", ctrl.sign("SIM_TICK", b"x"))[1] == "wrong_sender",
          "auth: a tick signed by a controller is refused (wrong sender)")
    other = auth.BusAuth(bytes(32), "plant")
    check(ctrl.verify("SIM_TICK", other.sign("SIM_TICK", b"x"))[1] == "bad_mac",
          "auth: another key is a bad MAC")
    check(ctrl.verify("SIM_TICK", b"no trailer at all")[1] == "no_trailer", "auth: no trailer is refused")
    loose = os.path.join(TMP, "loose.key")
    with open(loose, "wb") as f:
        f.write(os.urandom(32))
    os.chmod(loose, 0o644)
    try:
        auth.read_bus_key_file(loose)
        check(False, "auth: a key file of mode 0644 is refused")
    except auth.BusKeyError as e:
        check("chmod 600" in str(e), "auth: a key file of mode 0644 is refused with the fix: %s" % e)
    # A whole run, authenticated and not.
    ctrl_py = os.path.join(SRC, "examples/python_controller/station_keeper.py")
    cfg = os.path.join(SRC, "examples/station_keeping.yaml")
    outs = {}
    for name, extra in (("signed", ["--bus-key", "new"]), ("plain", [])):
        out = os.path.join(TMP, name)
        res = scenario(cfg, out, "--controller", "UVMS0=" + ctrl_py, *extra)
        check(res.returncode == 0, "%s run with the Python controller exits 0 (%d): %s"
              % (name, res.returncode, res.stderr[-2000:]))
        if res.returncode != 0:
            return
        outs[name] = out
    clog = open(os.path.join(outs["signed"], "logs/UVMS0.log")).read()
    plog = open(os.path.join(outs["signed"], "logs/plant.log")).read()
    c, p = bus_checks(clog), bus_checks(plog)
    check(c is not None and c[1] == 0 and c[0] >= 4 * 400,
          "the Python controller accepted the plant's messages and dropped none: %s" % (c,))
    check(p is not None and p[1] == 0 and p[0] >= 400,
          "the plant accepted the Python controller's commands and dropped none: %s" % (p,))
    check("400 ticks stepped" in clog, "the authenticated Python controller stepped 400 ticks")
    cmds = [data for ch, data in raw_events(os.path.join(outs["signed"], "run.lcm"))
            if ch == "UVMS0_CMD"]
    signed = [auth.parse_trailer(d) for d in cmds]
    check(cmds and all(t is not None and t[0] == "ctrl:UVMS0" for t in signed),
          "every recorded UVMS0_CMD (%d) carries a trailer signed by ctrl:UVMS0" % len(cmds))

    def truth_payloads(out):
        rows = []
        for ch, data in raw_events(os.path.join(out, "run.lcm")):
            if ch == "SIM_TRUTH":
                t = auth.parse_trailer(data)
                rows.append(bytes(data[:t[2]]) if t else bytes(data))
        return rows
    a, b = truth_payloads(outs["signed"]), truth_payloads(outs["plain"])
    check(len(a) > 1000 and a == b, "SIM_TRUTH payloads of the authenticated run equal the plain "
          "run's (%d and %d messages)" % (len(a), len(b)))


CASES = {"python_controller": case_python_controller, "cpp_controller": case_cpp_controller,
         "reader": case_reader, "mcap": case_mcap, "bad_controller": case_bad_controller,
         "python_auth": case_python_auth}

if __name__ == "__main__":
    os.makedirs(TMP, exist_ok=True)
    CASES[CASE]()
    print("%d check(s) failed" % len(failures) if failures else "all checks passed")
    sys.exit(1 if failures else 0)
