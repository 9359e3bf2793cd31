#!/usr/bin/env bash
# Runs one scenario end to end: uvms_logger on the whole bus, the plant, one uvms_ctrl per
# vehicle, with sensors.nav.source: onboard one uvms_nav per vehicle, and with a `comms:`
# section one uvms_acomms (the acoustic channel; each its own process and log), then the
# exports (CSV, plots, video, summary.json).
#
# Usage: scripts/run_scenario.sh CONFIG --out DIR [--realtime [--speed X]] [--no-video] [--no-plots]
#                                [--duration S] [--lcm-url URL] [--build-dir DIR] [--log-only]
#                                [--launcher L] [--affinity shared|none|auto] [--sched batch|normal]
#                                [--restart-controllers N] [--on-log-error stop|continue]
#                                [--bus-key FILE|new] [--bus-allow-sources SPEC]
#                                [--controller V=COMMAND]...
# --controller V=COMMAND: run COMMAND (split on blanks) as vehicle V's controller in place of
# uvms_ctrl, with the arguments uvms_ctrl gets (--config DIR/belief.json --vehicle V --lcm-url
# URL, and --bus-key/--bus-allow-sources on an authenticated bus); a COMMAND ending in .py runs
# with the project's .venv/bin/python. Every controller and
# navigation process gets build/python on PYTHONPATH (the Python bus types and uvms_coop;
# docs/PLUGIN.md). Repeat it for several vehicles.
# --no-plots: no plots/*.png (campaigns, tools/uvms_campaign: the summary is all they read).
# --launcher L: start each process as `L ROLE PROGRAM ARGS...` (ROLE: logger, plant or the
# vehicle name), e.g. in a network namespace of its own (scripts/run_netns.sh).
# --affinity shared|none|auto: `shared` runs the plant and the controllers on one core (the
# idlest at the start) and the logger on the others: in lockstep they take turns (while the
# plant steps every controller waits, and the other way round), so separate cores only add
# hand-overs between cores, which cost 100-600 us each on a virtual machine whose idle vCPUs
# halt (docs/PERFORMANCE.md, fourth round). `none` leaves placement to the kernel. `auto`
# (default): `shared` in lockstep on a virtual machine (the CPU's `hypervisor` flag), else none.
# --sched batch|normal: `batch` (default) runs the plant, the controllers, uvms_nav and
# uvms_acomms of a lockstep run as batch processes (tools/uvms_batch: SCHED_BATCH and a 20 ms
# time slice, so that the datagrams of a tick do not each wake a receiver that takes the core);
# `normal` the kernel's default policy. Real-time runs always use the default.
# --bus-key FILE|new: the authenticated bus (docs/SECURITY.md): every process signs what it
# publishes with the key in FILE (mode 0600) and drops what fails; `new` makes a fresh 32-byte
# key DIR/bus.key (mode 0600) for this run. --bus-allow-sources SPEC (CH=ADDR[,ADDR][;CH=...]):
# every process accepts a listed channel only from those addresses. Off by default.
# Leaves in DIR: run.lcm, logs/*.log (the last lines of plant.log and <V>.log give CPU seconds,
# logger.cpu_s the logger's, affinity.txt the CPU placement), scenario.yaml (a copy of CONFIG,
# the file given, its `include:` lines unresolved), config.json (the merged config the run used:
# CONFIG with its includes, as `uvms_plant --config CONFIG --print-config` prints it; the
# summary and the plots read the same), truth.json (uvms_plant --print-truth: the simulated
# dynamic parameters and faults), belief.json (uvms_plant --print-belief: all the controllers
# and navigation processes were given), lcm_url.txt, world.bt, pids.txt (PID NAME of every
# process it started), and the exports csv/, plots/, video.mp4, summary.json (none of them with
# --log-only). run.lcm holds no self-test channel (uvms_logger leaves them out).
# --restart-controllers N: a controller (uvms_ctrl or its --controller) that dies during the
# run is started again, at most N times per vehicle, after a back-off of 0.5 s, doubled at each
# restart of that vehicle (0.5, 1, 2 s, ...); it needs sim.lockstep.on_lost: failsafe and rejoin: true (the plant holds the
# vehicle in failsafe and takes the new controller back). When a controller dies once more after
# N restarts the run is ended (exit 7). Default 0: no restart.
# --on-log-error stop|continue: when uvms_logger cannot write run.lcm (disk full; run.lcm keeps
# every whole event written before), `stop` (default) ends the run at once, `continue` lets it
# go on without a log; either way the exit code is 6 and no exports are made.
# --receiver-wait on|off: in lockstep the plant waits before a tick while the logger (any
# process's socket on the bus, on this host) holds a quarter of its receive buffer unread, so
# that a logger that falls behind (no core, a slow disk) loses nothing (default on;
# docs/RELIABILITY.md, "The log"). If the logger still finds that the kernel dropped datagrams
# meant for it (its exit code 7: off, real time, or a logger stopped for > 2 s), the script
# says so, makes the exports of what run.lcm holds and exits 8.
# Watching: every process it started is checked every 0.2 s and whenever one of them ends (bash's
# wait -n); one that dies (an exit code other
# than 0, or a signal) is named at once on stderr: "run_scenario.sh: NAME (pid P) died: exit
# code N | killed by signal SIGX, at wall time ISO (epoch S)".
# Exit code: 0 on success, 2 bad config or arguments, 6 run.lcm could not be written (the
# cause is named: "disk full while recording run.lcm: ..."), 7 a controller kept dying (crash
# loop: more deaths than --restart-controllers allows), otherwise the first failing process's
# code (5: the plant ended the run for a lost controller, sim.lockstep.on_lost: abort, in
# lockstep and in real time); every process that failed or died is named on stderr, at once and
# again at the end with its last log lines. When it returns, none of the processes it started is
# alive.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
build="$root/build"
receiver_wait=on
config="" out="" realtime=() video=1 plots=1 duration=() url="" export=1 launcher="" affinity=auto
sched=batch
max_restarts=0 on_log_error=stop
declare -A plugin=()  # vehicle name -> the COMMAND of its --controller
bus_key="" bus_allow=""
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
    --sched) sched="$2"; shift 2 ;;
    --restart-controllers) max_restarts="$2"; shift 2 ;;
    --on-log-error) on_log_error="$2"; shift 2 ;;
    --receiver-wait) receiver_wait="$2"; shift 2 ;;
    --controller)
      case "$2" in
        ?*=?*) plugin["${2%%=*}"]="${2#*=}" ;;
        *) echo "run_scenario.sh: error: --controller expects VEHICLE=COMMAND, got '$2'" >&2; exit 2 ;;
      esac
      shift 2 ;;
    --bus-key) bus_key="$2"; shift 2 ;;
    --bus-allow-sources) bus_allow="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "run_scenario.sh: error: unknown option '$1'" >&2; usage >&2; exit 2 ;;
    *) if [ -z "$config" ]; then config="$1"; shift; else
         echo "run_scenario.sh: error: unexpected argument '$1'" >&2; exit 2; fi ;;
  esac
done
[ -n "$config" ] || { echo "run_scenario.sh: error: give a scenario file" >&2; usage >&2; exit 2; }
[ -n "$out" ] || { echo "run_scenario.sh: error: --out DIR is required" >&2; exit 2; }
case "$sched" in batch|normal) ;;
  *) echo "run_scenario.sh: error: --sched expects batch or normal, got '$sched'" >&2; exit 2 ;;
esac
case "$receiver_wait" in on|off) ;;
  *) echo "run_scenario.sh: error: --receiver-wait expects on or off, got '$receiver_wait'" >&2; exit 2 ;;
esac
case "$affinity" in shared|none|auto) ;;
  *) echo "run_scenario.sh: error: --affinity expects shared, none or auto, got '$affinity'" >&2; exit 2 ;;
esac
case "$max_restarts" in ''|*[!0-9]*)
  echo "run_scenario.sh: error: --restart-controllers expects a whole number >= 0, got '$max_restarts'" >&2; exit 2 ;;
esac
case "$on_log_error" in stop|continue) ;;
  *) echo "run_scenario.sh: error: --on-log-error expects stop or continue, got '$on_log_error'" >&2; exit 2 ;;
esac
plant="$build/plant_sim/uvms_plant"
ctrl="$build/vehicle_ctrl/uvms_ctrl"
nav="$build/vehicle_ctrl/uvms_nav"
acomms="$build/plant_sim/uvms_acomms"
logger="$build/tools/uvms_logger"
for b in "$plant" "$ctrl" "$logger"; do
  [ -x "$b" ] || { echo "run_scenario.sh: error: $b not built; run ./run_tests.sh or cmake --build build" >&2; exit 2; }
done

# The authenticated bus: the arguments every process on the bus gets (none when off).
bus=()
if [ "$bus_key" = new ]; then
  mkdir -p "$out" || { echo "run_scenario.sh: error: cannot create --out $out" >&2; exit 2; }
  bus_key="$(cd "$out" && pwd)/bus.key"
  rm -f "$bus_key"
  ( umask 077 && head -c 32 /dev/urandom > "$bus_key" ) ||
    { echo "run_scenario.sh: error: cannot write the bus key $bus_key" >&2; exit 2; }
fi
[ -z "$bus_key" ] || bus+=(--bus-key "$bus_key")
[ -z "$bus_allow" ] || bus+=(--bus-allow-sources "$bus_allow")
# 1. Check the config (and the bus key or allowlist) before anything starts. The plant's check
# (it builds the world) runs while the controllers' quick queries below do.
"$plant" --config "$config" --check "${bus[@]}" >/dev/null &
check_pid=$!
check_passed() { [ -z "${check_pid:-}" ] && return 0; wait "$check_pid" || exit 2; check_pid=""; }
# (A query that fails waits for the check first, so that the plant's message comes first, as
# when the check ran alone.)
mapfile -t vehicles < <("$plant" --config "$config" --list-vehicles 2>/dev/null | awk '{print $1}')
[ ${#vehicles[@]} -gt 0 ] || check_passed
# The controllers' queries side by side (a process each, ~10 ms; a 16-UVMS team's took 0.2 s one
# after the other); their errors in vehicle order.
query_dir=$(mktemp -d "${TMPDIR:-/tmp}/uvms_queries.XXXXXX") ||
  { echo "run_scenario.sh: error: cannot create a temporary directory" >&2; exit 2; }
trap '[ "$BASHPID" != "$$" ] || rm -rf "$query_dir"' EXIT  # (until the checks are done)
# each_vehicle NAME CMD...: CMD with {} replaced by each vehicle, all at once; fails (after the
# plant's check, whose message comes first) with the first failing vehicle's stderr.
each_vehicle() {
  local name="$1" i v; shift
  local qpids=()
  for i in "${!vehicles[@]}"; do
    v="${vehicles[$i]}"
    ( "${@//\{\}/$v}" >/dev/null 2> "$query_dir/$name.$i" ) &
    qpids+=($!)
  done
  for i in "${!qpids[@]}"; do
    wait "${qpids[$i]}" || { check_passed; cat "$query_dir/$name.$i" >&2; rm -rf "$query_dir"; exit 2; }
  done
}
each_vehicle subscriptions "$ctrl" --config "$config" --vehicle {} --print-subscriptions
check_passed
for v in "${!plugin[@]}"; do
  printf '%s\n' "${vehicles[@]}" | grep -qx -- "$v" ||
    { echo "run_scenario.sh: error: --controller $v=...: no vehicle $v in $config (its vehicles: ${vehicles[*]})" >&2; exit 2; }
  read -ra words <<< "${plugin[$v]}"
  [ -f "${words[0]}" ] || command -v "${words[0]}" >/dev/null ||
    { echo "run_scenario.sh: error: --controller $v=${plugin[$v]}: '${words[0]}' is neither a file nor a command on PATH" >&2; exit 2; }
  [[ "${words[0]}" != *.py ]] || [ -x "$root/.venv/bin/python" ] ||
    { echo "run_scenario.sh: error: --controller $v=${plugin[$v]}: a .py controller runs with $root/.venv/bin/python, which is missing; run scripts/install_deps.sh" >&2; exit 2; }
done
venv_python="$root/.venv/bin/python"
export PYTHONPATH="$build/python${PYTHONPATH:+:$PYTHONPATH}"
# controller_of V: the command words of vehicle V's controller (uvms_ctrl or its --controller).
controller_of() {
  if [ -z "${plugin[$1]:-}" ]; then printf '%s\n' "$ctrl"; return; fi
  local words; read -ra words <<< "${plugin[$1]}"
  [[ "${words[0]}" != *.py ]] || printf '%s\n' "$venv_python"
  printf '%s\n' "${words[@]}"
}
nav_source=$("$plant" --config "$config" --nav-source) || { rm -rf "$query_dir"; exit 2; }
if [ "$nav_source" = onboard ]; then
  [ -x "$nav" ] || { echo "run_scenario.sh: error: $nav not built (sensors.nav.source: onboard needs it); run ./run_tests.sh or cmake --build build" >&2; exit 2; }
  "$nav" --config "$config" --check >/dev/null || exit 2
fi

comms=$("$plant" --config "$config" --comms) || { rm -rf "$query_dir"; exit 2; }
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
# config.json, and truth and belief (docs/MODEL.md): truth.json, the dynamic parameters the
# plant simulates (after truth_perturbation) and the hardware faults; belief.json, the config
# every uvms_ctrl and uvms_nav is given: the scenario with its nominal: sections and without the
# truth sections, so that no controller can read the plant's truth. The three side by side.
print_pids=()
for what in config truth belief; do
  ( "$plant" --config "$config" --print-$what > "$out/$what.json.tmp" &&
      mv "$out/$what.json.tmp" "$out/$what.json" ) &
  print_pids+=($!)
done
for p in "${print_pids[@]}"; do wait "$p" || { rm -rf "$query_dir"; exit 2; }; done
belief="$out/belief.json"
if [ "$max_restarts" -gt 0 ]; then
  policy=$(/usr/bin/python3 -c 'import json, sys
l = json.load(open(sys.argv[1])).get("sim", {}).get("lockstep", {})
print(l.get("on_lost", "abort"), str(l.get("rejoin", True)).lower())' "$out/config.json") || exit 2
  if [ "$policy" != "failsafe true" ]; then
    echo "run_scenario.sh: error: --restart-controllers needs sim.lockstep.on_lost: failsafe and rejoin: true in $config (it has on_lost/rejoin: $policy): with abort the plant ends the run at the loss, without rejoin it never takes a restarted controller back" >&2
    exit 2
  fi
fi
each_vehicle check "$ctrl" --config "$belief" --vehicle {} --check
rm -rf "$query_dir"

pids=() names=() logs=()
: > "$out/pids.txt"
started() {  # started PID NAME LOG: remember a process this script started
  pids+=("$1"); names+=("$2"); logs+=("$3")
  echo "$1 $2" >> "$out/pids.txt"
}
# stop PID SIGNAL [SECONDS]: signal the process, wait up to SECONDS (default 3), then SIGKILL it;
# returns its exit code.
stop() {
  kill -"$2" "$1" 2>/dev/null
  for _ in $(seq 1 $(( ${3:-3} * 50 ))); do dead "$1" && break; sleep 0.02; done
  dead "$1" || kill -KILL "$1" 2>/dev/null
  wait "$1"
}
# dead PID: true once the process has ended (gone, or a zombie waiting to be reaped).
dead() {
  local stat
  { read -r stat < "/proc/$1/stat"; } 2>/dev/null || return 0
  stat="${stat##*) }"
  [ "${stat%% *}" = Z ]
}
# how CODE: "exit code N" or "killed by signal SIGX" (the lines naming a death as it happens).
how() {
  if [ "$1" -gt 128 ] && [ "$1" -lt 160 ]; then echo "killed by signal SIG$(kill -l "$(( $1 - 128 ))")"
  else echo "exit code $1"; fi
}
# describe CODE: "exited with code N" or "was killed by signal SIGX (code N)" (the end of run).
describe() {
  if [ "$1" -gt 128 ] && [ "$1" -lt 160 ]; then echo "was $(how "$1") (code $1)"
  else echo "exited with code $1"; fi
}
# The traps act in this shell only: a child that bash forked (the timer `sleep 0.2 &` of nap()
# below, killed before it has become sleep) runs the traps it inherited, and stop_exports there
# killed the export processes started with the run (they were then started again, after it).
on_signal() {
  [ "$BASHPID" = "$$" ] || exit 130
  echo "run_scenario.sh: interrupted; stopping every process" >&2
  [ -n "${plant_pid:-}" ] && stop "$plant_pid" TERM
  for i in "${!pids[@]}"; do [ "${pids[$i]}" = "${logger_pid:-}" ] || stop "${pids[$i]}" TERM; done
  [ -n "${logger_pid:-}" ] && { sleep 0.2; stop "$logger_pid" INT; }
  exit 130
}
trap on_signal INT TERM

via() { [ -n "$launcher" ] && printf '%s\n' "$launcher" "$1"; }  # the launcher prefix for ROLE
# Progress of the long steps (the run, the CSV export, the video) on this script's stderr: their
# "NN% (... ETA ...)" lines, followed in their logs while they run; on a terminal one line
# rewritten in place, otherwise (CI logs) each line as it comes (a line per tenth of the work).
# tail checks PID every SECONDS (default 0.2; the exports' steps 0.05): the follower, which holds
# this script's stderr, ends that soon after its step (tail's default, 1 s, kept a pipe reading
# this script's output open for up to 1 s after the script, longer than the exports themselves).
# The script waits for the followers before it returns.
if [ -t 2 ]; then progress_mode=terminal; else progress_mode=lines; fi
followers=()
follow_progress() {  # follow_progress LOG PID [SECONDS]
  if [ "$progress_mode" = terminal ]; then
    tail -s "${3:-0.2}" -n +1 -F --pid="$2" "$1" 2>/dev/null |
      awk 'BEGIN { RS = "[\r\n]+" } /%.*ETA/ { printf "\r%s   ", $0; fflush() } END { printf "\n" }' >&2 &
  else
    tail -s "${3:-0.2}" -n +1 -F --pid="$2" "$1" 2>/dev/null | grep --line-buffered -E '%.*ETA' >&2 &
  fi
  followers+=($!)
}
# CPU placement (--affinity): the allowed CPUs, the idlest of them over 0.05 s for the plant and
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
  before=$(idle); sleep 0.05; after=$(idle)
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
# In lockstep the processes of the tick chain (plant, controllers, uvms_nav, uvms_acomms) run as
# batch processes (tools/uvms_batch: SCHED_BATCH, a 20 ms time slice): each runs until it
# waits instead of being woken, and taking the core, by every datagram of a tick
# (docs/PERFORMANCE.md, issue 22, "Results now"). Not in real time; --sched normal turns it off.
if [ "$sched" = batch ] && [ ${#realtime[@]} -eq 0 ] && [ -x "$build/tools/uvms_batch" ]; then
  lockstep_cpu+=("$build/tools/uvms_batch" --slice-ms 20)
  echo "sched: batch (tools/uvms_batch --slice-ms 20: plant, controllers, uvms_nav, uvms_acomms)" >> "$out/logs/affinity.txt"
fi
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
"${logger_cpu[@]}" "${pre[@]}" "$logger" --lcm-url "$logger_url" --on-write-error "$on_log_error" --stop-with-parent "$out/run.lcm" > "$out/logs/logger.log" 2>&1 &
logger_pid=$!
echo "$logger_pid uvms_logger" >> "$out/pids.txt"
# Wait until it has subscribed (it says so), at most 15 s (on a loaded machine 5 s was not
# always enough).
for _ in $(seq 1 750); do
  grep -q "uvms_logger: recording" "$out/logs/logger.log" 2>/dev/null && break
  kill -0 "$logger_pid" 2>/dev/null || break
  sleep 0.02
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
    "${lockstep_cpu[@]}" "${pre[@]}" "$nav" --config "$belief" --vehicle "$v" --lcm-url "$url" "${bus[@]}" > "$out/logs/nav_$v.log" 2>&1 &
    started $! "uvms_nav --vehicle $v" "$out/logs/nav_$v.log"
  done
  for i in "${!pids[@]}"; do
    for _ in $(seq 1 500); do
      grep -q ": ready on" "${logs[$i]}" 2>/dev/null && break
      kill -0 "${pids[$i]}" 2>/dev/null || break
      sleep 0.01
    done
  done
fi
# Acoustic communication: one uvms_acomms (the water between the modems, on the plant's
# launcher role), ready before the controllers say hello.
if [ "$comms" = acoustic ]; then
  mapfile -t pre < <(via plant)
  "${lockstep_cpu[@]}" "${pre[@]}" "$acomms" --config "$config" --lcm-url "$url" "${bus[@]}" > "$out/logs/acomms.log" 2>&1 &
  acomms_pid=$!
  started "$acomms_pid" "uvms_acomms" "$out/logs/acomms.log"
  for _ in $(seq 1 500); do
    grep -q ": ready on" "$out/logs/acomms.log" 2>/dev/null && break
    kill -0 "$acomms_pid" 2>/dev/null || break
    sleep 0.01
  done
fi
# start_ctrl V LOG: vehicle V's controller (uvms_ctrl or its --controller; again after a crash:
# --restart-controllers).
start_ctrl() {
  local pre cmd
  mapfile -t pre < <(via "$1")
  mapfile -t cmd < <(controller_of "$1")
  "${lockstep_cpu[@]}" "${pre[@]}" "${cmd[@]}" --config "$belief" --vehicle "$1" --lcm-url "$url" "${bus[@]}" > "$2" 2>&1 &
  if [ -n "${plugin[$1]:-}" ]; then
    started $! "$(basename "${plugin[$1]%% *}") (--controller) --vehicle $1" "$2"
  else
    started $! "uvms_ctrl --vehicle $1" "$2"
  fi
  vehicle_of[$(( ${#pids[@]} - 1 ))]="$1"
}
declare -A vehicle_of=() restarts=() restart_at=()
for v in "${vehicles[@]}"; do start_ctrl "$v" "$out/logs/$v.log"; done
t0=$(date +%s.%N)
mapfile -t pre < <(via plant)
"${lockstep_cpu[@]}" "${pre[@]}" "$plant" --config "$config" --lcm-url "$url" --world-out "$out/world.bt" "${realtime[@]}" "${duration[@]}" "${bus[@]}" \
  --receiver-wait "$receiver_wait" > "$out/logs/plant.log" 2>&1 &
plant_pid=$!
echo "$plant_pid uvms_plant" >> "$out/pids.txt"

# The exports' Python processes (tools/uvms_summary.py, tools/uvms_plots.py) start now, while the
# run goes on: by the time the CSVs are there they have loaded Python, numpy and matplotlib
# (0.5 s each), merged the config and warmed matplotlib up, which would otherwise come after the
# run. Each waits (--wait-for) for a line on a FIFO of its own that this script holds open
# (read-write, so that neither side blocks): "go [WALL]" once the CSVs are written (3. below);
# the FIFO's end (this script gone) or "stop" ends it without output. They are no processes of
# the run (their death ends nothing); with --affinity shared they start on the logger's CPUs (not
# the plant's), at nice 10 so that the logger beside them keeps its core while they import, and
# take every CPU again once told to go. The FIFOs' descriptors are closed in
# every process started after them (the redirections {plots_fd}>&- {summary_fd}>&-).
# uvms_log2csv starts now too (--follow): it converts run.lcm as the logger writes it, on the
# logger's CPUs at nice 10, and finishes once told "go" after the logger is done (3. below); on
# any other end it removes the CSVs it wrote.
exports_tmp="" plots_pid="" summary_pid="" csv_pid=""
exec {plots_fd}</dev/null {summary_fd}</dev/null {csv_fd}</dev/null
stop_exports() {  # on every exit: none of them outlives the script
  [ "$BASHPID" = "$$" ] || return 0
  local p
  for p in "$csv_pid" "$plots_pid" "$summary_pid"; do
    [ -n "$p" ] || continue
    dead "$p" || kill -TERM "$p" 2>/dev/null
    wait "$p" 2>/dev/null
  done
  csv_pid="" plots_pid="" summary_pid=""
  [ -z "$exports_tmp" ] || rm -rf "$exports_tmp"
}
trap stop_exports EXIT
if [ "$export" -eq 1 ] && exports_tmp=$(mktemp -d "${TMPDIR:-/tmp}/uvms_exports.XXXXXX"); then
  if [ -x "$build/tools/uvms_log2csv" ] &&
     mkfifo "$exports_tmp/csv" && exec {csv_fd}>&- && exec {csv_fd}<>"$exports_tmp/csv"; then
    "${logger_cpu[@]}" nice -n 10 "$build/tools/uvms_log2csv" "$out/run.lcm" "$out/csv" --npy "$out/csv/.npy" \
      --follow "$exports_tmp/csv" --progress "$progress_mode" > "$out/logs/log2csv.log" 2>&1 {csv_fd}>&- &
    csv_pid=$!
    echo "$csv_pid uvms_log2csv" >> "$out/pids.txt"
  fi
  if [ "$plots" -eq 1 ] && [ -x "$root/tools/uvms_plots.py" ] &&
     mkfifo "$exports_tmp/plots" && exec {plots_fd}>&- && exec {plots_fd}<>"$exports_tmp/plots"; then
    "${logger_cpu[@]}" nice -n 10 /usr/bin/python3 "$root/tools/uvms_plots.py" --run "$out" --wait-for "$exports_tmp/plots" \
      > "$out/logs/plots.log" 2>&1 {csv_fd}>&- {plots_fd}>&- &
    plots_pid=$!
    echo "$plots_pid uvms_plots.py" >> "$out/pids.txt"
  fi
  if [ -x "$root/tools/uvms_summary.py" ] &&
     mkfifo "$exports_tmp/summary" && exec {summary_fd}>&- && exec {summary_fd}<>"$exports_tmp/summary"; then
    "${logger_cpu[@]}" nice -n 10 /usr/bin/python3 "$root/tools/uvms_summary.py" --run "$out" --config "$config" --plant "$plant" \
      --lcm-url "$url" --wait-for "$exports_tmp/summary" > "$out/logs/summary.log" 2>&1 {csv_fd}>&- {plots_fd}>&- {summary_fd}>&- &
    summary_pid=$!
    echo "$summary_pid uvms_summary.py" >> "$out/pids.txt"
  fi
fi

# 2. Watch every process until the plant ends: one that dies is named at once; a
# controller is restarted if --restart-controllers allows; a log that cannot be written ends
# the run (--on-log-error stop).
follow_progress "$out/logs/plant.log" "$plant_pid"
declare -A rcs=()      # exit code of each process reaped (by index in pids; plant, logger)
plant_rc="" logger_rc="" stopped_by_us="" crash_loop="" log_error=""
announce() {  # announce NAME PID CODE
  local now; now=$(date +%s.%N)
  echo "run_scenario.sh: $1 (pid $2) died: $(how "$3"), at wall time $(date -u -d "@$now" +%Y-%m-%dT%H:%M:%S.%3NZ) (epoch ${now:0:14})" >&2
}
# end_run CAUSE: stop the plant (it ends the run on the bus, the others get the end tick).
end_run() {
  [ -n "$stopped_by_us" ] && return
  stopped_by_us="$1"
  echo "run_scenario.sh: ending the run: $1" >&2
  kill -TERM "$plant_pid" 2>/dev/null
}
log_failure_text() {  # the logger's error line (the cause of a failed write)
  grep -m1 'uvms_logger: error:' "$out/logs/logger.log" 2>/dev/null | sed 's/^uvms_logger: error: //'
}
# nap: 0.2 s, or less if one of the run's processes ends first (wait -n on them and a timer:
# the plant's end, or a death, is seen at once, not at the next poll; bash keeps the exit
# status of a process wait -n reaped for the later `wait PID`).
nap() {
  local ids=("$plant_pid") i timer
  for i in "${!pids[@]}"; do [ -n "${rcs[$i]:-}" ] || ids+=("${pids[$i]}"); done
  [ -n "$logger_rc" ] || ids+=("$logger_pid")
  sleep 0.2 & timer=$!
  wait -n "$timer" "${ids[@]}" 2>/dev/null
  kill "$timer" 2>/dev/null
  wait "$timer" 2>/dev/null
  return 0
}
while :; do
  for i in "${!pids[@]}"; do
    [ -n "${rcs[$i]:-}" ] && continue
    dead "${pids[$i]}" || continue
    wait "${pids[$i]}"; rcs[$i]=$?
    [ "${rcs[$i]}" -eq 0 ] && continue
    announce "${names[$i]}" "${pids[$i]}" "${rcs[$i]}"
    v="${vehicle_of[$i]:-}"
    if [ -n "$v" ] && [ -z "$stopped_by_us" ] && ! dead "$plant_pid"; then
      n=${restarts[$v]:-0}
      if [ "$n" -lt "$max_restarts" ]; then
        delay=$(awk -v n="$n" 'BEGIN { printf "%.1f", 0.5 * 2 ^ n }')
        restarts[$v]=$(( n + 1 ))
        restart_at[$v]=$(awk -v t="$(date +%s.%N)" -v d="$delay" 'BEGIN { printf "%.3f", t + d }')
        echo "run_scenario.sh: restarting ${names[$i]} in $delay s (restart $(( n + 1 )) of $max_restarts, --restart-controllers)" >&2
      elif [ "$max_restarts" -gt 0 ]; then
        crash_loop="${names[$i]} died $(( n + 1 )) times (restarted $n times, the limit of --restart-controllers $max_restarts): crash loop"
        echo "run_scenario.sh: error: $crash_loop" >&2
        end_run "$crash_loop"
      fi
    fi
  done
  if [ -z "$logger_rc" ] && dead "$logger_pid"; then
    wait "$logger_pid"; logger_rc=$?
    announce uvms_logger "$logger_pid" "$logger_rc"
    log_error=$(log_failure_text)
    [ -n "$log_error" ] || log_error="uvms_logger $(how "$logger_rc") (last lines of $out/logs/logger.log below)"
    end_run "the log cannot be written: $log_error"
  elif [ -z "$log_error" ] && [ "$on_log_error" = continue ] && grep -q 'uvms_logger: error:' "$out/logs/logger.log" 2>/dev/null; then
    log_error=$(log_failure_text)
    echo "run_scenario.sh: warning: $log_error" >&2
  fi
  for v in "${!restart_at[@]}"; do
    if [ -n "$stopped_by_us" ] || dead "$plant_pid"; then unset "restart_at[$v]"; continue; fi
    if awk -v t="$(date +%s.%N)" -v d="${restart_at[$v]}" 'BEGIN { exit !(t >= d) }'; then
      unset "restart_at[$v]"
      start_ctrl "$v" "$out/logs/$v.restart${restarts[$v]}.log"
      echo "run_scenario.sh: restarted ${names[-1]} (pid ${pids[-1]}, log $out/logs/$v.restart${restarts[$v]}.log) at epoch $(date +%s.%3N)" >&2
    fi
  done
  if dead "$plant_pid"; then
    wait "$plant_pid"; plant_rc=$?
    [ "$plant_rc" -eq 0 ] || [ -n "$stopped_by_us" ] || announce uvms_plant "$plant_pid" "$plant_rc"
    break
  fi
  nap
done
t1=$(date +%s.%N)

fail=0
if [ -n "$stopped_by_us" ]; then
  echo "run_scenario.sh: uvms_plant (pid $plant_pid) $(describe "$plant_rc") after run_scenario.sh stopped it ($stopped_by_us)" >&2
elif [ "$plant_rc" -ne 0 ]; then
  echo "run_scenario.sh: error: uvms_plant (pid $plant_pid) $(describe "$plant_rc"); last lines of $out/logs/plant.log:" >&2
  tail -n 15 "$out/logs/plant.log" >&2
  fail=$plant_rc
fi
[ -n "$crash_loop" ] && fail=7
# Controllers exit on the end tick: give them 5 s. If the plant failed there may be no end
# tick: give them 20 s to notice on their own (sim.lockstep.tick_timeout_s, default 5 s).
# Then stop them.
grace=250; [ "$plant_rc" -eq 0 ] || [ -n "$stopped_by_us" ] || grace=1000
for i in "${!pids[@]}"; do
  if [ -z "${rcs[$i]:-}" ]; then
    for _ in $(seq 1 "$grace"); do dead "${pids[$i]}" && break; sleep 0.02; done
    if ! dead "${pids[$i]}"; then
      echo "run_scenario.sh: ${names[$i]} (pid ${pids[$i]}) still running after the plant ended; stopping it" >&2
      stop "${pids[$i]}" TERM; rcs[$i]=$?
    else
      wait "${pids[$i]}"; rcs[$i]=$?
    fi
  fi
  rc=${rcs[$i]}
  if [ "$rc" -ne 0 ]; then
    echo "run_scenario.sh: error: ${names[$i]} (pid ${pids[$i]}) $(describe "$rc"); last lines of its log:" >&2
    tail -n 15 "${logs[$i]}" >&2
    [ "$fail" -ne 0 ] || fail=$rc
  fi
done
# Every other process has ended, so what they sent is in the logger's socket: the logger, once
# stopped, records until that socket and LCM's queue are empty (it may be behind: its socket
# buffer holds up to 4 MiB of the run's last datagrams on a busy machine; at most 20 s), then
# writes and exits. Its CPU seconds (user + system, from /proc) are taken as it is stopped.
if [ -z "$logger_rc" ]; then
  awk -v hz="$(getconf CLK_TCK)" '{ printf "%.2f\n", ($14 + $15) / hz }' "/proc/$logger_pid/stat" \
    > "$out/logs/logger.cpu_s" 2>/dev/null
  stop "$logger_pid" INT 25; logger_rc=$?
  [ "$logger_rc" -ne 137 ] || echo "run_scenario.sh: uvms_logger (pid $logger_pid) still draining after 25 s; it was killed" >&2
fi
trap - INT TERM
wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')
{ echo "$wall" > "$out/wall_time_s.txt"; } 2>/dev/null  # (not on a full disk)
log_missed=""
if [ "$logger_rc" -eq 7 ]; then
  # The log is whole but misses datagrams the kernel dropped: say so, export what it holds.
  log_missed=$(grep -m1 'uvms_logger: error: the kernel dropped' "$out/logs/logger.log")
  echo "run_scenario.sh: error: run.lcm misses messages: ${log_missed#uvms_logger: error: }" >&2
  logger_rc=0
fi
if [ "$logger_rc" -ne 0 ]; then
  [ -n "$log_error" ] || log_error=$(log_failure_text)
  if [ -z "$log_error" ]; then
    # Its log may be on the full disk too: then the free space tells.
    avail=$(df -Pk "$out" 2>/dev/null | awk 'NR == 2 { print $4 }')
    log_error="uvms_logger (pid $logger_pid) $(describe "$logger_rc")"
    [ "$logger_rc" -eq 6 ] && [ -n "$avail" ] && [ "$avail" -lt 64 ] &&
      log_error="$log_error: No space left on device ($avail kB free on the file system of $out)"
  fi
  case "$log_error" in
    *"No space left"*) cause="disk full while recording run.lcm: $log_error" ;;
    *) cause="run.lcm could not be recorded: $log_error" ;;
  esac
  echo "run_scenario.sh: error: $cause; last lines of $out/logs/logger.log:" >&2
  tail -n 5 "$out/logs/logger.log" >&2
  exit 6
fi
[ "$fail" -eq 0 ] || exit "$fail"
final_rc=0
[ -z "$log_missed" ] || final_rc=8
[ "$export" -eq 1 ] || { wait "${followers[@]}" 2>/dev/null; echo "run_scenario.sh: done in ${wall} s wall (log only): $out"; exit "$final_rc"; }

# 3. Exports (each tool is optional until it exists in the build). uvms_log2csv also writes the
# CSVs' numbers as csv/.npy/*.npy (--npy), which the summary and the plots read instead of
# parsing the text again. The one started with the run (--follow) has converted all but the
# log's last events by now; one that is not there is started now, on the whole log.
if [ -x "$build/tools/uvms_log2csv" ]; then
  if [ -n "$csv_pid" ] && ! dead "$csv_pid" && printf 'go\n' >&"$csv_fd"; then
    step_pid=$csv_pid
  else
    [ -z "$csv_pid" ] || wait "$csv_pid" 2>/dev/null
    "$build/tools/uvms_log2csv" "$out/run.lcm" "$out/csv" --npy "$out/csv/.npy" --progress "$progress_mode" \
      > "$out/logs/log2csv.log" 2>&1 {csv_fd}>&- {plots_fd}>&- {summary_fd}>&- &
    step_pid=$!
  fi
  csv_pid=""
  follow_progress "$out/logs/log2csv.log" "$step_pid" 0.05
  wait "$step_pid" ||
    { echo "run_scenario.sh: error: uvms_log2csv failed:" >&2; tail -n 15 "$out/logs/log2csv.log" >&2; exit 1; }
fi
# The summary and the plots run side by side (the plots take the obstacles, goal and team
# radius from config.json, the same as summary.json's; summary.json is replaced atomically),
# each in the process started with the run (above), told to go now; one that is not there (it
# died early, or could not be started) is started now as before.
if [ "$plots" -eq 1 ] && [ -x "$root/tools/uvms_plots.py" ] && [ -d "$out/csv" ]; then
  echo "run_scenario.sh: plotting $out/plots (logs/plots.log)" >&2
  if [ -n "$plots_pid" ] && ! dead "$plots_pid" && printf 'go\n' >&"$plots_fd"; then :; else
    [ -z "$plots_pid" ] || wait "$plots_pid" 2>/dev/null
    /usr/bin/python3 "$root/tools/uvms_plots.py" --run "$out" > "$out/logs/plots.log" 2>&1 {csv_fd}>&- {plots_fd}>&- {summary_fd}>&- &
    plots_pid=$!
  fi
  follow_progress "$out/logs/plots.log" "$plots_pid" 0.05
else
  [ -z "$plots_pid" ] || { stop "$plots_pid" TERM 1; plots_pid=""; }
fi
if [ -x "$root/tools/uvms_summary.py" ] && [ -d "$out/csv" ]; then
  if [ -n "$summary_pid" ] && ! dead "$summary_pid" && printf 'go %s\n' "$wall" >&"$summary_fd"; then
    wait "$summary_pid"; summary_rc=$?
  else
    [ -z "$summary_pid" ] || wait "$summary_pid" 2>/dev/null
    /usr/bin/python3 "$root/tools/uvms_summary.py" --run "$out" --config "$config" --plant "$plant" --lcm-url "$url" \
      --wall-time "$wall" > "$out/logs/summary.log" 2>&1 {csv_fd}>&- {plots_fd}>&- {summary_fd}>&-
    summary_rc=$?
  fi
  summary_pid=""
  [ "$summary_rc" -eq 0 ] ||
    { echo "run_scenario.sh: error: summary failed:" >&2; tail -n 15 "$out/logs/summary.log" >&2
      [ -z "$plots_pid" ] || stop "$plots_pid" TERM; plots_pid=""; exit 1; }
else
  [ -z "$summary_pid" ] || { stop "$summary_pid" TERM 1; summary_pid=""; }
fi
if [ -n "$plots_pid" ]; then
  wait "$plots_pid"; plots_rc=$?; plots_pid=""
  [ "$plots_rc" -eq 0 ] ||
    { echo "run_scenario.sh: error: plots failed:" >&2; tail -n 15 "$out/logs/plots.log" >&2; exit 1; }
fi
if [ "$video" -eq 1 ] && [ -x "$build/tools/uvms_render" ]; then
  echo "run_scenario.sh: rendering $out/video.mp4 (logs/render.log)" >&2
  "$build/tools/uvms_render" "$out/run.lcm" --out "$out/video.mp4" --config "$config" --progress "$progress_mode" \
    > "$out/logs/render.log" 2>&1 &
  step_pid=$!; follow_progress "$out/logs/render.log" "$step_pid" 0.05
  wait "$step_pid" ||
    { echo "run_scenario.sh: error: uvms_render failed:" >&2; tail -n 15 "$out/logs/render.log" >&2; exit 1; }
fi
wait "${followers[@]}" 2>/dev/null
echo "run_scenario.sh: done in ${wall} s wall: $out"
exit "$final_rc"
