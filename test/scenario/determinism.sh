#!/usr/bin/env bash
# Two lockstep runs of one scenario (through the real processes on loopback) give identical
# SIM_TRUTH, value for value (%.17g CSV of every field).
# $UVMS_DETERMINISM_SCENARIO names the scenario (default team_2uvms); every <V>_NAV.csv of the
# two runs must be identical too (onboard navigation: uvms_nav's output), and so must every
# <V>_MODEM_RX.csv (acoustic communication: uvms_acomms's output), once the repeated rows of
# re-published messages (a lossy bus) are left out.
# Usage: determinism.sh SOURCE BUILD TMP [VAR=VALUE...]: the VAR=VALUE settings are the
# environment of the second run only (e.g. UVMS_BUS_DROP=0.05, a lossy bus: faults label); then
# every process of that run must report that it dropped datagrams.
set -u
src="$1"; build="$2"; tmp="$3"; shift 3
rm -rf "$tmp"; mkdir -p "$tmp"
cfg="$src/config/scenarios/${UVMS_DETERMINISM_SCENARIO:-team_2uvms}.yaml"
for r in a b; do
  settings=(); [ "$r" = a ] || settings=("$@")
  env "${settings[@]}" "$src/scripts/run_scenario.sh" "$cfg" --out "$tmp/$r" --duration 15 --no-video \
    --build-dir "$build" > "$tmp/$r.log" 2>&1 || { echo "FAIL: run $r failed:"; tail -n 20 "$tmp/$r.log"; exit 1; }
done
if [ $# -gt 0 ]; then
  echo "run b with $*:"
  grep -h 'lossy bus: dropped' "$tmp/b/logs/"*.log | sed 's/^/  /'
  # The processes on the bus: not the logger (it does not read the option), not the exports'
  # tools (uvms_log2csv and the Python ones, started with the run: they read files).
  procs=$(grep -c -v -E ' (uvms_logger|uvms_log2csv|uvms_plots\.py|uvms_summary\.py)$' "$tmp/b/pids.txt")
  lossy=$(grep -h 'lossy bus: dropped [1-9]' "$tmp/b/logs/"*.log | wc -l)
  [ "$lossy" -eq "$procs" ] || { echo "FAIL: $lossy of $procs processes report dropped datagrams"; exit 1; }
fi
a="$tmp/a/csv/SIM_TRUTH.csv"; b="$tmp/b/csv/SIM_TRUTH.csv"
[ -s "$a" ] && [ -s "$b" ] || { echo "FAIL: no SIM_TRUTH.csv"; exit 1; }
rows=$(($(wc -l < "$a") - 1))
[ "$rows" -ge 400 ] || { echo "FAIL: only $rows truth rows (expected 15 s x 30 Hz)"; exit 1; }
for nav in "$tmp/a/csv/"*_NAV.csv "$tmp/a/csv/"*_MODEM_RX.csv; do
  [ -e "$nav" ] || continue
  cmp -s <(awk '!seen[$0]++' "$nav") <(awk '!seen[$0]++' "$tmp/b/csv/$(basename "$nav")") ||
    { echo "FAIL: $(basename "$nav") differs between two runs of one config"; exit 1; }
  echo "identical $(basename "$nav"): $(($(wc -l < "$nav") - 1)) rows"
done
if cmp -s "$a" "$b"; then
  echo "identical SIM_TRUTH: $rows rows, $(head -1 "$a" | tr ',' '\n' | wc -l) columns"
else
  echo "FAIL: SIM_TRUTH differs between two runs of one config:"; diff "$a" "$b" | head -5; exit 1
fi
