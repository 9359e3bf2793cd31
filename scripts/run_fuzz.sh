#!/usr/bin/env bash
# Runs the fuzz targets of test/fuzz (libFuzzer + AddressSanitizer) for a bounded time each.
#
# Usage: scripts/run_fuzz.sh SECONDS [--out DIR] [--build-dir DIR]   each target for SECONDS
#        scripts/run_fuzz.sh --runs N [--out DIR] [--build-dir DIR]  each target for N inputs,
#                                                                     -seed=1: deterministic
# Configures and builds its own clang build (default build-fuzz/, -DUVMS_FUZZ=ON, -O1: only the
# libraries the targets need), writes the seed corpora (uvms_fuzz_seeds: the shipped scenarios
# merged, valid messages of every kind), runs uvms_fuzz_config and uvms_fuzz_messages on a fresh
# corpus in DIR (default /tmp/uvms_fuzz) and prints per target the executions, the corpus size
# and the coverage. Exit 0 when no target found anything; 1 with the crashing input kept in
# DIR/TARGET/ (reproduce: build-fuzz/test/fuzz/uvms_fuzz_TARGET FILE); 2 bad arguments.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="$root/build-fuzz" out="/tmp/uvms_fuzz" seconds="" runs=""
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) if [ -z "$seconds" ] && [[ "$1" =~ ^[0-9]+$ ]]; then seconds="$1"; shift; else
         echo "run_fuzz.sh: error: unexpected argument '$1' (give SECONDS or --runs N)" >&2; exit 2; fi ;;
  esac
done
if { [ -z "$seconds" ] && [ -z "$runs" ]; } || { [ -n "$seconds" ] && [ -n "$runs" ]; }; then
  echo "run_fuzz.sh: error: give exactly one of SECONDS and --runs N" >&2; exit 2
fi
[ -z "$runs" ] || [[ "$runs" =~ ^[0-9]+$ ]] || { echo "run_fuzz.sh: error: --runs expects a count" >&2; exit 2; }
command -v clang++ >/dev/null || { echo "run_fuzz.sh: error: clang++ not found (packages clang, libclang-rt-14-dev); run scripts/install_deps.sh" >&2; exit 2; }

mkdir -p "$(dirname "$out")"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_CXX_FLAGS="-O1 -gline-tables-only" -DUVMS_FUZZ=ON \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" > "$out.configure.log" 2>&1 ||
    { echo "run_fuzz.sh: error: configuring $build failed:" >&2; tail -n 20 "$out.configure.log" >&2; exit 1; }
fi
cmake --build "$build" -j2 --target uvms_fuzz_config uvms_fuzz_messages uvms_fuzz_seeds > "$out.build.log" 2>&1 ||
  { echo "run_fuzz.sh: error: building the fuzz targets failed:" >&2; tail -n 30 "$out.build.log" >&2; exit 1; }

rm -rf "$out"; mkdir -p "$out"
"$build/test/fuzz/uvms_fuzz_seeds" "$root" "$out/seeds" > /dev/null || exit 1
limit=(-max_total_time="$seconds")
[ -n "$runs" ] && limit=(-runs="$runs")
fail=0
for t in config messages; do
  mkdir -p "$out/$t/corpus"
  # -close_fd_mask=2: the targets' own stderr (rejection warnings, LCM decode errors) is noise
  # here; libFuzzer's report still goes to the log.
  "$build/test/fuzz/uvms_fuzz_$t" "${limit[@]}" -seed=1 -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -close_fd_mask=2 -artifact_prefix="$out/$t/" \
    "$out/$t/corpus" "$out/seeds/$t" > "$out/$t.log" 2>&1
  rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$out/$t.log" | grep -o '[0-9]*$')
  cov=$(grep -o 'cov: [0-9]*' "$out/$t.log" | tail -n 1 | grep -o '[0-9]*')
  corpus=$(find "$out/$t/corpus" -type f | wc -l)
  echo "uvms_fuzz_$t: exit $rc, ${execs:-?} executions, corpus $corpus inputs, coverage ${cov:-?} edges"
  if [ "$rc" -ne 0 ]; then
    fail=1
    echo "run_fuzz.sh: uvms_fuzz_$t found a problem; input(s): $(ls "$out/$t"/crash-* "$out/$t"/leak-* "$out/$t"/timeout-* "$out/$t"/oom-* 2>/dev/null | tr '\n' ' ')" >&2
    grep -m 5 -A 12 'ERROR\|==ERROR\|deadly signal' "$out/$t.log" >&2
  fi
done
exit $fail
