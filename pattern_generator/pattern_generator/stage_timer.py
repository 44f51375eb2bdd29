"""Per-stage CPU time of one generation, for the profile (bench/profile.py).

Thread CPU time (``time.thread_time``), not wall time: on a machine shared with other jobs
a preempted stage would otherwise be charged for the others' time slices. Each ``lap``
costs well under a microsecond, so the generator always records its stages.
"""

import time


class StageTimer:
    """Accumulates CPU seconds per named stage; ``lap(name)`` charges the time since the
    previous lap (or the start) to ``name``."""

    def __init__(self):
        self.seconds = {}
        self._last = time.thread_time()

    def lap(self, name):
        now = time.thread_time()
        self.seconds[name] = self.seconds.get(name, 0.0) + (now - self._last)
        self._last = now
        return now
