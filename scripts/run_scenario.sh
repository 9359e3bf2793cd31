#!/usr/bin/env bash
# Runs one scenario end to end: uvms_logger on the whole bus, the plant, one uvms_ctrl per
# vehicle, with sensors.nav.source: onboard one uvms_nav per vehicle, and with a `comms:`
# section one uvms_acomms (the acoustic channel; each its own process and log), then the
# exports (CSV, plots, video, summary.json).
#
# Usage: scripts/run_scenario.sh CONFIG --out DIR [--realtime [--speed X]] [--no-video] [--no-plots]
#                                [--duration S] [--lcm-url URL] [--build-dir DIR] [--log-only]
#                                [--launcher L] [--affinity shared|none|auto]
# --no-plots: no plots/*.png (campaigns, tools/uvms_campaign: the summary is all they read).
# --launcher L: start each process as `L ROLE PROGRAM ARGS...` (ROLE: logger, plant or the
# vehicle name), e.g. in a network namespace of its own (scripts/run_netns.sh).
# --affinity shared|none|auto: `shared` runs the plant and the controllers on one core (the
# idlest at the start) and the logger on the others: in lockstep they take turns (while the
# plant steps every controller waits, and the other way round), so separate cores only add
# hand-overs between cores, which cost 100-600 us each on a virtual machine whose idle vCPUs
# halt (docs/PERFORMANCE.md, fourth round). `none` leaves placement to the kernel. `auto`
# (default): `shared` in lockstep on a virtual machine (the CPU's `hypervisor` flag), else none.
# Leaves in DIR: run.lcm, logs/*.log (the last lines of plant.log and <V>.log give CPU seconds,
# logger.cpu_s the logger's, affinity.txt the CPU placement), scenario.yaml (a copy of CONFIG,
# the file given, its `include:` lines unresolved), config.json (the merged config the run used:
# CONFIG with its includes, as `uvms_plant --config CONFIG --print-config` prints it; the
# summary and the plots read the same), truth.json (uvms_plant --print-truth: the simulated
# dynamic parameters and faults), belief.json (uvms_plant --print-belief: all the controllers
# and navigation processes were given), lcm_url.txt, world.bt, pids.txt (PID NAME of every
# process it started), and the exports csv/, plots/, video.mp4, summary.json (none of them with
# --log-only). run.lcm holds no self-test channel (uvms_logger leaves them out).
# Exit code: 0 on success, 2 bad config or arguments, otherwise the first failing process's
# code; every process that failed or died is named on stderr with its last log lines. When it
# returns, none of the processes it started is alive.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="$root/build"
config="" out="" realtime=() video=1 plots=1 duration=() url="" export=1 launcher="" affinity=auto
usage() { sed -n '2,/^set /p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --realtime) realtime+=(--realtime); shift ;;
    --speed) realtime+=(--speed "$2"); shift 2 ;;
    --no-video) video=0; shift ;;
    --no-plots) plots=0; shift ;;
    --log-only) export=0; shift ;;
    --duration) duration=(--duration "$2"); shift 2 ;;
    --lcm-url) url="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    --launcher) launcher="$2"; shift 2 ;;
    --affinity) affinity="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "run_scenario.sh: error: unknown option '$1'" >&2; usage >&2; exit 2 ;;
    *) if [ -z "$config" ]; then config="$1"; shift; else
         echo "run_scenario.sh: error: unexpected argument '$1'" >&2; exit 2; fi ;;
  esac
done
[ -n "$config" ] || { echo "run_scenario.sh: error: give a scenario file" >&2; usage >&2; exit 2; }
[ -n "$out" ] || { echo "run_scenario.sh: error: --out DIR is required" >&2; exit 2; }
case "$affinity" in shared|none|auto) ;;
  *) echo "run_scenario.sh: error: --affinity expects shared, none or auto, got '$affinity'" >&2; exit 2 ;;
esac
plant="$build/plant_sim/uvms_plant"
ctrl="$build/vehicle_ctrl/uvms_ctrl"
nav="$build/vehicle_ctrl/uvms_nav"
acomms="$build/plant_sim/uvms_acomms"
logger="$build/tools/uvms_logger"
for b in "$plant" "$ctrl" "$logger"; do
  [ -x "$b" ] || { echo "run_scenario.sh: error: $b not built; run ./run_tests.sh or cmake --build build" >&2; exit 2; }
done

# 1. Check the config before anything starts.
"$plant" --config "$config" --check >/dev/null || exit 2
mapfile -t vehicles < <("$plant" --config "$config" --list-vehicles | awk '{print $1}')
for v in "${vehicles[@]}"; do
  "$ctrl" --config "$config" --vehicle "$v" --print-subscriptions >/dev/null || exit 2
done
nav_source=$("$plant" --config "$config" --nav-source) || exit 2
if [ "$nav_source" = onboard ]; then
  [ -x "$nav" ] || { echo "run_scenario.sh: error: $nav not built (sensors.nav.source: onboard needs it); run ./run_tests.sh or cmake --build build" >&2; exit 2; }
  "$nav" --config "$config" --check >/dev/null || exit 2
fi

comms=$("$plant" --config "$config" --comms) || exit 2
if [ "$comms" = acoustic ]; then
  [ -x "$acomms" ] || { echo "run_scenario.sh: error: $acomms not built (a comms: section needs it); run ./run_tests.sh or cmake --build build" >&2; exit 2; }
  "$acomms" --config "$config" --check >/dev/null || exit 2
fi

mkdir -p "$out/logs"
out="$(cd "$out" && pwd)"
rm -f "$out/run.lcm"
# Every run gets its own multicast port so that two runs never hear each other.
if [ -z "$url" ]; then
  port=$(( 20000 + ( $(printf '%s' "$out$$" | cksum | cut -d' ' -f1) % 20000 ) ))
  url="udpm://239.255.76.67:${port}?ttl=0"
fi
echo "$url" > "$out/lcm_url.txt"
cp "$config" "$out/scenario.yaml"
"$plant" --config "$config" --print-config > "$out/config.json.tmp" &&
  mv "$out/config.json.tmp" "$out/config.json" || exit 2
# Truth and belief (docs/MODEL.md): truth.json, the dynamic parameters the plant simulates (after
# truth_perturbation) and the hardware faults; belief.json, the config every uvms_ctrl and
# uvms_nav is given: the scenario with its nominal: sections and without the truth sections,
# so that no controller can read the plant's truth.
"$plant" --config "$config" --print-truth > "$out/truth.json.tmp" &&
  mv "$out/truth.json.tmp" "$out/truth.json" || exit 2
"$plant" --config "$config" --print-belief > "$out/belief.json.tmp" &&
  mv "$out/belief.json.tmp" "$out/belief.json" || exit 2
belief="$out/belief.json"
for v in "${vehicles[@]}"; do
  "$ctrl" --config "$belief" --vehicle "$v" --check >/dev/null || exit 2
done

pids=() names=() logs=()
: > "$out/pids.txt"
started() {  # started PID NAME LOG: remember a process this script started
  pids+=("$1"); names+=("$2"); logs+=("$3")
  echo "$1 $2" >> "$out/pids.txt"
}
# stop PID SIGNAL: signal the process, wait up to 3 s, then SIGKILL it; returns its exit code.
stop() {
  kill -"$2" "$1" 2>/dev/null
  for _ in $(seq 1 30); do kill -0 "$1" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$1" 2>/dev/null && kill -KILL "$1" 2>/dev/null
  wait "$1"
}
# describe CODE: "exited with code N" or "was killed by signal SIGX (code N)".
describe() {
  if [ "$1" -gt 128 ] && [ "$1" -lt 160 ]; then
    echo "was killed by signal SIG$(kill -l "$(( $1 - 128 ))") (code $1)"
  else
    echo "exited with code $1"
  fi
}
on_signal() {
  echo "run_scenario.sh: interrupted; stopping every process" >&2
  [ -n "${plant_pid:-}" ] && stop "$plant_pid" TERM
  for i in "${!pids[@]}"; do [ "${pids[$i]}" = "${logger_pid:-}" ] || stop "${pids[$i]}" TERM; done
  [ -n "${logger_pid:-}" ] && { sleep 0.2; stop "$logger_pid" INT; }
  exit 130
}
trap on_signal INT TERM

via() { [ -n "$launcher" ] && printf '%s\n' "$launcher" "$1"; }  # the launcher prefix for ROLE
# CPU placement (--affinity): the allowed CPUs, the idlest of them over 0.2 s for the plant and
# the controllers, the others for the logger.
lockstep_cpu=() logger_cpu=()
if [ "$affinity" = auto ]; then
  affinity=none
  [ ${#realtime[@]} -eq 0 ] && grep -qw hypervisor /proc/cpuinfo 2>/dev/null && affinity=shared
fi
if [ "$affinity" = shared ] && command -v taskset >/dev/null; then
  allowed=$(awk '/^Cpus_allowed_list:/ { n = split($2, part, ","); for (i = 1; i <= n; ++i) {
              m = split(part[i], r, "-"); for (c = r[1]; c <= (m > 1 ? r[2] : r[1]); ++c) printf "%d ", c } }' /proc/self/status)
  idle() { awk '/^cpu[0-9]/ { printf "%s %s\n", substr($1, 4), $5 + $6 }' /proc/stat; }
  before=$(idle); sleep 0.2; after=$(idle)
  core=$(printf '%s\n%s\n' "$before" "$after" | awk -v allowed="$allowed" '
    BEGIN { n = split(allowed, a, " "); for (i = 1; i <= n; ++i) ok[a[i]] = 1 }
    ($1 in ok) { if ($1 in first) { d = $2 - first[$1]; if (best == "" || d > bestd) { best = $1; bestd = d } } else first[$1] = $2 }
    END { print best }')
  others=$(for c in $allowed; do [ "$c" = "$core" ] || printf '%s,' "$c"; done)
  if [ -n "$core" ] && [ -n "$others" ]; then
    lockstep_cpu=(taskset -c "$core") logger_cpu=(taskset -c "${others%,}")
  fi
fi
echo "affinity: ${affinity}${lockstep_cpu[*]:+; plant and controllers on CPU $core, logger on ${others%,}}" \
  > "$out/logs/affinity.txt"
# The logger gets a 4 MiB receive buffer (the kernel caps it at net.core.rmem_max, which
# scripts/setup_multicast.sh raises) so that it loses nothing while descheduled for a moment.
case "$url" in udpm://*\?*) logger_url="$url&recv_buf_size=4194304" ;;
                udpm://*) logger_url="$url?recv_buf_size=4194304" ;; *) logger_url="$url" ;; esac
# The recorder is uvms_logger (the log format of lcm-logger and lcm-logplayer): lcm-logger
# takes each datagram from LCM's dispatch queue, which holds 30 messages per subscription
# (LCM's default; lcm-logger 1.3.1 keeps it), so in a lockstep run at full speed a logger that
# waits a few milliseconds for a core drops every message of a tick or two from the middle of
# the run (docs/RELIABILITY.md, "The log"). uvms_logger's queue holds 50000 (and its socket
# 4 MiB), so it runs at the normal priority: at nice -10 it took the cores from the controllers
# right after each tick, and the lockstep round trip doubled (docs/PERFORMANCE.md).
mapfile -t pre < <(via logger)
"${logger_cpu[@]}" "${pre[@]}" "$logger" --lcm-url "$logger_url" "$out/run.lcm" > "$out/logs/logger.log" 2>&1 &
logger_pid=$!
echo "$logger_pid uvms_logger" >> "$out/pids.txt"
# Wait until it has subscribed (it says so), at most 15 s (on a loaded machine 5 s was not
# always enough).
for _ in $(seq 1 150); do
  grep -q "uvms_logger: recording" "$out/logs/logger.log" 2>/dev/null && break
  kill -0 "$logger_pid" 2>/dev/null || break
  sleep 0.1
done
if ! grep -q "uvms_logger: recording" "$out/logs/logger.log" 2>/dev/null; then
  echo "run_scenario.sh: error: uvms_logger did not start recording; its log:" >&2
  cat "$out/logs/logger.log" >&2; stop "$logger_pid" INT; exit 3
fi
# Onboard navigation: one uvms_nav per vehicle (its navigation computer, on the vehicle's own
# launcher role), each ready before the controllers say hello.
if [ "$nav_source" = onboard ]; then
  for v in "${vehicles[@]}"; do
    mapfile -t pre < <(via "$v")
    "${lockstep_cpu[@]}" "${pre[@]}" "$nav" --config "$belief" --vehicle "$v" --lcm-url "$url" > "$out/logs/nav_$v.log" 2>&1 &
    started $! "uvms_nav --vehicle $v" "$out/logs/nav_$v.log"
  done
  for i in "${!pids[@]}"; do
    for _ in $(seq 1 50); do
      grep -q ": ready on" "${logs[$i]}" 2>/dev/null && break
      kill -0 "${pids[$i]}" 2>/dev/null || break
      sleep 0.1
    done
  done
fi
# Acoustic communication: one uvms_acomms (the water between the modems, on the plant's
# launcher role), ready before the controllers say hello.
if [ "$comms" = acoustic ]; then
  mapfile -t pre < <(via plant)
  "${lockstep_cpu[@]}" "${pre[@]}" "$acomms" --config "$config" --lcm-url "$url" > "$out/logs/acomms.log" 2>&1 &
  acomms_pid=$!
  started "$acomms_pid" "uvms_acomms" "$out/logs/acomms.log"
  for _ in $(seq 1 50); do
    grep -q ": ready on" "$out/logs/acomms.log" 2>/dev/null && break
    kill -0 "$acomms_pid" 2>/dev/null || break
    sleep 0.1
  done
fi
for v in "${vehicles[@]}"; do
  mapfile -t pre < <(via "$v")
  "${lockstep_cpu[@]}" "${pre[@]}" "$ctrl" --config "$belief" --vehicle "$v" --lcm-url "$url" > "$out/logs/$v.log" 2>&1 &
  started $! "uvms_ctrl --vehicle $v" "$out/logs/$v.log"
done
t0=$(date +%s.%N)
mapfile -t pre < <(via plant)
"${lockstep_cpu[@]}" "${pre[@]}" "$plant" --config "$config" --lcm-url "$url" --world-out "$out/world.bt" "${realtime[@]}" "${duration[@]}" \
  > "$out/logs/plant.log" 2>&1 &
plant_pid=$!
echo "$plant_pid uvms_plant" >> "$out/pids.txt"
wait "$plant_pid"; plant_rc=$?
t1=$(date +%s.%N)

fail=0
if [ "$plant_rc" -ne 0 ]; then
  echo "run_scenario.sh: error: uvms_plant (pid $plant_pid) $(describe "$plant_rc"); last lines of $out/logs/plant.log:" >&2
  tail -n 15 "$out/logs/plant.log" >&2
  fail=$plant_rc
fi
# Controllers exit on the end tick: give them 5 s. If the plant failed there may be no end
# tick: give them 20 s to notice on their own (sim.lockstep.tick_timeout_s, default 5 s).
# Then stop them.
grace=50; [ "$plant_rc" -eq 0 ] || grace=200
for i in "${!pids[@]}"; do
  for _ in $(seq 1 "$grace"); do kill -0 "${pids[$i]}" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "${pids[$i]}" 2>/dev/null; then
    echo "run_scenario.sh: ${names[$i]} (pid ${pids[$i]}) still running after the plant ended; stopping it" >&2
    stop "${pids[$i]}" TERM; rc=$?
  else
    wait "${pids[$i]}"; rc=$?
  fi
  if [ "$rc" -ne 0 ]; then
    echo "run_scenario.sh: error: ${names[$i]} (pid ${pids[$i]}) $(describe "$rc"); last lines of its log:" >&2
    tail -n 15 "${logs[$i]}" >&2
    [ "$fail" -ne 0 ] || fail=$rc
  fi
done
# The logger may still be behind (its socket buffer holds up to 4 MiB of the run's last
# datagrams when the machine is busy): wait until run.lcm has stopped growing for 0.3 s
# (at most 20 s) before stopping it, so that the end of the run is in the log.
last=-1; still=0
for _ in $(seq 1 200); do
  size=$(stat -c %s "$out/run.lcm" 2>/dev/null || echo 0)
  if [ "$size" = "$last" ]; then still=$((still + 1)); [ "$still" -ge 3 ] && break; else still=0; fi
  last=$size; sleep 0.1
done
# The logger's CPU seconds (user + system, from /proc; it only idles from here on).
awk -v hz="$(getconf CLK_TCK)" '{ printf "%.2f\n", ($14 + $15) / hz }' "/proc/$logger_pid/stat" \
  > "$out/logs/logger.cpu_s" 2>/dev/null
stop "$logger_pid" INT
trap - INT TERM
wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')
echo "$wall" > "$out/wall_time_s.txt"
[ "$fail" -eq 0 ] || exit "$fail"
[ "$export" -eq 1 ] || { echo "run_scenario.sh: done in ${wall} s wall (log only): $out"; exit 0; }

# 2. Exports (each tool is optional until it exists in the build).
if [ -x "$build/tools/uvms_log2csv" ]; then
  "$build/tools/uvms_log2csv" "$out/run.lcm" "$out/csv" > "$out/logs/log2csv.log" 2>&1 ||
    { echo "run_scenario.sh: error: uvms_log2csv failed:" >&2; tail -n 15 "$out/logs/log2csv.log" >&2; exit 1; }
fi
if [ -x "$root/tools/uvms_summary.py" ] && [ -d "$out/csv" ]; then
  /usr/bin/python3 "$root/tools/uvms_summary.py" --run "$out" --config "$config" --plant "$plant" --lcm-url "$url" \
    --wall-time "$wall" > "$out/logs/summary.log" 2>&1 ||
    { echo "run_scenario.sh: error: summary failed:" >&2; tail -n 15 "$out/logs/summary.log" >&2; exit 1; }
fi
if [ "$plots" -eq 1 ] && [ -x "$root/tools/uvms_plots.py" ] && [ -d "$out/csv" ]; then
  /usr/bin/python3 "$root/tools/uvms_plots.py" --run "$out" > "$out/logs/plots.log" 2>&1 ||
    { echo "run_scenario.sh: error: plots failed:" >&2; tail -n 15 "$out/logs/plots.log" >&2; exit 1; }
fi
if [ "$video" -eq 1 ] && [ -x "$build/tools/uvms_render" ]; then
  "$build/tools/uvms_render" "$out/run.lcm" --out "$out/video.mp4" --config "$config" --quiet \
    > "$out/logs/render.log" 2>&1 ||
    { echo "run_scenario.sh: error: uvms_render failed:" >&2; tail -n 15 "$out/logs/render.log" >&2; exit 1; }
fi
echo "run_scenario.sh: done in ${wall} s wall: $out"
