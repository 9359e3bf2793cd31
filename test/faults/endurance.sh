#!/usr/bin/env bash
# Endurance: one hour of simulated time of team_2uvms in lockstep, as fast as it goes, in the
# paper's current (the team carries the object to the goal in about 60 s, then holds it there
# against the current for the rest of the hour). Checks: no NaN or infinity in SIM_TRUTH or in
# any <V>_CMD / <V>_CTRL; the grasp constraint error below 1 mm in every SIM_TRUTH sample; no
# collision; the resident memory (VmRSS from /proc, sampled every 0.5 s of wall time) of the plant
# and of each controller grows less than 5% from early (20-30% of the run, after the warm-up)
# to late (the last 10%). Usage: endurance.sh SOURCE BUILD TMP
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
setup "$@"
start_run "$run" "$src/config/scenarios/team_2uvms.yaml" --duration 3600 --log-only
plant=$(pid_of "$run" uvms_plant) || exit 1
ctrl0=$(pid_of "$run" "uvms_ctrl --vehicle UVMS0") || exit 1
ctrl1=$(pid_of "$run" "uvms_ctrl --vehicle UVMS1") || exit 1
echo "wall_s plant_kB UVMS0_kB UVMS1_kB" > "$tmp/rss.txt"
t0=$(date +%s.%N)
rss() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null; }
while kill -0 "$plant" 2>/dev/null; do
  line="$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') $(rss "$plant") $(rss "$ctrl0") $(rss "$ctrl1")"
  [ "$(echo "$line" | wc -w)" -eq 4 ] && echo "$line" >> "$tmp/rss.txt"
  sleep 0.5
done
wait "$run_pid" || { echo "FAIL: the run failed:"; tail -n 20 "$run.log"; exit 1; }
grep -h 'finished' "$run/logs/plant.log"
"$build/tools/uvms_log2csv" "$run/run.lcm" "$run/csv" > "$tmp/log2csv.log" 2>&1 ||
  { echo "FAIL: uvms_log2csv failed:"; tail -n 5 "$tmp/log2csv.log"; exit 1; }
/usr/bin/python3 - "$run" "$tmp/rss.txt" "$here" <<'PY'
import csv, math, statistics, sys
run, rss_file, here = sys.argv[1:]
sys.path.insert(0, here)
from faults import t
fails = []
def rows(channel):
    return csv.DictReader(open('%s/csv/%s.csv' % (run, channel)))
def numeric(v):
    try:
        return float(v)
    except ValueError:
        return None  # a name
# No NaN or infinity anywhere; grasp error below 1 mm in every truth sample.
n_truth, max_grasp, t_end, max_err_hold = 0, 0.0, 0.0, 0.0
for x in rows('SIM_TRUTH'):
    n_truth += 1
    bad = [k for k, v in x.items() if numeric(v) is not None and not math.isfinite(numeric(v))]
    if bad and len(fails) < 5: fails.append('SIM_TRUTH at %s: non-finite %s' % (x['utime'], bad[:3]))
    max_grasp = max(max_grasp, float(x['max_grasp_error']))
    t_end = t(x)
    collisions = int(x['collision_count'])
print('SIM_TRUTH: %d samples to t = %.1f s; max grasp constraint error %.3e m; %d collisions'
      % (n_truth, t_end, max_grasp, collisions))
if t_end < 3600.0 - 0.1: fails.append('the run ended at %.1f s, not after one hour' % t_end)
if max_grasp >= 1e-3: fails.append('grasp constraint error %.3e m >= 1 mm' % max_grasp)
if collisions != 0: fails.append('%d collisions' % collisions)
for ch in ('UVMS0_CMD', 'UVMS1_CMD', 'UVMS0_CTRL', 'UVMS1_CTRL'):
    n = nonfinite = 0
    for x in rows(ch):
        n += 1
        nonfinite += sum(1 for v in x.values() if numeric(v) is not None and not math.isfinite(numeric(v)))
    print('%s: %d messages, %d non-finite values' % (ch, n, nonfinite))
    if nonfinite: fails.append('%s holds %d non-finite values' % (ch, nonfinite))
# Resident memory: early (20-30% of the samples, after the warm-up) vs late (last 10%).
samples = [list(map(float, l.split())) for l in open(rss_file).readlines()[1:]]
if len(samples) < 30:
    fails.append('only %d memory samples' % len(samples))
else:
    n = len(samples)
    early, late = samples[n * 2 // 10:n * 3 // 10], samples[n * 9 // 10:]
    for i, name in ((1, 'uvms_plant'), (2, 'uvms_ctrl UVMS0'), (3, 'uvms_ctrl UVMS1')):
        e = statistics.median(s[i] for s in early)
        l = statistics.median(s[i] for s in late)
        growth = l / e - 1.0
        print('%s: VmRSS %.0f kB early, %.0f kB late (%+.2f%%; %d samples over %.0f s wall, peak %.0f kB)'
              % (name, e, l, 100 * growth, n, samples[-1][0], max(s[i] for s in samples)))
        if growth >= 0.05: fails.append('%s grew %.1f%% (>= 5%%)' % (name, 100 * growth))
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
rc=$?
# An hour of log is about 160 MB and its CSVs 330 MB: keep them only when the test failed.
[ "$rc" -ne 0 ] || rm -rf "$run/run.lcm" "$run/csv"
exit "$rc"
