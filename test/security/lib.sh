# Shared by the security tests (sourced): keys, the drop counts of a process's end-of-run line,
# and the intruder.

# setup SOURCE BUILD TMP: sets src, build, tmp (emptied), inject (the intruder binary).
setup() {
  src="$1"; build="$2"; tmp="$3"
  rm -rf "$tmp"; mkdir -p "$tmp"
  inject="$build/test/security/uvms_bus_inject"
  [ -x "$inject" ] || { echo "FAIL: $inject not built"; exit 1; }
  intruders=()
  trap 'for p in "${intruders[@]}"; do kill "$p" 2>/dev/null; done' EXIT
}

# make_key FILE [MODE]: 32 random bytes, mode 0600 (or MODE).
make_key() {
  ( umask 077 && head -c 32 /dev/urandom > "$1" )
  [ -z "${2:-}" ] || chmod "$2" "$1"
}

# drops LOG CHANNEL REASON: the count of CHANNEL REASON=N in LOG's "bus checks:" line (0 if none).
drops() {
  local line n
  line=$(grep -h ': bus checks: ' "$1" | tail -n 1)
  n=$(printf '%s\n' "$line" | grep -o "$2 $3=[0-9]*" | head -n 1 | cut -d= -f2)
  echo "${n:-0}"
}

# accepted LOG: the accepted count of LOG's "bus checks:" line (-1 if there is none).
accepted() {
  local n
  n=$(grep -h ': bus checks: ' "$1" | tail -n 1 | sed -n 's/.*bus checks: accepted \([0-9]*\),.*/\1/p')
  echo "${n:--1}"
}

# start_intruder LOG ARGS...: the intruder in the background; remembers its pid.
start_intruder() {
  local log="$1"; shift
  "$@" > "$log" 2>&1 &
  intruders+=($!)
}

# wait_listening: until every intruder started so far says it is listening (at most 20 s).
wait_listening() {
  local log
  for log in "$@"; do
    for _ in $(seq 1 400); do grep -q ': listening' "$log" 2>/dev/null && break; sleep 0.05; done
    grep -q ': listening' "$log" || { echo "FAIL: intruder not listening: $log"; cat "$log"; exit 1; }
  done
}

# dropped_all COUNT SENT: every forgery sent was dropped and counted (the intruders forge only up
# to tick 30 of 50, --last-tick, so that each one reaches a receiver still running).
dropped_all() { [ "$1" -eq "$2" ]; }

# stop_logger PID FILE: stops the logger PID (SIGINT, as run_scenario.sh does) once the
# processes whose messages it records have ended: stopped, it records what its socket still
# holds (a logger behind on a busy machine) and then writes FILE and exits.
stop_logger() {
  kill -INT "$1"; wait "$1"
}

# sent LOG: what the intruder says it sent.
sent() { sed -n 's/^uvms_bus_inject: sent \([0-9]*\) messages$/\1/p' "$1" | tail -n 1; }

# stop_intruders: SIGTERM would lose the "sent" line, so they run for a --duration; wait for them.
wait_intruders() {
  for p in "${intruders[@]}"; do wait "$p" 2>/dev/null; done
  intruders=()
}

# same_truth A B: SIM_TRUTH.csv of two run directories identical; prints the row count.
same_truth() {
  local a="$1/csv/SIM_TRUTH.csv" b="$2/csv/SIM_TRUTH.csv"
  [ -s "$a" ] && [ -s "$b" ] || { echo "FAIL: no SIM_TRUTH.csv in $1 or $2"; return 1; }
  if cmp -s "$a" "$b"; then
    echo "identical SIM_TRUTH: $(($(wc -l < "$a") - 1)) rows ($1, $2)"
  else
    echo "FAIL: SIM_TRUTH of $2 differs from $1:"; diff "$a" "$b" | head -4; return 1
  fi
}

# check NAME CONDITION...: prints "ok: NAME" or "FAIL: NAME" and counts failures in $failed.
failed=0
check() {
  local name="$1"; shift
  if "$@"; then echo "ok: $name"; else echo "FAIL: $name"; failed=$((failed + 1)); fi
}
