"""Progress of long work (renders, exports): a percentage and an ETA.

On a terminal one line is rewritten at most 5 times a second; otherwise (CI logs, files) a plain
line is printed at every tenth of the work, so that a log shows progress without a flood. The
wall clock is used here, in tools only; never in a controller.
"""

import sys
import time


class Progress:
    def __init__(self, name, total, unit="", scale=1.0, quiet=False, stream=None):
        self.name = name
        self.total = max(float(total), 1e-12)
        self.unit = unit
        self.scale = scale
        self.quiet = quiet
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.start = time.monotonic()
        self.last_print = 0.0
        self.last_tenth = -1

    def _text(self, done):
        frac = min(done / self.total, 1.0)
        elapsed = time.monotonic() - self.start
        eta = elapsed * (1.0 - frac) / frac if frac > 0 else float("nan")
        return "%s: %3.0f%% (%.1f of %.1f %s), %.0f s elapsed, ETA %s" % (
            self.name, 100.0 * frac, done * self.scale, self.total * self.scale, self.unit,
            elapsed, ("%.0f s" % eta) if eta == eta else "-")

    def update(self, done):
        if self.quiet:
            return
        now = time.monotonic()
        if self.tty:
            if now - self.last_print >= 0.2:
                self.stream.write("\r" + self._text(done) + "   ")
                self.stream.flush()
                self.last_print = now
        else:
            tenth = int(10.0 * done / self.total)
            if tenth > self.last_tenth and tenth < 10:
                self.last_tenth = tenth
                print(self._text(done), file=self.stream, flush=True)

    def done(self):
        if self.quiet:
            return
        if self.tty:
            self.stream.write("\r" + self._text(self.total) + "   \n")
        else:
            print(self._text(self.total), file=self.stream, flush=True)
