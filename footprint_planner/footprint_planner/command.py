"""Conditioning of the commanded torso motion: sanitising, clamping, dead band, acceleration.

The command is the desired torso velocity in the robot's (``base_link``) frame: vx, vy [m/s],
yaw rate [rad/s], plus the step cycle [s]. What is accepted, clamped and rejected:

* non-finite components (NaN, inf) -> the whole velocity is rejected: zero command;
* |vx|, |vy| above ``reject_speed`` or |yaw rate| above ``reject_yaw_rate`` -> rejected as a
  glitch: zero command (a teleop bug, not a wish to run);
* otherwise each component is clamped to its limit (``max_forward_speed``,
  ``max_backward_speed``, ``max_sideward_speed``, ``max_yaw_rate``);
* all components inside the dead band -> zero command;
* the step cycle: non-finite -> the previous valid one (or the default); outside
  [min_step_cycle, max_step_cycle] -> clamped.

Every rejection or clamp adds a warning string to the result.
"""

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidParameter


@dataclass(frozen=True)
class CommandLimits:
    """Limits of the commanded velocity [m/s, rad/s], acceleration [m/s^2, rad/s^2], dead band."""

    max_forward_speed: float = 0.25
    max_backward_speed: float = 0.10
    max_sideward_speed: float = 0.10
    max_yaw_rate: float = 0.30
    reject_speed: float = 5.0
    reject_yaw_rate: float = 10.0
    max_linear_accel: float = 0.10
    max_yaw_accel: float = 0.20
    deadband_linear: float = 0.01
    deadband_yaw: float = 0.02

    def __post_init__(self):
        for name, value in self.__dict__.items():
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
                raise InvalidParameter(name, value, "must be a finite number >= 0")
        if self.reject_speed < max(self.max_forward_speed, self.max_backward_speed,
                                   self.max_sideward_speed):
            raise InvalidParameter("reject_speed", self.reject_speed,
                                   "must be >= every speed limit")
        if self.reject_yaw_rate < self.max_yaw_rate:
            raise InvalidParameter("reject_yaw_rate", self.reject_yaw_rate,
                                   "must be >= max_yaw_rate")


@dataclass(frozen=True)
class Velocity:
    """Torso velocity in ``base_link``: vx, vy [m/s], yaw_rate [rad/s]."""

    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0

    def as_tuple(self):
        return (self.vx, self.vy, self.yaw_rate)


ZERO = Velocity()


@dataclass(frozen=True)
class Command:
    """What the operator asks for: a torso velocity and a step cycle [s] (None = keep)."""

    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0
    step_cycle: float = None

    @property
    def velocity(self):
        return Velocity(self.vx, self.vy, self.yaw_rate)


def _as_float(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return float("nan")


def clamp_velocity(vx, vy, yaw_rate, limits):
    """(vx, vy, yaw_rate) within the speed limits of ``limits`` (CommandLimits) [m/s, rad/s]."""
    return (min(max(vx, -limits.max_backward_speed), limits.max_forward_speed),
            min(max(vy, -limits.max_sideward_speed), limits.max_sideward_speed),
            min(max(yaw_rate, -limits.max_yaw_rate), limits.max_yaw_rate))


def sanitize_velocity(vx, vy, yaw_rate, limits):
    """(Velocity, warnings): the command after the rules of the module docstring."""
    given = (vx, vy, yaw_rate)
    raw = tuple(_as_float(v) for v in given)
    warnings = []
    if not all(math.isfinite(v) for v in raw):
        return ZERO, [f"non-finite velocity command {given!r} rejected: zero command"]
    vx, vy, wz = raw
    if max(abs(vx), abs(vy)) > limits.reject_speed or abs(wz) > limits.reject_yaw_rate:
        return ZERO, [f"absurd velocity command {raw!r} rejected (beyond reject_speed="
                      f"{limits.reject_speed} m/s / reject_yaw_rate={limits.reject_yaw_rate}"
                      " rad/s): zero command"]
    clamped = clamp_velocity(vx, vy, wz, limits)
    if clamped != (vx, vy, wz):
        warnings.append(f"velocity command {raw!r} clamped to {clamped!r}")
    vx, vy, wz = clamped
    if (abs(vx) < limits.deadband_linear and abs(vy) < limits.deadband_linear
            and abs(wz) < limits.deadband_yaw):
        return ZERO, warnings
    return Velocity(vx, vy, wz), warnings


def sanitize_step_cycle(step_cycle, timing, fallback):
    """(cycle [s], warnings): ``step_cycle`` clamped to the timing's range; non-finite or None
    -> ``fallback`` (the last valid cycle)."""
    if step_cycle is None:
        return fallback, []
    value = _as_float(step_cycle)
    if not math.isfinite(value):
        return fallback, [f"non-finite step cycle {step_cycle!r} rejected: keeping {fallback} s"]
    clamped = min(max(value, timing.min_step_cycle), timing.max_step_cycle)
    if clamped != value:
        return clamped, [f"step cycle {value!r} s clamped to {clamped} s (allowed "
                         f"{timing.min_step_cycle}-{timing.max_step_cycle} s)"]
    return clamped, []


def is_zero(velocity):
    return velocity == ZERO


def ramp(current, target, duration, limits):
    """Velocity one step of ``duration`` [s] later: ``current`` moved towards ``target`` by at
    most max_linear_accel * duration per linear component and max_yaw_accel * duration in yaw."""
    def toward(a, b, step):
        return a + min(max(b - a, -step), step)

    dv = limits.max_linear_accel * duration
    dw = limits.max_yaw_accel * duration
    return Velocity(toward(current.vx, target.vx, dv), toward(current.vy, target.vy, dv),
                    toward(current.yaw_rate, target.yaw_rate, dw))


class CommandConditioner:
    """Keeps the velocity the last plan committed to, so successive plans accelerate smoothly.

    State: the velocity of the first step of the last plan (the one the robot executes) and the
    connection time t2 it was planned for. A new plan for a later t2 ramps from that velocity;
    a repeated request for the same t2 ramps from the state before it (idempotent).
    """

    def __init__(self, limits):
        self.limits = limits
        self._committed = ZERO
        self._before = ZERO
        self._t2 = None

    @property
    def committed(self):
        """Velocity of the step the robot executes now (the last plan's first step)."""
        return self._committed

    def reset(self):
        """Standing still or stopped: the next plan starts from rest."""
        self._committed = ZERO
        self._before = ZERO
        self._t2 = None

    def step_velocities(self, t2, target, durations):
        """Velocities of consecutive moving steps of ``durations`` [s] towards ``target``;
        commits the first. Returns a list of Velocity."""
        base = self._before if (self._t2 is not None and t2 == self._t2) else self._committed
        out = []
        current = base
        for duration in durations:
            current = ramp(current, target, duration, self.limits)
            out.append(current)
        self._before, self._committed, self._t2 = base, out[0], t2
        return out



def integrate(x, y, yaw, velocity, dt):
    """The torso pose (x, y [m], yaw [rad], odom) after ``dt`` [s] at ``velocity`` (Velocity,
    torso frame), rotated at the step's mid yaw (the midpoint rule)."""
    mid = yaw + 0.5 * velocity.yaw_rate * dt
    return (x + (math.cos(mid) * velocity.vx - math.sin(mid) * velocity.vy) * dt,
            y + (math.sin(mid) * velocity.vx + math.cos(mid) * velocity.vy) * dt,
            yaw + velocity.yaw_rate * dt)


def command_reference(durations, commands, limits, start=(0.0, 0.0, 0.0), dt=0.01):
    """Where the commanded torso motion goes: the command sequence sanitised as the planner
    does (speed limits, dead band; ``sanitize_velocity``), rate-limited at
    ``max_linear_accel`` / ``max_yaw_accel`` (``ramp``), and integrated in the torso frame.

    The reference of "following the command" (issue 17): what a robot that did exactly what
    it was told, within the documented limits, would do. It ignores the step timing (the
    planner changes velocity once per step); ``command_track.CommandTrack`` integrates the same
    path online, and the planner steers the walk back onto it.

    Args:
        durations: (N,) [s] >= 0, how long each command holds, one after the other.
        commands: (N, 3) vx, vy [m/s], yaw_rate [rad/s] in the torso frame. After the last,
            the reference decelerates to rest.
        limits: CommandLimits.
        start: (x, y, yaw) [m, m, rad] in odom at time 0.
        dt: integration step [s].
    Returns:
        (M, 4) t [s from the start], x, y, yaw in odom, until the reference is at rest.
    Raises:
        InvalidParameter: shapes that do not match, a negative duration or dt <= 0.
    """
    durations = np.asarray(durations, float).reshape(-1)
    commands = np.asarray(commands, float).reshape(-1, 3)
    if durations.shape != (commands.shape[0],) or np.any(~(durations >= 0.0)) or not dt > 0:
        raise InvalidParameter("durations", durations.shape,
                               "(N,) >= 0, one per command, and dt > 0")
    ends = np.cumsum(durations)
    targets = [sanitize_velocity(*c, limits)[0] for c in commands] + [ZERO]
    x, y, yaw = (float(v) for v in start)
    v, t, k = ZERO, 0.0, 0
    out = [(t, x, y, yaw)]
    steps = int(round(float(ends[-1] if ends.size else 0.0) / dt))
    while True:
        i = len(out) - 1                    # this interval: [i dt, (i + 1) dt)
        while k < ends.size and i * dt >= ends[k] - 1e-9:
            k += 1
        if i >= steps and v == ZERO:
            break
        v = ramp(v, targets[k], dt, limits)
        x, y, yaw = integrate(x, y, yaw, v, dt)
        t = (i + 1) * dt
        out.append((t, x, y, yaw))
    return np.array(out)
