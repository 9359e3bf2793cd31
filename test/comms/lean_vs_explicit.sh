#!/usr/bin/env bash
# Lean against explicit communication over the slowest modem (modem_200bps), the paper scenario
# at seed 1 (one of the seeds of docs/COMMS.md's table): the direction the table shows, with the
# margins taken from the table's measurements (docs/COMMS.md, "What the test asserts"):
#  - the squeeze: lean's internal-force rms <= SQUEEZE_RATIO x explicit's;
#  - the goal: lean's max error over the final 30 s <= explicit's + FINAL_MARGIN_M;
#  - the plan: lean's tracking rms <= TRACKING_RATIO x explicit's.
# Usage: lean_vs_explicit.sh SOURCE BUILD TMP
set -u
src="$1"; build="$2"; tmp="$3"
SQUEEZE_RATIO=0.66
FINAL_MARGIN_M=0.013
TRACKING_RATIO=2.0
rm -rf "$tmp"; mkdir -p "$tmp"
printf 'include: [%s]\nseed: 1\n' "$src/config/scenarios/paper_4uvms.yaml" > "$tmp/lean.yaml"
printf 'include: [%s]\nseed: 1\n' "$src/config/scenarios/paper_4uvms_explicit.yaml" > "$tmp/explicit.yaml"
for m in lean explicit; do
  "$src/scripts/run_scenario.sh" "$tmp/$m.yaml" --out "$tmp/$m" --log-only --build-dir "$build" \
    > "$tmp/$m.log" 2>&1 || { echo "FAIL: the $m run failed:"; tail -n 20 "$tmp/$m.log"; exit 1; }
  "$build/tools/uvms_log2csv" "$tmp/$m/run.lcm" "$tmp/$m/csv" > /dev/null 2>&1 &&
    /usr/bin/python3 "$src/tools/uvms_summary.py" --run "$tmp/$m" --config "$tmp/$m.yaml" --lcm-url none \
      --wall-time "$(cat "$tmp/$m/wall_time_s.txt")" > /dev/null 2>&1 ||
    { echo "FAIL: export of the $m run failed"; exit 1; }
  /usr/bin/python3 "$src/bench/comms_metrics.py" "$tmp/$m" > "$tmp/$m.json" || exit 1
  echo "$m: $(cat "$tmp/$m.json")"
done
/usr/bin/python3 - "$tmp/lean.json" "$tmp/explicit.json" "$SQUEEZE_RATIO" "$FINAL_MARGIN_M" "$TRACKING_RATIO" <<'PY'
import json, sys
lean, exp = (json.load(open(p)) for p in sys.argv[1:3])
sq, fm, tr = (float(x) for x in sys.argv[3:6])
fail = []
def claim(ok, text):
    print(("ok: " if ok else "FAIL: ") + text)
    if not ok:
        fail.append(text)
claim(exp["frames_sent"] > 0 and exp["leader_frame_share"] > 0.9,
      f"explicit: {exp['frames_sent']} frames sent, followers on a frame {100 * exp['leader_frame_share']:.0f} % of the ticks")
claim(lean["bytes_sent"] == 0, "lean sends nothing")
claim(lean["internal_force_rms_n"] <= sq * exp["internal_force_rms_n"],
      f"squeeze rms lean {lean['internal_force_rms_n']:.2f} N <= {sq} x explicit {exp['internal_force_rms_n']:.2f} N")
claim(lean["final30_max_m"] <= exp["final30_max_m"] + fm,
      f"final 30 s max error lean {lean['final30_max_m']:.4f} m <= explicit {exp['final30_max_m']:.4f} m + {fm} m")
claim(lean["tracking_rms_m"] <= tr * exp["tracking_rms_m"],
      f"tracking rms lean {lean['tracking_rms_m']:.4f} m <= {tr} x explicit {exp['tracking_rms_m']:.4f} m")
sys.exit(1 if fail else 0)
PY
