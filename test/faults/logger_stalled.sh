#!/usr/bin/env bash
# A logger that gets no core for a while (here: SIGSTOP for 1.5 s of wall time, 2 s of
# simulated time into the paper scenario in lockstep): the plant does not wait for the logger
# as it waits for the controllers, so before the receiver wait the logger's socket overflowed
# and run.lcm silently missed tens of seconds of the run.
#   default (--receiver-wait on): the plant waits before its ticks while the logger's socket
#     holds a quarter of its buffer (plant.log: "waited ... for a receiver"); run_scenario.sh
#     exits 0 and SIM_TRUTH has every sample of the 240 s, no gap;
#   control (--receiver-wait off): the kernel drops datagrams for the logger, uvms_logger counts
#     them (its socket's drops in /proc/net/udp) and exits 7, run_scenario.sh says "run.lcm
#     misses messages" and exits 8, and SIM_TRUTH has a gap (the check can fail).
# LCM ports 17930, 17931.
# Usage: logger_stalled.sh SOURCE BUILD TMP
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
setup "$@"
cfg="$src/config/scenarios/paper_4uvms.yaml"
fail=0
port=17930
for mode in on off; do
  start_run "$tmp/$mode" "$cfg" --lcm-url "udpm://239.255.76.67:$port?ttl=0" --log-only --receiver-wait "$mode"
  port=$((port + 1))
  logger=$(pid_of "$tmp/$mode" uvms_logger) || { fail=1; continue; }
  wait_for_text "$tmp/$mode/logs/plant.log" "waiting for controllers" || { fail=1; continue; }
  wait_for_log "$tmp/$mode" 100000 || { fail=1; continue; }
  kill -STOP "$logger"; sleep 1.5; kill -CONT "$logger"
  wait "$run_pid"; rc=$?
  echo "== --receiver-wait $mode: run_scenario.sh exited $rc"
  grep -h 'waited\|misses messages' "$tmp/$mode/logs/plant.log" "$tmp/$mode.log" | sed 's/^/  /'
  all_dead "$tmp/$mode" || fail=1
  "$build/tools/uvms_log2csv" "$tmp/$mode/run.lcm" "$tmp/${mode}_csv" > /dev/null 2>&1 ||
    { echo "FAIL: uvms_log2csv cannot read run.lcm"; fail=1; continue; }
  /usr/bin/python3 - "$tmp" "$mode" "$rc" <<'PY' || fail=1
import csv, sys
tmp, mode, rc = sys.argv[1], sys.argv[2], int(sys.argv[3])
with open(f"{tmp}/{mode}_csv/SIM_TRUTH.csv") as f:
    t = [int(r["utime"]) for r in csv.DictReader(f)]
gaps = [(a, b) for a, b in zip(t, t[1:]) if b - a > 50000]  # truth at 30 Hz: 33 ms apart
missing = sum((b - a) // 33333 - 1 for a, b in gaps)
print(f"  SIM_TRUTH: {len(t)} samples, 0 .. {t[-1] / 1e6:.1f} s, {len(gaps)} gap(s), about {missing} sample(s) missing")
plant = open(f"{tmp}/{mode}/logs/plant.log").read()
out = open(f"{tmp}/{mode}.log").read()
fails = []
if mode == "on":
    if rc != 0: fails.append(f"run_scenario.sh exited {rc}, expected 0")
    if gaps: fails.append(f"SIM_TRUTH has {len(gaps)} gap(s) (first {gaps[0][0] / 1e6:.2f} .. {gaps[0][1] / 1e6:.2f} s)")
    if abs(t[-1] - 240e6) > 40000: fails.append(f"SIM_TRUTH ends at {t[-1] / 1e6} s, not 240 s")
    if "for a receiver on this host that fell behind" not in plant: fails.append("the plant did not say that it waited")
else:
    if rc != 8: fails.append(f"run_scenario.sh exited {rc}, expected 8 (the log misses messages)")
    if "run.lcm misses messages: the kernel dropped" not in out: fails.append("run_scenario.sh did not say that run.lcm misses messages")
    if not gaps: fails.append("no gap in SIM_TRUTH without the wait: the stall did not stress the logger, the test proves nothing")
for x in fails: print("FAIL:", x)
sys.exit(1 if fails else 0)
PY
done
[ "$fail" -eq 0 ] && echo "PASS: a stalled logger loses nothing while the plant waits for it; without the wait the loss is found and named"
exit "$fail"
