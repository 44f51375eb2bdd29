"""The balancer's desired-ZMP reference as it arrives in pieces ahead of simulated time.

Samples (time [s], desired ZMP (3,) [m] in the planned base_link frame) come in messages that
cover a chunk each; a later message replaces what was buffered from its first time on (as
reference chunks do). ``at(t)`` interpolates linearly; it is None where no sample lies within
``max_gap`` [s] (no plan: standing before the first trajectory, or a reference that stopped
coming), and the balancer then regulates about the referenced CoM's ground projection.
"""

import numpy as np

from .errors import InvalidReference


class BalancerReferenceBuffer:
    """Time-sorted desired-ZMP samples."""

    def __init__(self, max_gap=0.05):
        self.max_gap = float(max_gap)
        self._t = np.zeros(0)
        self._z = np.zeros((0, 3))

    def insert(self, times, zmp):
        """Add samples ``times`` (M,) [s] strictly increasing, ``zmp`` (M, 3) [m]."""
        t = np.asarray(times, float).reshape(-1)
        z = np.asarray(zmp, float)
        if t.size == 0 or z.shape != (t.size, 3):
            raise InvalidReference(f"balancer reference needs M >= 1 times and (M, 3) points, "
                                   f"got {t.shape} and {z.shape}")
        if not (np.isfinite(t).all() and np.isfinite(z).all()):
            raise InvalidReference("balancer reference has non-finite values")
        if (np.diff(t) <= 0.0).any():
            raise InvalidReference("balancer reference times are not increasing")
        keep = self._t < t[0]
        self._t = np.concatenate([self._t[keep], t])
        self._z = np.concatenate([self._z[keep], z])

    def discard_before(self, t):
        """Forget samples older than the last one at or before ``t`` [s]."""
        i = int(np.searchsorted(self._t, t, side="right")) - 1
        if i > 0:
            self._t, self._z = self._t[i:], self._z[i:]

    def at(self, t):
        """Desired ZMP (3,) [m] at ``t`` [s], or None."""
        if self._t.size == 0:
            return None
        i = int(np.searchsorted(self._t, t, side="right"))
        if i == 0:
            return None if self._t[0] - t > self.max_gap else self._z[0].copy()
        if i == self._t.size:
            return None if t - self._t[-1] > self.max_gap else self._z[-1].copy()
        t0, t1 = self._t[i - 1], self._t[i]
        if t1 - t0 > self.max_gap:
            return None
        s = (t - t0) / (t1 - t0)
        return (1.0 - s) * self._z[i - 1] + s * self._z[i]
