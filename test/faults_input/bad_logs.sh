#!/usr/bin/env bash
# A truncated or corrupted log into every tool that reads one: uvms_log2csv, uvms_render and
# uvms_cmd_player --log read run.lcm; uvms_summary.py and uvms_plots.py read its CSV export.
# The log is a real one (a short paper_4uvms run through the processes); the damaged copies are
# made from it (cut at several places, bytes overwritten, lengths and event numbers broken,
# random bytes, empty, missing, a directory). Each tool must exit 2 with a message that names the
# file, and never die of a signal. Data bytes overwritten at random inside events (the framing
# intact) may still decode: there 0 is allowed too, a crash never.
# Usage: bad_logs.sh SOURCE BUILD TMP
set -u
src="$1"; build="$2"; tmp="$3"
rm -rf "$tmp"; mkdir -p "$tmp/bad"
config="$src/config/scenarios/paper_4uvms.yaml"
"$src/scripts/run_scenario.sh" "$config" --out "$tmp/run" --no-video --duration 3 \
  --lcm-url "udpm://239.255.76.67:17832?ttl=0" --build-dir "$build" > "$tmp/run.log" 2>&1 ||
  { echo "FAIL: the run failed:"; tail -n 20 "$tmp/run.log"; exit 1; }
# The damaged logs: NAME -> file in $tmp/bad (made from the real log).
/usr/bin/python3 - "$tmp/run/run.lcm" "$tmp/bad" <<'PY' || exit 1
import os, random, struct, sys
good, out = sys.argv[1], sys.argv[2]
d = bytes(open(good, 'rb').read())
events = []  # (offset, channel, data offset, data length)
pos = 0
while pos < len(d):
    magic, num, ts, cl, dl = struct.unpack('>IqqII', d[pos:pos + 28])
    events.append((pos, d[pos + 28:pos + 28 + cl].decode(), pos + 28 + cl, dl))
    pos += 28 + cl + dl
def first(channel):
    return next(e for e in events if e[1] == channel)
def put(name, b):
    open(os.path.join(out, name + '.lcm'), 'wb').write(bytes(b))
def patch(offset, raw):
    b = bytearray(d); b[offset:offset + len(raw)] = raw; return b
mid = events[len(events) // 2][0]
put('empty', b'')
put('header_only', d[:20])
put('cut_half', d[:len(d) // 2])
put('cut_last_event', d[:-5])
put('cut_inside_header', d[:mid + 13])
put('garbage', random.Random(1).randbytes(65536))
put('bad_magic_first', patch(0, b'\0\0\0\0'))
put('bad_magic_middle', patch(mid, b'LCM!'))
put('huge_data_length', patch(mid + 24, struct.pack('>I', 0x7fffffff)))
put('negative_data_length', patch(mid + 24, struct.pack('>I', 0x80000000)))
put('bad_channel_length', patch(mid + 20, struct.pack('>I', 5000)))
put('event_number_backwards', patch(mid + 4, struct.pack('>q', 0)))
def tenth(channel):  # not the first: that one decides a channel's type in uvms_log2csv
    return [e for e in events if e[1] == channel][10]
put('truth_fingerprint', patch(tenth('SIM_TRUTH')[2], b'\xde\xad\xbe\xef' * 2))
put('cmd_fingerprint', patch(tenth('UVMS1_CMD')[2], b'\xde\xad\xbe\xef' * 2))
# An array count beyond the datagram: LCM 1.3.1's decoder would allocate it (num_thrusters:
# 2^28 + 1 also overflows its size arithmetic and reads out of bounds).
put('cmd_huge_count', patch(tenth('UVMS1_CMD')[2] + 24, struct.pack('>i', 2**28 + 1)))
put('joints_huge_count', patch(tenth('UVMS1_JOINTS')[2] + 16, struct.pack('>i', 2**31 - 1)))
b = bytearray(d); rng = random.Random(2)
for _ in range(40):
    e = events[rng.randrange(len(events))]
    if e[3] > 16:
        p = e[2] + rng.randrange(e[3] - 8); b[p:p + 8] = rng.randbytes(8)
open(os.path.join(out, 'data_bytes_random.lcm'), 'wb').write(b)  # framing intact
print(f'{len(events)} events, {len(d)} bytes in the good log')
PY
mkdir -p "$tmp/bad/a_directory.lcm"
vehicles=UVMS0,UVMS1,UVMS2,UVMS3
fails=0 cases=0
# check TOOL FILE ALLOWED CMD...: exit code in ALLOWED (a list like "2" or "0 2"), no signal, and
# on exit 2 the message names FILE.
check() {
  local tool="$1" file="$2" allowed="$3"; shift 3
  local err rc
  err=$("$@" 2>&1 >/dev/null); rc=$?
  cases=$((cases + 1))
  if [ "$rc" -ge 128 ]; then echo "FAIL $tool $(basename "$file"): killed by signal $((rc - 128))"; fails=$((fails + 1)); return; fi
  if ! grep -qw -- "$rc" <<<"$allowed"; then
    echo "FAIL $tool $(basename "$file"): exit $rc, expected $allowed: $err"; fails=$((fails + 1)); return
  fi
  if [ "$rc" -eq 2 ] && ! grep -qF -- "$file" <<<"$err"; then
    echo "FAIL $tool $(basename "$file"): the message does not name $file: $err"; fails=$((fails + 1)); return
  fi
  echo "ok   $tool $(basename "$file"): exit $rc: $(grep -m1 -i 'error' <<<"$err" | cut -c1-200)"
}
# A tool may succeed where the damage is in a channel it does not read (uvms_render reads only
# SIM_TRUTH, uvms_cmd_player only the <V>_CMD); a log the player can read starts playing: no
# plant here, so it stops after 1 s (exit 4).
for f in "$tmp"/bad/*.lcm "$tmp/bad/missing.lcm"; do
  all=2 render=2 player=2
  case "$f" in
    *data_bytes_random*) all="0 2" render="0 2" player="2 4" ;;
    *cmd_fingerprint*|*cmd_huge_count*) render="0 2" ;;
    *joints_huge_count*) render="0 2" player="2 4" ;;
    *truth_fingerprint*) player="2 4" ;;
  esac
  check uvms_log2csv "$f" "$all" "$build/tools/uvms_log2csv" "$f" "$tmp/csv_out"
  check uvms_render "$f" "$render" "$build/tools/uvms_render" "$f" --out "$tmp/v.mp4" --config "$config" \
    --width 64 --height 48 --fps 1 --quiet
  check uvms_cmd_player "$f" "$player" "$build/tools/uvms_cmd_player" --vehicles "$vehicles" --log "$f" \
    --lcm-url "udpm://239.255.76.67:17833?ttl=0" --idle-timeout 1
done
# The Python tools read the CSV export: damaged copies of the run directory.
damage() {  # NAME: a copy of the run with csv/SIM_TRUTH.csv (or a CTRL CSV) damaged; prints its path
  local d="$tmp/csvbad/$1" t
  rm -rf "$d"; mkdir -p "$d"; cp -r "$tmp/run/csv" "$d/csv"
  t="$d/csv/SIM_TRUTH.csv"
  case "$1" in
    truth_cut_mid_row) head -c $(( $(stat -c %s "$t") / 2 )) "$tmp/run/csv/SIM_TRUTH.csv" > "$t" ;;
    truth_garbage) head -c 20000 /dev/urandom > "$t" ;;
    truth_empty) : > "$t" ;;
    truth_header_only) head -n 1 "$tmp/run/csv/SIM_TRUTH.csv" > "$t" ;;
    truth_missing) rm "$t" ;;
    truth_text_in_numbers) sed -i '5s/^[0-9]*,/oops,/' "$t" ;;
    ctrl_cut) head -c 3000 "$tmp/run/csv/UVMS1_CTRL.csv" > "$d/csv/UVMS1_CTRL.csv" ;;
  esac
  echo "$d"
}
for name in truth_cut_mid_row truth_garbage truth_empty truth_header_only truth_missing \
            truth_text_in_numbers ctrl_cut; do
  d=$(damage "$name")
  f="$d/csv/SIM_TRUTH.csv"; [ "$name" = ctrl_cut ] && f="$d/csv/UVMS1_CTRL.csv"
  check uvms_summary.py "$f" 2 /usr/bin/python3 "$src/tools/uvms_summary.py" --run "$d" --config "$config" --wall-time 1
  check uvms_plots.py "$f" 2 /usr/bin/python3 "$src/tools/uvms_plots.py" --run "$d" --config "$config"
done
echo "$cases cases, $fails failed"
[ "$fails" -eq 0 ]
