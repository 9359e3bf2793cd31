"""Helpers of the fault tests' checks: CSV tables and the receive times of an LCM log."""
import csv
import struct

SYNC = 0xEDA1DA01


def table(run, channel):
    """Rows of RUN/csv/CHANNEL.csv as dicts ([] if the channel never appeared)."""
    try:
        return list(csv.DictReader(open('%s/csv/%s.csv' % (run, channel))))
    except FileNotFoundError:
        return []


def log_events(path):
    """(channel, receive time [s], payload) of every event of an LCM log file, in order.
    Format: lcm.org "Log file format" (sync word, event number, timestamp, lengths)."""
    out = []
    with open(path, 'rb') as f:
        data = f.read()
    i = 0
    while i + 28 <= len(data):
        sync, _, t_us, clen, dlen = struct.unpack('>IqqII', data[i:i + 28])
        if sync != SYNC:
            raise ValueError('%s: no sync word at byte %d' % (path, i))
        channel = data[i + 28:i + 28 + clen].decode()
        payload = data[i + 28 + clen:i + 28 + clen + dlen]
        out.append((channel, t_us * 1e-6, payload))
        i += 28 + clen + dlen
    return out


def events(run, code, vehicle=None):
    """SIM_EVENT rows with this code (and vehicle)."""
    return [e for e in table(run, 'SIM_EVENT')
            if e['code'] == code and (vehicle is None or e['vehicle'] == vehicle)]


def t(row):
    return float(row['utime']) * 1e-6
