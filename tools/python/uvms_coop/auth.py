"""The authenticated bus for Python processes (docs/SECURITY.md; the trailer: docs/ICD.md,
"Authenticated bus"), the same rules as the C++ side (common/bus/include/uvms/bus/auth.h).

Every message a process publishes carries, after its LCM payload,

    sender id (n bytes, ASCII) || n (u8) || seq (u64, big-endian)
    || HMAC-SHA256(key, "uvms-bus-auth-1" || u8 len(channel) || channel || n || sender id
                   || seq || payload) (32 bytes) || "UVA1"

The HMAC is Python's own (`hmac`, `hashlib`), compared in constant time
(`hmac.compare_digest`). A receiver drops a message whose trailer is missing or malformed,
whose code does not match, whose sender is not the channel's owner, or whose seq is not above
the last one it accepted from that sender on that channel (a replay).

    auth = BusAuth(read_bus_key_file(path), ctrl_sender("UVMS0"))
    wire = auth.sign("UVMS0_CMD", payload)
    ok, payload_or_reason, sender = auth.verify("SIM_TICK", data)
"""

import hashlib
import hmac
import os
import stat
import struct
import time

DOMAIN = b"uvms-bus-auth-1"
MAGIC = b"UVA1"
MAC_BYTES = 32
FIXED_BYTES = 1 + 8 + MAC_BYTES + len(MAGIC)
MAX_SENDER_BYTES = 64
KEY_MIN_BYTES, KEY_MAX_BYTES = 32, 4096
_HINT = (" (a bus key file holds 32 to 4096 random bytes, readable by its owner only; make one "
         "with 'umask 077; head -c 32 /dev/urandom > FILE', or let scripts/run_scenario.sh "
         "--bus-key new make it)")


class BusKeyError(ValueError):
    """A bus key file that cannot be used; the text names the file and the fix."""


def read_bus_key_file(path):
    """The key in `path`: a regular file of 32..4096 bytes that neither group nor others may
    read or write (mode 0600 or 0400), as the C++ side's ReadBusKeyFile requires."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except OSError as e:
        raise BusKeyError("bus key file '%s' cannot be opened: %s%s" % (path, e.strerror, _HINT))
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise BusKeyError("bus key file '%s' is not a regular file%s" % (path, _HINT))
        if st.st_mode & 0o077:
            raise BusKeyError("bus key file '%s' has mode %04o: group or others may read or "
                              "write it, so the key is not secret; run 'chmod 600 %s' (and make "
                              "a new key if others may have read it)"
                              % (path, st.st_mode & 0o7777, path))
        if not KEY_MIN_BYTES <= st.st_size <= KEY_MAX_BYTES:
            raise BusKeyError("bus key file '%s' holds %d bytes, expected 32 to 4096%s"
                              % (path, st.st_size, _HINT))
        key = b""
        while len(key) < st.st_size:
            chunk = os.read(fd, st.st_size - len(key))
            if not chunk:
                raise BusKeyError("bus key file '%s': read failed after %d bytes" % (path, len(key)))
            key += chunk
        return key
    finally:
        os.close(fd)


def plant_sender():
    return "plant"


def ctrl_sender(vehicle):
    return "ctrl:" + vehicle


def nav_sender(vehicle):
    return "nav:" + vehicle


def channel_owners(channel):
    """The senders that may publish on `channel` (docs/ICD.md); empty: any key holder."""
    if channel in ("SIM_TICK", "SIM_TRUTH", "SIM_MODEM_GEOMETRY"):
        return ["plant"]
    for suffix, owners in (("_NAV_STATUS", lambda v: [nav_sender(v)]),
                           ("_MODEM_TX", lambda v: [ctrl_sender(v)]),
                           ("_MODEM_RX", lambda v: ["acomms"]),
                           ("_CMD", lambda v: [ctrl_sender(v)]),
                           ("_CTRL", lambda v: [ctrl_sender(v)]),
                           ("_NAV", lambda v: ["plant", nav_sender(v)])):
        if channel.endswith(suffix) and len(channel) > len(suffix):
            return owners(channel[:-len(suffix)])
    for suffix in ("_FT", "_JOINTS", "_IMU", "_DVL", "_DEPTH", "_AHRS", "_USBL"):
        if channel.endswith(suffix) and len(channel) > len(suffix):
            return ["plant"]
    return []


def parse_trailer(data):
    """(sender, seq, payload size, mac) of a datagram's trailer, or None if it has none."""
    size = len(data)
    if size < FIXED_BYTES or data[size - len(MAGIC):] != MAGIC:
        return None
    mac_at = size - len(MAGIC) - MAC_BYTES
    seq_at = mac_at - 8
    n = data[seq_at - 1]
    if n == 0 or n > MAX_SENDER_BYTES or size < FIXED_BYTES + n:
        return None
    payload = size - FIXED_BYTES - n
    try:
        sender = bytes(data[payload:payload + n]).decode("ascii")
    except UnicodeDecodeError:
        return None
    seq = struct.unpack(">Q", bytes(data[seq_at:seq_at + 8]))[0]
    return sender, seq, payload, bytes(data[mac_at:mac_at + MAC_BYTES])


class BusAuth:
    """One process's key, sender id and sequence numbers, and the newest seq it accepted per
    (channel, sender)."""

    def __init__(self, key, sender, first_seq=0):
        if len(key) < KEY_MIN_BYTES:
            raise ValueError("bus key: %d bytes, expected at least 32" % len(key))
        if not sender or len(sender) > MAX_SENDER_BYTES or not all(33 <= ord(c) < 127 for c in sender):
            raise ValueError("bus sender id '%s': expected 1 to 64 printable ASCII characters, "
                             "no spaces" % sender)
        self._keyed = hmac.new(bytes(key), digestmod=hashlib.sha256)
        self.sender = sender
        # Above a restarted predecessor's numbers: the start time in microseconds since 1970.
        self.next_seq = first_seq or int(time.time() * 1e6)
        self._newest = {}
        self.accepted = 0
        self.dropped = {}

    def mac(self, channel, sender, seq, payload):
        ch = channel.encode("ascii")[:255]
        sn = sender.encode("ascii")
        m = self._keyed.copy()
        m.update(DOMAIN + bytes([len(ch)]) + ch + bytes([len(sn)]) + sn + struct.pack(">Q", seq))
        m.update(payload)
        return m.digest()

    def sign(self, channel, payload):
        """payload || trailer, signed as this process."""
        seq = self.next_seq
        self.next_seq += 1
        sn = self.sender.encode("ascii")
        return (bytes(payload) + sn + bytes([len(sn)]) + struct.pack(">Q", seq)
                + self.mac(channel, self.sender, seq, payload) + MAGIC)

    def verify(self, channel, data):
        """(True, payload, sender) for a message to accept, else (False, reason, sender or None)
        with reason one of no_trailer, bad_mac, wrong_sender, replay (counted in `dropped`)."""
        t = parse_trailer(data)
        if t is None:
            return self._drop(channel, "no_trailer", None)
        sender, seq, size, code = t
        payload = bytes(data[:size])
        if not hmac.compare_digest(self.mac(channel, sender, seq, payload), code):
            return self._drop(channel, "bad_mac", sender)
        owners = channel_owners(channel)
        if owners and sender not in owners:
            return self._drop(channel, "wrong_sender", sender)
        last = self._newest.get((channel, sender))
        if last is not None and seq <= last:
            return self._drop(channel, "replay", sender)
        self._newest[(channel, sender)] = seq
        self.accepted += 1
        return True, payload, sender

    def _drop(self, channel, reason, sender):
        key = (channel, reason)
        self.dropped[key] = self.dropped.get(key, 0) + 1
        return False, reason, sender

    def summary(self):
        """'accepted N, dropped M (CH reason=K, ...)', as the C++ processes' end line."""
        total = sum(self.dropped.values())
        text = "accepted %d, dropped %d" % (self.accepted, total)
        if self.dropped:
            text += " (" + ", ".join("%s %s=%d" % (ch, r, n)
                                     for (ch, r), n in sorted(self.dropped.items())) + ")"
        return text
