#!/usr/bin/env bash
# The benchmarks: builds what they need, then runs bench/run_benchmarks.py (issue 7's absolute
# figures) or, with --baseline, bench/ab_bench.py (issue 22: this tree against a baseline commit,
# interleaved pairs, each figure as a ratio with its spread); both print a table and write
# bench/results.json (docs/PERFORMANCE.md explains each figure).
#
# Usage: bench/run_benchmarks.sh [--out DIR] [--build-dir DIR] [--json FILE] [--repeat N]
#                                [--teams 2,4,8,16]
#                                [--team-duration S] [--resolutions 0.2,0.1,0.05]
#                                [--skip stack,alone,teams,resolution,accuracy] [--affinity auto|shared|none]
#        bench/run_benchmarks.sh --baseline REV [--baseline-build DIR] [--pairs N] [--quick]
#                                [--out DIR] [--build-dir DIR] [--json FILE] [--team-duration S]
#                                [--video-from S --video-to S] [--campaign-runs N]
#                                [--skip paper,team16,team8,onboard,video,accuracy,campaign]
# --baseline REV: REV (e.g. e48e131) is checked out with `git worktree add --detach` in
# /tmp/uvms_baseline_REV and built there (Release) unless --baseline-build DIR names a build of
# it already (its source tree is read from DIR/CMakeCache.txt). --quick: 3 pairs, shorter runs.
# Not a test (ctest never runs it).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
baseline="" baseline_build=""
args=() pass=()
while [ $# -gt 0 ]; do
  case "$1" in
    --baseline) baseline="${2:?--baseline needs a revision}"; shift 2 ;;
    --baseline-build) baseline_build="${2:?--baseline-build needs a directory}"; shift 2 ;;
    --build-dir) build="$2"; args+=("$1" "$2"); shift 2 ;;
    -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$1"); shift ;;
  esac
done
[ -d "$build" ] || { echo "run_benchmarks.sh: error: $build is not configured; see README.md (Build)" >&2; exit 2; }
targets=(uvms_plant uvms_ctrl uvms_logger uvms_log2csv)
if [ -z "$baseline" ]; then
  cmake --build "$build" -j2 --target "${targets[@]}" uvms_bench_plant >/dev/null
  exec /usr/bin/python3 "$root/bench/run_benchmarks.py" "${args[@]}"
fi
cmake --build "$build" -j2 --target "${targets[@]}" uvms_nav uvms_render >/dev/null
rev=$(git -C "$root" rev-parse --verify --quiet "$baseline^{commit}") ||
  { echo "run_benchmarks.sh: error: --baseline $baseline is no commit of $root" >&2; exit 2; }
if [ -n "$baseline_build" ]; then
  [ -f "$baseline_build/CMakeCache.txt" ] ||
    { echo "run_benchmarks.sh: error: --baseline-build $baseline_build: no CMakeCache.txt (not a build directory)" >&2; exit 2; }
  base_root=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$baseline_build/CMakeCache.txt")
  have=$(git -C "$base_root" rev-parse HEAD 2>/dev/null || echo none)
  [ "$have" = "$rev" ] ||
    { echo "run_benchmarks.sh: error: --baseline-build $baseline_build is a build of $base_root at $have, not of $baseline ($rev)" >&2; exit 2; }
else
  base_root="/tmp/uvms_baseline_${rev:0:12}"
  baseline_build="$base_root/build"
  if [ ! -d "$base_root" ]; then
    echo "run_benchmarks.sh: checking out $baseline in $base_root" >&2
    git -C "$root" worktree add --detach "$base_root" "$rev" >/dev/null
  fi
  [ -f "$baseline_build/CMakeCache.txt" ] ||
    cmake -S "$base_root" -B "$baseline_build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
echo "run_benchmarks.sh: building the baseline's binaries in $baseline_build" >&2
cmake --build "$baseline_build" -j2 --target "${targets[@]}" uvms_render >/dev/null
exec /usr/bin/python3 "$root/bench/ab_bench.py" --baseline-root "$base_root" --baseline-build "$baseline_build" \
  --baseline-rev "$baseline" "${args[@]}"
