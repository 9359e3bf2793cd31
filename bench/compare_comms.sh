#!/usr/bin/env bash
# Lean against explicit communication (docs/COMMS.md): runs the paper scenario and the 8-UVMS
# team lean (the paper's; nothing is sent) and explicit (the leader broadcasts its planned
# trajectory over the acoustic channel, uvms_acomms) for each modem preset and extra loss
# rate, over several seeds, and writes the figures of every run (bench/comms_metrics.py) to
# OUT/results.jsonl, the table to OUT/table.md and the plot to OUT/compare_comms.png.
# Lean runs do not depend on the modem (nothing is sent), so they are run once per seed.
#
# Usage: bench/compare_comms.sh [--out DIR] [--build-dir DIR] [--scenarios "paper_4uvms team_8uvms"]
#          [--presets "4800bps 640bps 200bps"] [--losses "0 0.1 0.3"] [--seeds "1 2 3"]
#          [--duration S] [--fresh]
# Not a ctest: the full set is 2 scenarios x (1 + 3 x 3) x seeds runs.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="$root/build" out="$root/build/compare_comms"
scenarios="paper_4uvms team_8uvms" presets="4800bps 640bps 200bps" losses="0 0.1 0.3" seeds="1 2 3"
duration=() fresh=0
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    --scenarios) scenarios="$2"; shift 2 ;;
    --presets) presets="$2"; shift 2 ;;
    --losses) losses="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --duration) duration=(--duration "$2"); shift 2 ;;
    --fresh) fresh=1; shift ;;
    -h|--help) sed -n '2,/^set /p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "compare_comms.sh: error: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
mkdir -p "$out/configs" "$out/runs"
out="$(cd "$out" && pwd)"
results="$out/results.jsonl"
# Runs already in results.jsonl are kept (a call with more seeds adds to them); --fresh starts over.
[ "$fresh" -eq 1 ] && : > "$results"
touch "$results"

# run NAME YAML_TEXT META_JSON: one run, its figures appended to results.jsonl.
run() {
  local name="$1" yaml="$2" meta="$3"
  local cfg="$out/configs/$name.yaml" dir="$out/runs/$name"
  printf '%s\n' "$yaml" > "$cfg"
  if grep "\"run\": \"$name\"" "$results" 2>/dev/null | grep -qv '"error"'; then
    echo "compare_comms: $name: kept from an earlier call"; return
  fi
  grep -v "\"run\": \"$name\"" "$results" > "$results.tmp"; mv "$results.tmp" "$results"
  rm -rf "$dir"
  # Only the log, then the CSV export and the summary (no plots, no video: the figures only).
  if "$root/scripts/run_scenario.sh" "$cfg" --out "$dir" --log-only --build-dir "$build" "${duration[@]}" \
       > "$out/runs/$name.log" 2>&1 &&
     "$build/tools/uvms_log2csv" "$dir/run.lcm" "$dir/csv" >> "$out/runs/$name.log" 2>&1 &&
     /usr/bin/python3 "$root/tools/uvms_summary.py" --run "$dir" --config "$cfg" --lcm-url none \
       --wall-time "$(cat "$dir/wall_time_s.txt")" >> "$out/runs/$name.log" 2>&1; then
    local m
    m=$(/usr/bin/python3 "$here/comms_metrics.py" "$dir") || m='{"error": "metrics failed"}'
    # Only the figures are kept: the exports of a run are large.
    rm -rf "$dir/csv" "$dir/run.lcm" "$dir/plots"
    echo "{\"run\": \"$name\", $meta, \"m\": $m}" >> "$results"
    echo "compare_comms: $name: $m"
  else
    echo "{\"run\": \"$name\", $meta, \"m\": {\"error\": \"run failed\"}}" >> "$results"
    echo "compare_comms: $name: FAILED (see $out/runs/$name.log)" >&2
  fi
}

for sc in $scenarios; do
  base="$root/config/scenarios/$sc.yaml"
  for seed in $seeds; do
    run "${sc}_lean_s$seed" "include: [$base]
seed: $seed" "\"scenario\": \"$sc\", \"mode\": \"lean\", \"preset\": \"-\", \"loss\": 0, \"seed\": $seed"
    for preset in $presets; do
      for loss in $losses; do
        run "${sc}_explicit_${preset}_l${loss}_s$seed" "include: [$base, $root/config/params/modem_$preset.yaml]
seed: $seed
comms: {loss_rate: $loss}
controller: {communication: explicit}" \
          "\"scenario\": \"$sc\", \"mode\": \"explicit\", \"preset\": \"$preset\", \"loss\": $loss, \"seed\": $seed"
      done
    done
  done
done
/usr/bin/python3 "$here/comms_table.py" "$results" --table "$out/table.md" --plot "$out/compare_comms.png"
