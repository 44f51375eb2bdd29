"""One live progress line for long runs on a terminal (the demo, the soak); quiet otherwise.

    demo  12.4 / 56.0 s sim  22 %  RTF 0.41  9 steps  0 falls

The line is rewritten in place (carriage return) at most every ``period`` seconds of wall
time, only when the stream is a terminal: in CI, or with the output piped into a file, nothing
is written. The real-time factor is simulated over wall time since the first update.
"""

import sys
import time

#: Rewrite the line at most this often [s, wall].
DEFAULT_PERIOD = 0.5


class ProgressLine:
    """A progress line on ``stream`` (stderr by default) for a run of ``total`` [s, sim time].

    Args:
        label: first word of the line (``demo``, ``soak``).
        total: simulated time of the whole run [s].
        stream: where to write; the line is shown only if it is a TTY (or ``enabled``).
        enabled: force on/off (default: ``stream.isatty()``).
        period: shortest time between two rewrites [s, wall].
        monotonic: wall clock [s] (injectable for tests).
    """

    def __init__(self, label, total, stream=None, enabled=None, period=DEFAULT_PERIOD,
                 monotonic=time.monotonic):
        self.label = label
        self.total = float(total)
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = enabled
        self.period = float(period)
        self._monotonic = monotonic
        self._start = None       # (wall, sim) of the first update
        self._last_write = None
        self._width = 0
        self.line = ""

    def format(self, done, steps, falls, rtf):
        share = 100.0 * done / self.total if self.total > 0 else 0.0
        rtf_text = f"{rtf:.2f}" if rtf is not None else "-"
        return (f"{self.label}  {done:5.1f} / {self.total:.1f} s sim  {share:3.0f} %  "
                f"RTF {rtf_text}  {steps} steps  {falls} falls")

    def due(self):
        """True when an update() now would rewrite the line (False whenever it is hidden):
        callers compute costly numbers only then."""
        if not self.enabled:
            return False
        return self._last_write is None or self._monotonic() - self._last_write >= self.period

    def update(self, done, steps=0, falls=0, force=False):
        """Simulated time ``done`` [s], steps and falls so far; rewrites the line when due."""
        now = self._monotonic()
        if self._start is None:
            self._start = (now, float(done))
        wall = now - self._start[0]
        rtf = (float(done) - self._start[1]) / wall if wall > 0 else None
        self.line = self.format(float(done), int(steps), int(falls), rtf)
        if not self.enabled:
            return
        if not force and self._last_write is not None and now - self._last_write < self.period:
            return
        self._last_write = now
        pad = " " * max(0, self._width - len(self.line))
        self._width = len(self.line)
        self.stream.write("\r" + self.line + pad)
        self.stream.flush()

    def close(self):
        """End the line (a newline after it), if one was shown."""
        if self.enabled and self._last_write is not None:
            self.stream.write("\n")
            self.stream.flush()
