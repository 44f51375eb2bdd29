"""Keyboard teleop core: the teleop_twist_keyboard layout -> torso velocity (no ROS here).

Layout (as teleop_twist_keyboard; shift = holonomic, side steps)::

    u    i    o        U    I    O
    j    k    l        J    K    L
    m    ,    .        M    <    >

``i``/``,`` forward/backward, ``j``/``l`` turn left/right, ``u o m .`` forward/backward while
turning; shifted: ``J``/``L`` step left/right, ``U O M >`` diagonal. ``q``/``z`` scale both
speeds by ``speed_step`` up/down, ``w``/``x`` only the linear speed, ``e``/``c`` only the turn
rate. ``k``, ``K``, space and any other key stop. A key sets the motion until another key, or
until no key came for ``key_timeout`` [s] (dead-man: zero).
"""

import math
from dataclasses import dataclass

from .errors import InvalidParameter

#: key -> (forward, sideward, turn) direction, each -1, 0 or +1.
MOVE_BINDINGS = {
    "i": (1, 0, 0), "o": (1, 0, -1), "j": (0, 0, 1), "l": (0, 0, -1),
    "u": (1, 0, 1), ",": (-1, 0, 0), ".": (-1, 0, 1), "m": (-1, 0, -1),
    "O": (1, -1, 0), "I": (1, 0, 0), "J": (0, 1, 0), "L": (0, -1, 0),
    "U": (1, 1, 0), "<": (-1, 0, 0), ">": (-1, -1, 0), "M": (-1, 1, 0),
}
#: key -> (linear factor exponent, turn factor exponent): speed_step ** exponent.
SPEED_BINDINGS = {"q": (1, 1), "z": (-1, -1), "w": (1, 0), "x": (-1, 0), "e": (0, 1),
                  "c": (0, -1)}
STOP_KEYS = ("k", "K", " ")


@dataclass(frozen=True)
class KeyboardSettings:
    """Keyboard teleop parameters [m/s, rad/s, s, Hz].

    ``speed``/``turn``: the initial linear speed and turn rate; ``max_speed``/``max_turn`` their
    ceilings (the planner's command limits), ``min_speed``/``min_turn`` their floors;
    ``speed_step``: factor of one q/z/w/x/e/c press; ``key_timeout``: dead-man;
    ``publish_rate``: /cmd_vel rate.
    """

    speed: float = 0.1
    turn: float = 0.2
    max_speed: float = 0.25
    max_turn: float = 0.3
    min_speed: float = 0.01
    min_turn: float = 0.02
    speed_step: float = 1.1
    key_timeout: float = 1.0
    publish_rate: float = 10.0

    def __post_init__(self):
        for name, value in self.__dict__.items():
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
                raise InvalidParameter(name, value, "must be a finite number > 0")
        if self.speed_step <= 1.0:
            raise InvalidParameter("speed_step", self.speed_step, "must be > 1")
        if not (self.min_speed <= self.speed <= self.max_speed):
            raise InvalidParameter("speed", self.speed, "must lie in [min_speed, max_speed]")
        if not (self.min_turn <= self.turn <= self.max_turn):
            raise InvalidParameter("turn", self.turn, "must lie in [min_turn, max_turn]")


class KeyboardTeleop:
    """State of the keyboard teleop: direction, speed scales and the time of the last key."""

    def __init__(self, settings=None):
        self.settings = settings or KeyboardSettings()
        self.speed = self.settings.speed
        self.turn = self.settings.turn
        self.direction = (0, 0, 0)
        self.last_key_time = None

    def press(self, key, now):
        """Apply one key at time ``now`` [s]; returns a short description of what it did."""
        st = self.settings
        self.last_key_time = now
        if key in MOVE_BINDINGS:
            self.direction = MOVE_BINDINGS[key]
            return f"move {self.direction}"
        if key in SPEED_BINDINGS:
            lin, ang = SPEED_BINDINGS[key]
            self.speed = min(max(self.speed * st.speed_step ** lin, st.min_speed), st.max_speed)
            self.turn = min(max(self.turn * st.speed_step ** ang, st.min_turn), st.max_turn)
            return f"speed {self.speed:.3f} m/s, turn {self.turn:.3f} rad/s"
        self.direction = (0, 0, 0)
        return "stop"

    def expired(self, now):
        """True when no key came for key_timeout [s] (or none ever came)."""
        return self.last_key_time is None or now - self.last_key_time > self.settings.key_timeout

    def twist(self, now):
        """(vx, vy [m/s], yaw rate [rad/s]) in force at ``now`` [s] (zero when expired)."""
        if self.expired(now):
            self.direction = (0, 0, 0)
        fx, fy, fw = self.direction
        return (fx * self.speed + 0.0, fy * self.speed + 0.0, fw * self.turn + 0.0)
