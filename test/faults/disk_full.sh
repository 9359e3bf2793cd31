#!/usr/bin/env bash
# Disk full while recording: run.lcm on a 2 MiB tmpfs (the run's directory is the tmpfs; its
# logs/ a link to the normal disk), team_2uvms in lockstep for 120 s (about 5.5 MB of log; the tmpfs fills at t = 44 s):
#   --on-log-error stop (default): uvms_logger's write fails (ENOSPC), it cuts the file back to
#     its last whole event, says so (SIM_EVENT LOG_WRITE_FAILED, stderr) and exits 6;
#     run_scenario.sh ends the run at once and exits 6 naming "disk full while recording
#     run.lcm"; the plant ended the run early;
#   --on-log-error continue: the same failure, the run goes on to its end without a log, exit 6.
# Both: run.lcm reads to its last byte (uvms_log2csv, and the framing of every event), and what
# it holds is intact: its SIM_TRUTH rows equal those of a clean run (same scenario, lockstep,
# byte for byte) at the same times, none missing up to the failure. Needs root (mount); without
# it prints SKIP and exits 77. The tmpfs is unmounted in a trap. LCM ports 17923-17925.
# Usage: disk_full.sh SOURCE BUILD TMP
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
setup "$@"
if [ "$(id -u)" -ne 0 ]; then echo "SKIP: mounting a tmpfs needs root"; exit 77; fi
cfg=$(scenario_with full team_2uvms "sim: {duration_s: 120.0}")
mounts=()
cleanup() { for m in "${mounts[@]}"; do umount "$m" 2>/dev/null || umount -l "$m"; done; }
trap cleanup EXIT
# small_run NAME: DIR on a fresh 2 MiB tmpfs, logs/ on the normal disk.
small_run() {
  mkdir -p "$tmp/$1" "$tmp/$1_logs"
  mount -t tmpfs -o size=2m tmpfs "$tmp/$1" || { echo "FAIL: cannot mount a tmpfs on $tmp/$1"; exit 1; }
  mounts+=("$tmp/$1")
  ln -s "$tmp/$1_logs" "$tmp/$1/logs"
}
start_run "$tmp/clean" "$cfg" --lcm-url "udpm://239.255.76.67:17923?ttl=0" --log-only
wait "$run_pid"; clean_rc=$?
[ "$clean_rc" -eq 0 ] || { echo "FAIL: the clean run exited $clean_rc"; tail -n 20 "$tmp/clean.log"; exit 1; }
"$build/tools/uvms_log2csv" "$tmp/clean/run.lcm" "$tmp/clean/csv" > /dev/null 2>&1 || { echo "FAIL: clean log unreadable"; exit 1; }
fail=0
port=17924
for policy in stop continue; do
  small_run "$policy"
  t0=$(date +%s.%N)
  start_run "$tmp/$policy" "$cfg" --lcm-url "udpm://239.255.76.67:$port?ttl=0" --log-only --on-log-error "$policy"
  wait "$run_pid"; rc=$?
  port=$((port + 1))
  echo "== --on-log-error $policy: run_scenario.sh exited $rc after $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s"
  grep -h '^run_scenario.sh: \|uvms_logger: error' "$tmp/$policy.log" | grep -v 'last lines' | sed 's/^/  /'
  all_dead "$tmp/$policy" || fail=1
  ls -l "$tmp/$policy/run.lcm" | sed 's/^/  /'
  "$build/tools/uvms_log2csv" "$tmp/$policy/run.lcm" "$tmp/${policy}_csv" > "$tmp/$policy.log2csv" 2>&1 ||
    { echo "FAIL: uvms_log2csv cannot read the truncated log:"; tail -n 5 "$tmp/$policy.log2csv"; fail=1; }
  /usr/bin/python3 - "$tmp" "$policy" "$rc" "$here" <<'PY' || fail=1
import csv, os, re, struct, sys
tmp, policy, rc, here = sys.argv[1:]
sys.path.insert(0, here)
from faults import log_events
fails = []
def check(ok, text):
    if not ok: fails.append(text)
text = open('%s/%s.log' % (tmp, policy)).read()
check(int(rc) == 6, 'run_scenario.sh exited %s, expected 6 (the log could not be written)' % rc)
check(re.search(r'run_scenario.sh: error: disk full while recording run.lcm: \S*run.lcm: write failed after \d+ bytes: No space left on device', text) is not None,
      'run_scenario.sh does not name the cause ("disk full while recording run.lcm: ...")')
logger = open('%s/%s_logs/logger.log' % (tmp, policy)).read()
path = '%s/%s/run.lcm' % (tmp, policy)
size = os.path.getsize(path)
events = log_events(path)
framed = sum(28 + len(ch) + len(p) for ch, w, p in events)
print('  run.lcm: %d bytes, %d whole events, %d bytes framed' % (size, len(events), framed))
check(framed == size, 'run.lcm has %d bytes after its last whole event' % (size - framed))
m = re.search(r'the log holds (\d+) whole events', logger)
check(m is not None and int(m.group(1)) == len(events), 'the logger says %s whole events, the file holds %d' % (m and m.group(1), len(events)))
rows = list(csv.DictReader(open('%s/%s_csv/SIM_TRUTH.csv' % (tmp, policy))))
clean = {r['utime']: r for r in csv.DictReader(open('%s/clean/csv/SIM_TRUTH.csv' % tmp))}
last = max(int(r['utime']) for r in rows)
expected = [u for u in clean if int(u) <= last]
same = sum(1 for r in rows if clean.get(r['utime']) == r)
print('  SIM_TRUTH: %d rows up to t = %.2f s, %d identical to the clean run, which has %d rows up to then'
      % (len(rows), last * 1e-6, same, len(expected)))
check(same == len(rows), '%d SIM_TRUTH rows differ from the clean run' % (len(rows) - same))
check(len(rows) == len(expected), '%d SIM_TRUTH rows up to the failure, the clean run has %d' % (len(rows), len(expected)))
check(20.0 < last * 1e-6 < 100.0, 'the log ends at t = %.2f s: the disk did not fill mid-run' % (last * 1e-6))
plant = open('%s/%s_logs/plant.log' % (tmp, policy)).read()
fin = re.search(r'uvms_plant: (finished|interrupted) at t = ([0-9.]+) s', plant)
check(fin is not None, 'no end line in plant.log')
if fin:
    t_end = float(fin.group(2))
    print('  the plant %s at t = %.1f s (%.1f s of simulated time after the last event logged)' % (fin.group(1), t_end, t_end - last * 1e-6))
    if policy == 'stop':
        check('ending the run: the log cannot be written' in text, 'run_scenario.sh did not end the run')
        check(fin.group(1) == "interrupted" and t_end < 100.0,
              'the plant went on to t = %.1f s after the log failed at %.1f s' % (t_end, last * 1e-6))
    else:
        check(fin.group(1) == "finished" and abs(t_end - 120.0) < 0.2, 'the run did not go on to its end (t = %.1f s)' % t_end)
        check('the run goes on without a log' in text, 'no warning that the run goes on without a log')
for f in fails: print('FAIL: ' + f)
sys.exit(1 if fails else 0)
PY
done
[ "$fail" -eq 0 ] && echo "PASS"
exit $fail
