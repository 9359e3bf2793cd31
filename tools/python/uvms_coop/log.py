"""Reading a recorded run.lcm with the generated Python types.

Every message on the bus starts with its type's 8-byte LCM fingerprint, so a message is decoded
by that fingerprint, whatever its channel is called: the reader needs no channel table and
skips what is not a `uvms` type (the self-test channels are not in a recording anyway). Bytes
after the message (none today) are ignored, as LCM's own decoders do.

The log file format is LCM's; it is read with LCM's own Python module (`lcm.EventLog`,
from PyPI: scripts/requirements-pypi.txt, installed into .venv by scripts/install_deps.sh).
"""

import importlib
import inspect

import uvms  # the generated types (build/python/uvms)


def _types():
    table = {}
    for name, cls in inspect.getmembers(uvms, inspect.isclass):
        if hasattr(cls, "_get_packed_fingerprint"):
            table[cls._get_packed_fingerprint()] = cls
    return table


TYPES = _types()
"""fingerprint (8 bytes) -> generated class, for every type of package uvms."""


def type_of(data):
    """The generated class of an encoded message, or None if it is not a uvms type."""
    return TYPES.get(bytes(data[:8]))


def decode(data):
    """Decodes one message of any uvms type; None if its fingerprint is not one of ours.
    Boolean arrays come back as lists (lcm-gen's Python decoder makes them `map` objects, which
    can be read once and are not JSON: e.g. dvl_t.beam_valid, usbl_t.fix_valid)."""
    cls = type_of(data)
    if cls is None:
        return None
    msg = cls.decode(bytes(data))
    for name in cls.__slots__:
        value = getattr(msg, name)
        if isinstance(value, map):
            setattr(msg, name, list(value))
    return msg


def open_log(path):
    """LCM's lcm.EventLog of the log at `path`, opened for reading."""
    try:
        lcm = importlib.import_module("lcm")
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(
            "uvms_coop: LCM's Python module is not importable (%s); run scripts/install_deps.sh "
            "and use the project's .venv/bin/python" % e) from e
    return lcm.EventLog(str(path), "r")


def read_log(path, channels=None):
    """Yields (channel, msg, log_timestamp_us) for every uvms message of the log at `path`,
    in recorded order. `channels`: an iterable of channel names to keep (default all).
    log_timestamp_us is the logger's receive time (wall clock), not simulation time: use the
    messages' own `utime` for that."""
    keep = set(channels) if channels is not None else None
    log = open_log(path)
    try:
        for event in log:
            if keep is not None and event.channel not in keep:
                continue
            msg = decode(event.data)
            if msg is not None:
                yield event.channel, msg, event.timestamp
    finally:
        log.close()


def channel_counts(path, ours_only=False):
    """{channel: number of events} of the log at `path`: every channel, our types or not, or
    with `ours_only` the messages of a uvms type only (by fingerprint, nothing decoded)."""
    counts = {}
    log = open_log(path)
    try:
        for event in log:
            if ours_only and type_of(event.data) is None:
                continue
            counts[event.channel] = counts.get(event.channel, 0) + 1
    finally:
        log.close()
    return counts


def fields(msg):
    """The field names of a decoded message, in declaration order."""
    return list(type(msg).__slots__)
