#!/usr/bin/env bash
# What the authenticated bus costs (issue 23; docs/SECURITY.md, docs/PERFORMANCE.md): the same
# lockstep run with and without --bus-key, in N interleaved pairs, the order alternating
# (off on, on off, off on, ...), so that a change in the machine's load hits both alike and a
# drift does not favour the one that runs first. For each pair it takes
#   wall: the plant's own wall time of the run ("finished at ... in X s wall": the lockstep
#         loop, every tick's round trip through every controller, start-up and exports excluded)
#   cpu:  CPU seconds of the plant and every controller (their end-of-run lines)
#   run:  run_scenario.sh's wall time of the whole run (DIR/wall_time_s.txt: the processes'
#         start-up, the hellos and the loop; the exports are left out by --log-only)
# and prints the ratio on/off of each pair and, over the pairs, the median, min and max.
# Not a test (ctest never runs it): timings on a shared machine are what they are.
#
# Usage: bench/auth_cost.sh [--pairs N] [--scenario NAME] [--duration S] [--build-dir DIR]
#                           [--out DIR] [--affinity shared|none|auto]
#   defaults: 7 pairs of paper_4uvms for 60 simulated seconds (600 ticks, about 2 s each)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build" pairs=7 scenario=paper_4uvms duration=60 out=/tmp/uvms_auth_cost affinity=auto
while [ $# -gt 0 ]; do
  case "$1" in
    --pairs) pairs="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --affinity) affinity="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "auth_cost.sh: error: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ "$pairs" -ge 5 ] || { echo "auth_cost.sh: error: --pairs must be at least 5" >&2; exit 2; }
cfg="$root/config/scenarios/$scenario.yaml"
[ -f "$cfg" ] || { echo "auth_cost.sh: error: no scenario $cfg" >&2; exit 2; }
rm -rf "$out"; mkdir -p "$out"
( umask 077 && head -c 32 /dev/urandom > "$out/bench.key" )
# figures RUN: "WALL CPU" of one run directory.
figures() {
  local wall cpu run
  wall=$(sed -n 's/.*finished at t = .* in \([0-9.e+-]*\) s wall.*/\1/p' "$1/logs/plant.log")
  cpu=$(cat "$1/logs/plant.log" "$1"/logs/UVMS*.log |
        sed -n 's/.*cpu \([0-9.e+-]*\) s.*/\1/p' | awk '{ s += $1 } END { printf "%.6f", s }')
  run=$(cat "$1/wall_time_s.txt")
  echo "$wall $cpu $run"
}
: > "$out/pairs.txt"
for i in $(seq 1 "$pairs"); do
  order="off on"; [ $((i % 2)) -eq 0 ] && order="on off"
  for mode in $order; do
    key=(); [ "$mode" = on ] && key=(--bus-key "$out/bench.key")
    "$root/scripts/run_scenario.sh" "$cfg" --out "$out/$mode$i" --duration "$duration" --log-only \
      --affinity "$affinity" --build-dir "$build" "${key[@]}" > "$out/$mode$i.log" 2>&1 ||
      { echo "auth_cost.sh: error: run $mode$i failed; see $out/$mode$i.log" >&2; exit 1; }
  done
  read -r w0 c0 r0 < <(figures "$out/off$i"); read -r w1 c1 r1 < <(figures "$out/on$i")
  echo "$i $w0 $w1 $c0 $c1 $r0 $r1" >> "$out/pairs.txt"
  awk -v i="$i" -v w0="$w0" -v w1="$w1" -v c0="$c0" -v c1="$c1" 'BEGIN {
    printf "pair %d: wall off %.3f s on %.3f s (x%.3f), cpu off %.3f s on %.3f s (x%.3f)\n",
           i, w0, w1, w1 / w0, c0, c1, c1 / c0 }'
done
/usr/bin/python3 - "$out/pairs.txt" "$scenario" "$duration" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1]) if l.strip()]
for name, a, b in (("wall", 1, 2), ("cpu", 3, 4), ("run", 5, 6)):
    r = [x[b] / x[a] for x in rows]
    print(f"{sys.argv[2]} {sys.argv[3]} s, {len(rows)} pairs: {name} on/off median {statistics.median(r):.3f}"
          f" (min {min(r):.3f}, max {max(r):.3f}); medians off {statistics.median(x[a] for x in rows):.3f} s,"
          f" on {statistics.median(x[b] for x in rows):.3f} s")
PY
