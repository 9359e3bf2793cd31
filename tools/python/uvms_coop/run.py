"""A run directory of scripts/run_scenario.sh as Python objects and numpy arrays.

    from uvms_coop import Run
    run = Run("out/paper")
    truth = run.series("SIM_TRUTH")          # {field: numpy array, first axis = message}
    t = truth["utime"] * 1e-6                # simulation time [s]
    p = truth["object_position"]             # (n, 3) [m], NED
    run.summary["claims"], run.truth["vehicles"], run.config["vehicles"]

Fields keep the names and units of docs/ICD.md. A fixed-size or fixed-count array field becomes
an array with one more axis (e.g. truth_t.vehicle_position: (n, N+1, 3)); a field whose length
changes between messages stays a list of arrays; strings stay lists.
"""

import json
import os

import numpy as np

from .log import channel_counts, read_log


class Run:
    """The files of one run directory. JSON files are read when first used; a missing one is
    None (e.g. summary.json of a --log-only run)."""

    def __init__(self, directory):
        self.dir = os.fspath(directory)
        if not os.path.isdir(self.dir):
            raise FileNotFoundError("uvms_coop.Run: %s is not a directory" % self.dir)
        self.log_path = os.path.join(self.dir, "run.lcm")
        self._json = {}
        self._series = {}

    def _load(self, name):
        if name not in self._json:
            path = os.path.join(self.dir, name)
            self._json[name] = None
            if os.path.exists(path):
                with open(path) as f:
                    self._json[name] = json.load(f)
        return self._json[name]

    @property
    def config(self):
        """config.json: the merged scenario the run used (truth and belief sections)."""
        return self._load("config.json")

    @property
    def belief(self):
        """belief.json: what every controller and navigation process was given."""
        return self._load("belief.json")

    @property
    def truth(self):
        """truth.json: the simulated dynamic parameters and hardware faults."""
        return self._load("truth.json")

    @property
    def summary(self):
        """summary.json: the run's figures and the paper's claims (tools/uvms_summary.py)."""
        return self._load("summary.json")

    def channels(self):
        """The channels in run.lcm with uvms messages, and their message counts."""
        return channel_counts(self.log_path, ours_only=True)

    def messages(self, channel):
        """The decoded messages of one channel, in recorded order."""
        return [msg for _c, msg, _t in read_log(self.log_path, [channel])]

    def series(self, channel):
        """{field: numpy array} of every message on `channel` (cached). Raises KeyError if
        the log holds no message on it."""
        if channel not in self._series:
            msgs = self.messages(channel)
            if not msgs:
                raise KeyError("uvms_coop.Run: no message on channel %s in %s"
                               % (channel, self.log_path))
            self._series[channel] = to_arrays(msgs)
        return self._series[channel]

    def final_object_pose(self):
        """(position [m], rpy [rad]) of the object in the last SIM_TRUTH message."""
        truth = self.series("SIM_TRUTH")
        return truth["object_position"][-1], truth["object_rpy"][-1]


def to_arrays(msgs):
    """Messages of one type -> {field: numpy array (or list, see the module comment)}."""
    out = {}
    for name in type(msgs[0]).__slots__:
        values = [getattr(m, name) for m in msgs]
        first = values[0]
        if isinstance(first, (str, bytes)):
            out[name] = values
            continue
        if isinstance(first, (list, tuple)) and first and isinstance(first[0], (str, bytes)):
            out[name] = values
            continue
        try:
            out[name] = np.array(values, dtype=float if _is_float(first) else None)
        except ValueError:  # lengths differ between messages
            out[name] = [np.array(v) for v in values]
    return out


def _is_float(value):
    while isinstance(value, (list, tuple)):
        if not value:
            return False
        value = value[0]
    return isinstance(value, float)
