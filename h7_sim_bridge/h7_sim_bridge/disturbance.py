"""External wrenches (pushes) on links of the simulated robot, a pure schedule.

A push is a force [N] and a torque [N m] in ``odom``, applied at the link's centre of mass
from ``start`` for ``duration`` [s]. ``active(t)`` returns the pushes acting at sim time t.
Bad pushes raise InvalidDisturbance with the offending value; nothing is applied then.
"""

from dataclasses import dataclass

import numpy as np

from .errors import SimBridgeError

#: Largest accepted force [N] (above: a typo, not a push).
MAX_FORCE = 2000.0
#: Largest accepted torque [N m].
MAX_TORQUE = 2000.0


class InvalidDisturbance(SimBridgeError):
    """A push with a non-finite or too large value, or a bad duration."""


@dataclass(frozen=True)
class Push:
    """force, torque: (3,) in odom [N], [N m]; link: link name; start, duration [s]."""

    link: str
    force: np.ndarray
    torque: np.ndarray
    start: float
    duration: float

    @property
    def impulse(self):
        """Linear impulse [N s]."""
        return float(np.linalg.norm(self.force) * self.duration)


def make_push(link, force, torque, start, duration):
    """A validated Push (raises InvalidDisturbance)."""
    f = np.asarray(force, float).reshape(-1)
    t = np.asarray(torque, float).reshape(-1)
    if f.shape != (3,) or t.shape != (3,) or not (np.isfinite(f).all() and np.isfinite(t).all()):
        raise InvalidDisturbance(f"push force/torque must be 3 finite values each, got "
                                 f"{force!r}, {torque!r}")
    if np.linalg.norm(f) > MAX_FORCE:
        raise InvalidDisturbance(f"push force {np.linalg.norm(f):.1f} N exceeds {MAX_FORCE} N")
    if np.linalg.norm(t) > MAX_TORQUE:
        raise InvalidDisturbance(f"push torque {np.linalg.norm(t):.1f} N m exceeds "
                                 f"{MAX_TORQUE} N m")
    if not (np.isfinite(duration) and 0.0 < duration <= 10.0):
        raise InvalidDisturbance(f"push duration must be in (0, 10] s, got {duration!r}")
    if not np.isfinite(start):
        raise InvalidDisturbance(f"push start must be finite, got {start!r}")
    return Push(str(link), f, t, float(start), float(duration))


class PushSchedule:
    """Pushes not yet over; ``active(t)`` also forgets the finished ones."""

    def __init__(self):
        self._pushes = []

    def add(self, push):
        self._pushes.append(push)

    def clear(self):
        self._pushes = []

    def __bool__(self):
        return bool(self._pushes)

    def active(self, t):
        """Pushes acting at sim time ``t`` [s] (start <= t < start + duration)."""
        self._pushes = [p for p in self._pushes if t < p.start + p.duration - 1e-12]
        return [p for p in self._pushes if p.start - 1e-12 <= t]
