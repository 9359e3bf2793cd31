#!/usr/bin/env bash
# run_scenario.sh itself killed with SIGKILL mid-run (team_2uvms, lockstep, exports on): no
# process it started is left running: the plant and the controllers end with the run, the
# logger stops with its parent (--stop-with-parent) and writes what it holds, the exports
# started with the run (uvms_log2csv --follow, uvms_summary.py, uvms_plots.py) notice that
# their parent is gone and end, and uvms_log2csv --follow leaves no partial CSV. The log
# recorded so far reads (uvms_log2csv).
# Usage: script_killed.sh SOURCE BUILD TMP
set -u
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
setup "$@"
start_run "$run" "$src/config/scenarios/team_2uvms.yaml" --duration 120
plant=$(pid_of "$run" uvms_plant) || exit 1
wait_for_log "$run" 300000 || exit 1
for name in uvms_log2csv uvms_plots.py uvms_summary.py; do pid_of "$run" "$name" > /dev/null || exit 1; done
kill -KILL "$run_pid"
echo "killed run_scenario.sh (pid $run_pid) with SIGKILL"
wait "$run_pid" 2>/dev/null
fail=0
# Every process of pids.txt gone within 30 s (the plant's 120 s run takes ~3 s in lockstep).
all_dead "$run" 30 || { fail=1; while read -r pid _; do kill -KILL "$pid" 2>/dev/null; done < "$run/pids.txt"; }
grep -h "stopped (the process that started it is gone)" "$run/logs/log2csv.log" | sed 's/^/  log2csv: /'
grep -q "stopped (the process that started it is gone)" "$run/logs/log2csv.log" ||
  { echo "FAIL: uvms_log2csv --follow does not say that its parent is gone:"; cat "$run/logs/log2csv.log"; fail=1; }
csvs=$(find "$run" -name '*.csv' 2>/dev/null | wc -l)
[ "$csvs" -eq 0 ] || { echo "FAIL: $csvs partial CSV file(s) left in $run"; fail=1; }
grep -h "events written" "$run/logs/logger.log" | sed 's/^/  logger: /'
grep -q "events written" "$run/logs/logger.log" ||
  { echo "FAIL: the logger did not stop and write its log:"; tail -n 3 "$run/logs/logger.log"; fail=1; }
"$build/tools/uvms_log2csv" "$run/run.lcm" "$tmp/csv" > "$tmp/log2csv.log" 2>&1 ||
  { echo "FAIL: uvms_log2csv cannot read the log:"; tail -n 5 "$tmp/log2csv.log"; fail=1; }
rows=$(($(wc -l < "$tmp/csv/SIM_TRUTH.csv") - 1))
echo "the log holds $rows SIM_TRUTH rows"
[ "$rows" -gt 0 ] || { echo "FAIL: no SIM_TRUTH in the log"; fail=1; }
[ "$fail" -eq 0 ] && echo "PASS"
exit "$fail"
