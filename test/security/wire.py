#!/usr/bin/python3
"""What a recorded run (lcm-logger format) carried, channel by channel: the number of messages,
how many of them end in an authentication trailer (common/bus auth.h; docs/ICD.md) and the
SHA-256 of their LCM payloads (trailers removed), so that two runs can be compared byte for
byte with and without authentication.

usage: wire.py LOG [--channel CH ...]   prints one line per channel:
  CHANNEL messages=N signed=S payload_sha256=HEX
"""
import hashlib
import importlib.util
import os
import struct
import sys

MAGIC_EVENT = 0xEDA1DA01

# The trailer's parser of the Python side of the bus (tools/python/uvms_coop/auth.py, standard
# library only), loaded by its path: the package itself needs the build's generated types.
_spec = importlib.util.spec_from_file_location(
    "uvms_coop_auth", os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools",
                                   "python", "uvms_coop", "auth.py"))
auth = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(auth)


def payload(data):
    """(payload, signed): the LCM payload of a datagram, without its trailer if it has one."""
    trailer = auth.parse_trailer(data)
    return (data, False) if trailer is None else (data[:trailer[2]], True)


def events(path):
    with open(path, "rb") as f:
        blob = f.read()
    off = 0
    while off + 28 <= len(blob):
        magic, _num, _ts, clen, dlen = struct.unpack_from(">IqqII", blob, off)
        if magic != MAGIC_EVENT:
            raise SystemExit(f"wire.py: {path}: no event header at byte {off}")
        off += 28
        if off + clen + dlen > len(blob):
            break  # a truncated last event (a log still being written)
        channel = blob[off:off + clen].decode()
        off += clen
        yield channel, blob[off:off + dlen]
        off += dlen


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    want = set()
    args = argv[2:]
    while args:
        if args[0] == "--channel" and len(args) > 1:
            want.add(args[1])
            args = args[2:]
        else:
            print(f"wire.py: error: unexpected argument '{args[0]}'", file=sys.stderr)
            return 2
    stats = {}
    for channel, data in events(argv[1]):
        if want and channel not in want:
            continue
        body, signed = payload(data)
        s = stats.setdefault(channel, [0, 0, hashlib.sha256()])
        s[0] += 1
        s[1] += signed
        s[2].update(struct.pack(">I", len(body)) + body)
    for channel in sorted(stats):
        n, signed, h = stats[channel]
        print(f"{channel} messages={n} signed={signed} payload_sha256={h.hexdigest()}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
