#!/usr/bin/env bash
# The vehicle disturbance observer, through the real processes: one free UVMS in a constant
# current of 0.2 m/s (W x) and 0.1 m/s (W y). The force it estimates (<V>_CTRL
# vehicle_disturbance, body x and y) must match the drag the plant applies beyond the
# still-water drag, computed from the true body velocity and the true current (SIM_TRUTH) with
# the vehicle's damping from the config: D(v) v - D(v_r) v_r, v_r = v - R_WB^T v_c.
# The estimate also carries the arm's net weight in water, a known force (departure 14), whose
# body x and y components (the vehicle tilts) are taken out before the comparison.
# Tolerance: 15% of |d| + 1 N (the arm links' drag, ~0.5 N, is not in the vehicle model).
# Also exercises `key: null` removing included keys. Usage: current_observer.sh SOURCE BUILD TMP
set -u
src="$1"; build="$2"; tmp="$3"
rm -rf "$tmp"; mkdir -p "$tmp"
cat > "$tmp/cfg.yaml" <<YAML
include: [$src/config/scenarios/single_vehicle.yaml]
name: current_observer_check
current: {model: constant, velocity_m_s: [0.2, 0.1, 0.0], amplitude_m_s: null, half_period_s: null, phase_rad: null}
YAML
"$src/scripts/run_scenario.sh" "$tmp/cfg.yaml" --out "$tmp/run" --duration 40 --no-video --build-dir "$build" \
  > "$tmp/run.log" 2>&1 || { echo "FAIL: run failed:"; tail -n 20 "$tmp/run.log"; exit 1; }
exec /usr/bin/python3 - "$tmp/run/csv" "$tmp/run/config.json" "$src/tools" <<'PY'
import csv, json, math, sys, bisect
sys.path.insert(0, sys.argv[3])
from uvms_summary import rot_rpy  # the summary's ZYX rotation
d, merged = sys.argv[1], sys.argv[2]
vm = json.load(open(merged))['vehicle_model']  # the run's merged config (run_scenario.sh)
Dl = [float(x) for x in vm['linear_damping'][:3]]
Dq = [float(x) for x in vm['quadratic_damping'][:3]]
cfg = json.load(open(merged))
am, water = cfg['arm_model'], cfg['water']
w_arm = (sum(am['link_mass_kg']) - water['density_kg_m3'] * sum(am['link_volume_m3'])) * water['gravity_m_s2']
truth = list(csv.DictReader(open(d + '/SIM_TRUTH.csv')))
ctrl = list(csv.DictReader(open(d + '/UVMS0_CTRL.csv')))
tt = [float(r['utime']) for r in truth]
worst, n = 0.0, 0
for c in ctrl:
    t = float(c['utime'])
    if t < 25e6: continue
    i = min(bisect.bisect_left(tt, t), len(tt) - 1)
    x = truth[i]
    Rw = rot_rpy([float(x['vehicle_rpy_0_%d' % j]) for j in range(3)])
    v = [float(x['vehicle_velocity_0_%d' % j]) for j in range(3)]
    vc = [float(x['current_velocity_%d' % j]) for j in range(3)]
    vcb = [sum(Rw[k][j] * vc[k] for k in range(3)) for j in range(3)]
    vr = [v[j] - vcb[j] for j in range(3)]
    dt = [(Dl[j] + Dq[j]*abs(v[j]))*v[j] - (Dl[j] + Dq[j]*abs(vr[j]))*vr[j] for j in range(2)]
    wb = [Rw[2][j] * w_arm for j in range(2)]  # R_WB^T (0, 0, w_arm), body x and y
    dh = [float(c['vehicle_disturbance_%d' % j]) - wb[j] for j in range(2)]
    err = math.hypot(dh[0] - dt[0], dh[1] - dt[1]); mag = math.hypot(*dt)
    worst = max(worst, err / (0.15 * mag + 1.0)); n += 1
    last = (t / 1e6, dt, dh)
if n < 100: print('FAIL: only %d controller samples after 25 s' % n); sys.exit(1)
print('t=%.1f s: true %.2f %.2f N, estimated %.2f %.2f N; worst error / (15%% |d| + 1 N) = %.2f over %d samples'
      % (last[0], last[1][0], last[1][1], last[2][0], last[2][1], worst, n))
sys.exit(0 if worst < 1.0 else 1)
PY
