#!/usr/bin/env bash
# Explicit communication through the real processes (uvms_acomms between the modems), the paper
# scenario with the 4800 bps preset and an outage of the channel from 20 s to 35 s:
#  1. the followers steer by the leader's frames before the outage (desired_source
#     DESIRED_LEADER_FRAME, x_desired within 5 mm of the leader's plan), by their estimators
#     once the last frame is older than max_age_s (2 s), and by the leader's frames again after
#     the outage;
#  2. every delivered frame's arrival_utime - send_utime is the range between the two modems at
#     the send time (SIM_MODEM_GEOMETRY) over c plus the frame's airtime, to within one physics
#     step (and in fact to 2 us, the rounding of the two terms).
# Usage: explicit_fallback.sh SOURCE BUILD TMP
set -u
src="$1"; build="$2"; tmp="$3"
rm -rf "$tmp"; mkdir -p "$tmp"
cat > "$tmp/scenario.yaml" <<YAML
include: [$src/config/scenarios/paper_4uvms.yaml, $src/config/params/modem_4800bps.yaml]
name: explicit_fallback
comms: {outages_s: [[20.0, 35.0]]}
controller: {communication: explicit}
YAML
"$src/scripts/run_scenario.sh" "$tmp/scenario.yaml" --out "$tmp/run" --duration 50 --no-video \
  --build-dir "$build" > "$tmp/run.log" 2>&1 || { echo "FAIL: the run failed:"; tail -n 30 "$tmp/run.log"; exit 1; }
tail -n 1 "$tmp/run/logs/acomms.log"
/usr/bin/python3 - "$tmp/run" "$src" <<'PY'
import os, sys
import numpy as np
run, src = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(src, "tools"))
from uvms_summary import read_csv
csv = os.path.join(run, "csv")
fail = []
lead, _ = read_csv(os.path.join(csv, "UVMS0_CTRL.csv"))
lx = {int(u): np.array([lead[f"x_desired_{i}"][k] for i in range(3)])
      for k, u in enumerate(np.rint(lead["utime"]).astype(np.int64))}
for v in ("UVMS1", "UVMS2", "UVMS3"):
    c, n = read_csv(os.path.join(csv, f"{v}_CTRL.csv"))
    t = c["utime"] * 1e-6
    src_ = np.asarray(c["desired_source"])
    def share(a, b, want):
        m = (t >= a) & (t <= b)
        return float(np.mean(src_[m] == want)), int(np.sum(m))
    for (a, b, want, what) in ((1.0, 20.0, 2, "the leader's frames before the outage"),
                               (22.5, 35.0, 1, "its estimator during the outage"),
                               (36.0, 50.0, 2, "the leader's frames after the outage")):
        s, m = share(a, b, want)
        print(f"{v}: t in [{a}, {b}] s: {100 * s:.1f} % of {m} ticks on {what}")
        if s < 1.0:
            fail.append(f"{v}: only {100 * s:.1f} % of the ticks in [{a}, {b}] s on {what}")
    worst = 0.0
    for k, u in enumerate(np.rint(c["utime"]).astype(np.int64)):
        if src_[k] == 2 and int(u) in lx:
            x = np.array([c[f"x_desired_{i}"][k] for i in range(3)])
            worst = max(worst, float(np.linalg.norm(x - lx[int(u)])))
    print(f"{v}: on a frame, x_desired within {1000 * worst:.2f} mm of the leader's plan")
    if worst > 0.005:
        fail.append(f"{v}: x_desired {1000 * worst:.2f} mm from the leader's plan (> 5 mm)")
# Delays (plain csv: the frame columns are empty on rows with fewer frames).
import csv as csvmod
def rows(name):
    with open(os.path.join(csv, name), newline="") as f:
        return list(csvmod.DictReader(f))
gpos = {}
for r in rows("SIM_MODEM_GEOMETRY.csv"):
    gpos[int(r["utime"])] = np.array([[float(r[f"position_{m}_{i}"]) for i in range(3)] for m in range(4)])
c_sound = 1500.0
bits, header, overhead = 4800.0, 8, 0.08
checked, worst = 0, 0.0
for v in range(1, 4):
    seen = set()
    for r in rows(f"UVMS{v}_MODEM_RX.csv"):
        for i in range(int(r["num_frames"])):
            s = int(r[f"send_utime_{i}"]); a = int(r[f"arrival_utime_{i}"])
            if (s, a) in seen:
                continue
            seen.add((s, a))
            p = gpos[s]
            rng = np.linalg.norm(p[int(r[f"src_{i}"])] - p[v])
            expect = rng / c_sound + overhead + 8.0 * (header + int(r[f"frame_bytes_{i}"])) / bits
            worst = max(worst, abs((a - s) * 1e-6 - expect))
            checked += 1
print(f"delays: {checked} frames, |arrival - send - (range / c + airtime)| <= {worst * 1e6:.1f} us")
if checked < 300:
    fail.append(f"only {checked} frames delivered")
if worst > 0.005:
    fail.append(f"a delay is {worst * 1e3:.3f} ms off range / c + airtime (> one physics step, 5 ms)")
if fail:
    print("FAIL: " + "; ".join(fail))
    sys.exit(1)
print("PASS")
PY
