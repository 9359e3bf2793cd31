#!/usr/bin/env bash
# The table of docs/NAVIGATION.md: the paper scenario with each sensor grade on onboard
# navigation (and the plant's own white-noise <V>_NAV for reference), one lockstep run each.
# Usage: bench/nav_grades.sh [OUT_DIR] [SCENARIO] [SEED]   (default /tmp/uvms_nav_grades,
# paper_4uvms, the scenario's own seed); $GRADES: the grades (default "plant survey typical
# typical_adis16448 poor"; "plant" is the plant's own white-noise <V>_NAV).
# Prints per grade: navigation error (rms over the run and vehicles, truth vs <V>_NAV), the
# paper's claims (final 30 s object error in truth, the same less the leader's own error),
# collisions, team-ball clearance, max |e|/rho, and the internal squeeze force.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-/tmp/uvms_nav_grades}"; scenario="${2:-paper_4uvms}"; seed="${3:-}"
mkdir -p "$out"
for grade in ${GRADES:-plant survey typical typical_adis16448 poor}; do
  cfg="$out/$grade.yaml"
  if [ "$grade" = plant ]; then
    printf 'include: [%s/config/scenarios/%s.yaml]\n' "$root" "$scenario" > "$cfg"
  else
    printf 'include: [%s/config/scenarios/%s.yaml, %s/config/params/sensors_%s.yaml]\nsensors: {nav: {source: onboard}}\n' \
      "$root" "$scenario" "$root" "$grade" > "$cfg"
  fi
  [ -z "$seed" ] || printf 'seed: %s\n' "$seed" >> "$cfg"
  "$root/scripts/run_scenario.sh" "$cfg" --out "$out/$grade" --no-video > "$out/$grade.log" 2>&1 ||
    { echo "$grade: run failed (see $out/$grade.log)"; continue; }
  /usr/bin/python3 "$root/tools/uvms_claims.py" "$out/$grade" > "$out/$grade.claims" || true
  /usr/bin/python3 - "$out/$grade" "$grade" "$out/$grade.claims" <<'PY'
import json, sys, re
s = json.load(open(sys.argv[1] + '/summary.json')); claims = open(sys.argv[3]).read()
nav = s['navigation']['per_vehicle']
rms = max(v['position_error_rms_m'] for v in nav.values())
hdg = max(v['heading_error_rms_rad'] for v in nav.values())
m = re.search(r'final 30 s \(\d+ samples\): max ([0-9.]+) m / ([0-9.]+) rad', claims)
x = re.search(r'less that error: max (-?[0-9.]+) m / (-?[0-9.]+) rad', claims)
f = s['internal_force'] or {}
print('| %s | %.3f | %.4f | %s / %s | %s | %d | %.2f | %.2f | %.1f / %.1f | %s |' % (
    sys.argv[2], rms, hdg, m.group(1), m.group(2), ('%s / %s' % x.groups()) if x else '-',
    s['collisions'], s['min_obstacle_clearance_m']['team_ball'], s['max_estimation_error_ratio'],
    f.get('median_n', 0), f.get('p95_n', 0), 'FAIL' if 'FAIL' in claims else 'met'))
PY
done
