#!/usr/bin/env bash
# A shipped campaign in full, then its report (docs/CAMPAIGNS.md): not part of ctest (the paper
# scenario's 35 runs of paper_currents take 5-10 min on 2 cores; ctest -L campaign runs 6 short ones).
# Usage: bench/run_campaign.sh [SPEC] [OUT_DIR] [-- uvms_campaign run options...]
#   SPEC: a file or a name of config/campaigns/ (default paper_currents); OUT_DIR default
#   out/campaigns/NAME. An OUT_DIR that holds the campaign already is resumed (--resume).
# Example: bench/run_campaign.sh team_size '' -- --workers 2
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
spec="${1:-paper_currents}"; [ $# -gt 0 ] && shift
out="${1:-}"; [ $# -gt 0 ] && shift
[ "${1:-}" = -- ] && shift
[ -f "$spec" ] || spec="$root/config/campaigns/$spec.yaml"
[ -f "$spec" ] || { echo "run_campaign.sh: error: no spec $spec" >&2; exit 2; }
name="$(basename "$spec" .yaml)"
out="${out:-$root/out/campaigns/$name}"
resume=(); [ -f "$out/campaign.json" ] && resume=(--resume)
t0=$(date +%s)
rc=0
"$root/tools/uvms_campaign" run "$spec" --out "$out" "${resume[@]}" "$@" || rc=$?
[ "$rc" -eq 0 ] || [ "$rc" -eq 1 ] || exit "$rc"
"$root/tools/uvms_campaign" report "$out"
echo "run_campaign.sh: $name in $(( $(date +%s) - t0 )) s: $out/results.csv, $out/report/report.md"
exit "$rc"
