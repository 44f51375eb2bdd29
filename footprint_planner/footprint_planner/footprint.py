"""Plain data of the planner: foot poses, footprints (landings), the stance and the plan."""

import math
from dataclasses import dataclass, field

from .errors import InvalidStance

SIDES = ("l", "r")


def other_side(side):
    """'l' <-> 'r'."""
    return "r" if side == "l" else "l"


def side_sign(side):
    """+1 for the left foot (it lands on the +y side of the right one), -1 for the right."""
    return 1.0 if side == "l" else -1.0


@dataclass(frozen=True)
class FootPose:
    """Sole pose on the ground, frame ``odom``: x, y [m], yaw [rad]."""

    x: float
    y: float
    yaw: float

    def as_tuple(self):
        return (self.x, self.y, self.yaw)

    def is_finite(self):
        return all(math.isfinite(v) for v in self.as_tuple())


@dataclass(frozen=True)
class Footprint:
    """One planned landing: which foot, its sole pose in ``odom`` and when it lands.

    ``side`` 'l' or 'r'; ``x``, ``y`` [m] and ``yaw`` [rad] of the sole frame (``l_sole`` /
    ``r_sole``) in ``odom``; ``landing_time`` [s, sim time] is the end of this step's single
    support (the moment the foot touches down). See ``timing.py`` for how it is computed.
    """

    side: str
    x: float
    y: float
    yaw: float
    landing_time: float

    @property
    def pose(self):
        return FootPose(self.x, self.y, self.yaw)


@dataclass(frozen=True)
class Stance:
    """The feet at the connection time ``time`` = t2 [s] (mid double support) and who swings next.

    ``left``, ``right``: sole poses in ``odom``; ``swing_side``: the foot that moves first.
    Raises InvalidStance on a bad side or a non-finite value.
    """

    time: float
    swing_side: str
    left: FootPose
    right: FootPose

    def __post_init__(self):
        if self.swing_side not in SIDES:
            raise InvalidStance(f"swing_side must be 'l' or 'r', got {self.swing_side!r}")
        if not math.isfinite(self.time):
            raise InvalidStance(f"stance time must be finite, got {self.time!r}")
        for name, pose in (("left", self.left), ("right", self.right)):
            if not pose.is_finite():
                raise InvalidStance(f"{name} foot pose must be finite, got {pose.as_tuple()!r}")

    def pose_of(self, side):
        return self.left if side == "l" else self.right

    @property
    def support_side(self):
        return other_side(self.swing_side)

    @property
    def swing(self):
        return self.pose_of(self.swing_side)

    @property
    def support(self):
        return self.pose_of(self.support_side)


@dataclass(frozen=True)
class Plan:
    """The planner's answer to one request.

    ``footprints``: tuple of Footprint in landing order (3 when walking on, 1 = the stopping
    step alone, 2 = a closing step and the stopping step, 0 = nothing to do); ``warnings``:
    tuple of str, what was clamped or rejected (the node logs them, throttled);
    ``velocities``: the (vx, vy, yaw_rate) [m/s, rad/s] each moving step realises after
    conditioning (empty for the stopping step); ``step_durations`` [s] of every step, the
    stopping one included; ``step_cycle`` [s] the conditioned cycle used.
    """

    footprints: tuple
    warnings: tuple = ()
    velocities: tuple = ()
    step_durations: tuple = ()
    step_cycle: float = float("nan")
    info: dict = field(default_factory=dict, compare=False)
