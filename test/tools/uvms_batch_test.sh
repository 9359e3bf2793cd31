#!/usr/bin/env bash
# tools/uvms_batch (run_scenario.sh --sched batch): the command runs with policy SCHED_BATCH (3)
# and, where the kernel has custom fair slices (/proc/PID/sched shows se.slice), the slice asked
# for; its exit code comes back unchanged; bad arguments exit 2 and a command that cannot be
# run 127, each with a message.
# Usage: uvms_batch_test.sh BUILD
set -u
batch="$1/tools/uvms_batch"
fails=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fails=$((fails + 1)); fi; }
policy=$("$batch" --slice-ms 20 cat /proc/self/stat 2>/dev/null | awk '{ print $41 }')
check "policy SCHED_BATCH (3): $policy" '[ "$policy" = 3 ]'
slice=$("$batch" --slice-ms 7.5 cat /proc/self/sched 2>/dev/null | awk '$1 == "se.slice" { print $3 }')
if [ -n "$slice" ]; then
  check "se.slice 7.5 ms: $slice ns" '[ "$slice" = 7500000 ]'
else
  echo "note: no se.slice in /proc/self/sched (a kernel before 6.12): the slice is not checked"
fi
"$batch" sh -c 'exit 7' 2>/dev/null; rc=$?
check "the command's exit code comes back (7): $rc" '[ "$rc" = 7 ]'
err=$("$batch" --slice-ms 0 true 2>&1); rc=$?
check "--slice-ms 0 refused with exit 2 and the range ($rc: $err)" '[ "$rc" = 2 ] && grep -q "0.1, 100" <<<"$err"'
err=$("$batch" 2>&1); rc=$?
check "no command: exit 2 ($rc)" '[ "$rc" = 2 ] && grep -q "no COMMAND" <<<"$err"'
err=$("$batch" /nonexistent/program 2>&1); rc=$?
check "a command that cannot be run: exit 127, named ($rc)" '[ "$rc" = 127 ] && grep -q "/nonexistent/program" <<<"$err"'
[ "$fails" -eq 0 ] || { echo "FAIL: $fails check(s)"; exit 1; }
echo PASS
