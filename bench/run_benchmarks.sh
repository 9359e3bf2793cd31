#!/usr/bin/env bash
# The benchmarks of issue 7: builds what they need, then runs bench/run_benchmarks.py, which
# prints the table and writes bench/results.json (docs/PERFORMANCE.md explains each figure).
#
# Usage: bench/run_benchmarks.sh [--out DIR] [--build-dir DIR] [--json FILE] [--repeat N]
#                                [--teams 2,4,8,16]
#                                [--team-duration S] [--resolutions 0.2,0.1,0.05]
#                                [--skip stack,alone,teams,resolution,accuracy] [--affinity auto|shared|none]
# Takes about 8 minutes on the 2-core development machine. Not a test (ctest never runs it).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
args=("$@")
for ((i = 0; i < ${#args[@]}; ++i)); do
  [ "${args[$i]}" = "--build-dir" ] && build="${args[$((i + 1))]:-$build}"
  case "${args[$i]}" in -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
done
[ -d "$build" ] || { echo "run_benchmarks.sh: error: $build is not configured; see README.md (Build)" >&2; exit 2; }
cmake --build "$build" -j2 --target uvms_plant uvms_ctrl uvms_logger uvms_log2csv uvms_bench_plant >/dev/null
exec /usr/bin/python3 "$root/bench/run_benchmarks.py" --build-dir "$build" "$@"
