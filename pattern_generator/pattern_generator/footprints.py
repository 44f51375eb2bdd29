"""Footprints and steps: the plain data the generator is given (paper section 3.3, item 1)."""

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidFootprint

SIDES = ("l", "r")


def other(side):
    """The other foot: 'l' <-> 'r'."""
    return "r" if side == "l" else "l"


@dataclass(frozen=True)
class Footprint:
    """Where a sole lands: ``side`` 'l'/'r', sole-centre position ``x``, ``y`` [m] and ``yaw``
    [rad] in odom (the sole is flat on the ground, z = 0)."""

    side: str
    x: float
    y: float
    yaw: float

    def __post_init__(self):
        if self.side not in SIDES:
            raise InvalidFootprint(f"footprint side must be 'l' or 'r', got {self.side!r}")
        for name in ("x", "y", "yaw"):
            if not math.isfinite(getattr(self, name)):
                raise InvalidFootprint(f"footprint {name} is not finite: {getattr(self, name)}")

    @property
    def xy(self):
        return np.array([self.x, self.y])


@dataclass(frozen=True)
class Step:
    """One step: the swing foot lands on ``footprint`` after ``single_support`` [s], then both
    feet are on the ground for ``double_support`` [s]. ``zmp``: (2,) [m, odom] where the
    desired ZMP sits while that foot supports, default (None) its sole centre (moved
    GeneratorConfig.zmp_offset_x forward); a landing moved after a push keeps the ZMP of the
    plan it replaces this way."""

    footprint: Footprint
    single_support: float
    double_support: float
    zmp: tuple = None

    def __post_init__(self):
        for name in ("single_support", "double_support"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InvalidFootprint(f"step {name} must be a positive duration, got {v}")
        if self.zmp is not None and not (np.shape(self.zmp) == (2,)
                                         and np.all(np.isfinite(self.zmp))):
            raise InvalidFootprint(f"step zmp must be 2 finite coordinates, got {self.zmp!r}")


def wrap_angle(a):
    """Angle(s) wrapped to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi
