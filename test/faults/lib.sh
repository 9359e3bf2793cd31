# Shared by the fault tests (sourced): start a run in the background, find its processes, wait
# for it to make progress.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"   # test/faults (faults.py)

# setup SOURCE BUILD TMP: sets src, build, tmp (emptied) and run="$tmp/run".
setup() {
  src="$1"; build="$2"; tmp="$3"; run="$tmp/run"
  rm -rf "$tmp"; mkdir -p "$tmp"
}

# scenario_with NAME BASE YAML: writes $tmp/NAME.yaml, which includes config/scenarios/BASE.yaml
# and adds YAML (flow-style top-level keys, e.g. "sim: {lockstep: {on_lost: failsafe}}").
scenario_with() {
  printf 'include: [%s]\n%s\n' "$src/config/scenarios/$2.yaml" "$3" > "$tmp/$1.yaml"
  echo "$tmp/$1.yaml"
}

# start_run OUT CONFIG [run_scenario options]: run_scenario.sh in the background (stdout and
# stderr into OUT.log); sets run_pid.
start_run() {
  local out="$1" cfg="$2"; shift 2
  "$src/scripts/run_scenario.sh" "$cfg" --out "$out" --no-video --build-dir "$build" "$@" \
    > "$out.log" 2>&1 &
  run_pid=$!
}

# pid_of OUT NAME: the pid of process NAME (as in OUT/pids.txt, e.g. "uvms_plant",
# "uvms_ctrl --vehicle UVMS1"); waits up to 60 s for it to be started.
pid_of() {
  local p
  for _ in $(seq 1 600); do
    p=$(awk -v n="$2" '{pid = $1; $1 = ""; sub(/^ /, ""); if ($0 == n) print pid}' "$1/pids.txt" 2>/dev/null)
    [ -n "$p" ] && { echo "$p"; return 0; }
    sleep 0.1
  done
  echo "FAIL: $2 not started (no line in $1/pids.txt)" >&2
  return 1
}

# wait_for_log OUT BYTES: waits (up to 120 s) until OUT/run.lcm holds BYTES, i.e. the run has
# gone some way (a 2-UVMS tick is about 4.5 kB of log).
wait_for_log() {
  for _ in $(seq 1 1200); do
    [ "$(stat -c %s "$1/run.lcm" 2>/dev/null || echo 0)" -ge "$2" ] && return 0
    kill -0 "$run_pid" 2>/dev/null || break
    sleep 0.1
  done
  echo "FAIL: $1/run.lcm did not reach $2 bytes"; tail -n 20 "$1.log"; return 1
}

# wait_for_text FILE TEXT: waits (up to 60 s) until FILE contains TEXT.
wait_for_text() {
  for _ in $(seq 1 600); do
    grep -q "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  echo "FAIL: '$2' never appeared in $1"; return 1
}

# all_dead OUT [SECONDS]: every process in OUT/pids.txt is gone (no live process with that pid
# whose command line names the run's LCM URL or OUT: the bus processes and the exports), waiting
# up to SECONDS (default 0) for the last ones to end.
all_dead() {
  local pid name url cmd left waits
  url=$(cat "$1/lcm_url.txt")
  waits=$(( ${2:-0} * 10 ))
  while :; do
    left=()
    while read -r pid name; do
      [ -e "/proc/$pid" ] || continue
      [ "$(awk '{ print $3 }' "/proc/$pid/stat" 2>/dev/null)" = Z ] && continue
      cmd=$(tr '\0' ' ' < "/proc/$pid/cmdline" 2>/dev/null)
      case "$cmd" in *"$url"*|*"$1"*) left+=("$name (pid $pid)") ;; esac
    done < "$1/pids.txt"
    [ ${#left[@]} -eq 0 ] || [ "$waits" -le 0 ] && break
    waits=$(( waits - 1 ))
    sleep 0.1
  done
  for name in "${left[@]}"; do echo "FAIL: $name is still alive after run_scenario.sh ended"; done
  [ ${#left[@]} -eq 0 ] && echo "all $(grep -c . "$1/pids.txt") processes of the run are gone"
  [ ${#left[@]} -eq 0 ]
}
