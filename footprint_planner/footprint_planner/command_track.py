"""Following the commanded path: the torso path the /cmd_vel sequence gives, and the velocity
that steers the walk back onto it (issue 17, "following the command").

The command is a velocity and the walk takes it a step late: a change reaches the footprints
at the next plan request and the landings a step after that, each turn or side step is taken
by one foot in two, and a turn faster than two steps can turn is capped. Over a walk these lags
add up to a pose the robot never makes up (before this, the demo ended 7.7 % of its path and
7.3 deg from the integrated command). So the planner also tracks the path:

- ``CommandTrack.command(t, velocity, valid_until)`` integrates each command as it arrives,
  exactly as ``command.command_reference`` does (sanitised, rate-limited at the planner's
  ``max_linear_accel`` / ``max_yaw_accel``), from the robot's pose where the walk started; a
  command counts until ``valid_until`` (the planner's dead-man), then zero;
- ``correction(t, torso)``: the reference pose at ``t`` against the torso pose the plan
  request's soles give at t2 (their mid-point and mean yaw: at t2 the robot is in double
  support, its torso between its feet), closed over ``tracking_time``, bounded by
  ``max_speed`` and ``max_yaw_rate``; the planner adds it to the command, and its stopping
  step lands towards where the path comes to rest (``rest_pose``). An error beyond
  ``max_error`` / ``max_yaw_error`` (the robot was stopped while the command ran on) is given
  up beyond that bound, so a robot held still never runs to catch up.

The reference starts with the first non-zero command while idle, in a local frame, and is
placed at the first plan after it (``anchor``): the robot stood still from that command to
its first plan, so its pose then is the path's start. It is reset while the robot stands with
a zero command. Frames: odom (REP-103), x, y [m], yaw [rad]; times simulated [s].
"""

import collections
import math
from dataclasses import dataclass

import numpy as np

from .command import ZERO, Velocity, clamp_velocity, integrate, is_zero, ramp, sanitize_velocity
from .errors import InvalidParameter
from .geometry import compose, relative

#: Integration step of the reference [s], as command.command_reference's default.
INTEGRATION_STEP = 0.01
#: Reference samples kept for plans stamped in the past (a re-plan inside a step) [s].
HISTORY_DURATION = 10.0
#: A command this much older than the last one [s] means simulated time went back.
TIME_RESET = 1.0
#: Longest a reference is followed to its rest [s] (it stops within max speed / accel).
REST_HORIZON = 20.0


@dataclass(frozen=True)
class TrackingParams:
    """How the planner follows the commanded path (``tracking.*``).

    tracking_time [s]: the pose error is closed over this time; 0 turns the tracking off (the
        command is a velocity only, as in the paper).
    max_speed [m/s], max_yaw_rate [rad/s]: bounds of the correction added to the command.
    start_time [s]: those bounds grow from zero over this time after the path starts. A walk
        from standing lags its path by the first step (the COM first moves away from the
        stance), and closing that at once would change the velocity between the first two
        connected trajectories by the whole bound, which costs the generator ZMP accuracy;
        later corrections follow the walk as it goes.
    max_error [m], max_yaw_error [rad]: the largest error kept; beyond it the reference is
        moved towards the robot.
    max_stop_shift [m], max_stop_turn [rad]: the stopping step lands this far at most from
        side by side and parallel, towards where the commanded path comes to rest.
    closing_step: when that rest is farther than the stopping step can go, the foot that
        swings next first takes one walking step (at the cycle the walk had, within the step
        limits) to beside the rest, and the stopping step follows it. The last commands reach
        the landings a step late, so a robot that walks on after its path stopped, or has not
        yet made up a reversal, ends short of it by more than ``max_stop_shift``; False is the
        paper's single stopping step.
    """

    tracking_time: float = 2.0
    max_speed: float = 0.05
    max_yaw_rate: float = 0.1
    start_time: float = 4.0
    max_error: float = 0.3
    max_yaw_error: float = 0.6
    max_stop_shift: float = 0.1
    max_stop_turn: float = 0.4
    closing_step: bool = True

    def __post_init__(self):
        for name, value in self.__dict__.items():
            if name == "closing_step":
                if not isinstance(value, bool):
                    raise InvalidParameter(name, value, "must be true or false")
                continue
            if isinstance(value, bool) or not (isinstance(value, (int, float))
                                               and math.isfinite(value) and value >= 0.0):
                raise InvalidParameter(name, value, "must be a finite number >= 0")

    @property
    def enabled(self):
        return self.tracking_time > 0.0


def torso_pose(left, right):
    """The torso pose (x, y, yaw) two soles (x, y, yaw) give in double support: their mid-point
    and mean yaw."""
    yaw = math.atan2(math.sin(left[2]) + math.sin(right[2]),
                     math.cos(left[2]) + math.cos(right[2]))
    return np.array([(left[0] + right[0]) / 2.0, (left[1] + right[1]) / 2.0, yaw])


class CommandTrack:
    """See the module docstring. ``limits``: CommandLimits; ``params``: TrackingParams."""

    def __init__(self, limits, params=None):
        self.limits = limits
        self.params = params or TrackingParams()
        self.reset()

    def reset(self):
        """Forget the path (the robot stands with a zero command)."""
        self._t = None                   # time the reference is integrated to [s]
        self._pose = np.zeros(3)         # reference pose at _t in the local frame
        self._v = ZERO                   # the reference's rate-limited velocity at _t
        self._target, self._until = ZERO, -math.inf
        self._history = collections.deque()   # (t, pose (3,)) local, every step
        self.anchor = None               # odom pose of the local frame's origin, or None
        self._start = None               # time the path started [s]

    @property
    def active(self):
        return self._t is not None

    def command(self, t, velocity, valid_until):
        """A command (Velocity in the torso frame, before sanitising) received at ``t`` [s],
        in force until ``valid_until`` [s]. Bad values are zero, as in the planner."""
        v, _ = sanitize_velocity(velocity.vx, velocity.vy, velocity.yaw_rate, self.limits)
        if self._t is not None and t < self._t - TIME_RESET:
            self.reset()                         # simulated time went back: a new run
        if self._t is None:
            if is_zero(v):
                return
            self._t = self._start = float(t)
            self._history.append((self._t, self._pose.copy()))
        else:
            self._advance(t)
        self._target, self._until = v, float(valid_until)

    def _advance(self, t):
        """Integrate the reference up to ``t`` [s] (commands received so far)."""
        while self._t < t - 1e-12:
            self._t, self._pose, self._v = self._step(self._t, self._pose, self._v, t)
            self._history.append((self._t, self._pose))
        while self._history and self._history[0][0] < self._t - HISTORY_DURATION:
            self._history.popleft()

    def _step(self, t, pose, v, t_end):
        """One integration step from ``t`` towards ``t_end``: (t, pose, velocity) after it."""
        dt = min(INTEGRATION_STEP, t_end - t)
        if t < self._until < t + dt:
            dt = self._until - t               # the dead-man trips inside this step
        target = self._target if t < self._until - 1e-12 else ZERO
        v = ramp(v, target, dt, self.limits)
        return t + dt, np.array(integrate(*pose, v, dt)), v

    def _predict(self, t):
        """The reference at a ``t`` [s] after the last command's time, the last command
        continuing (a prediction: a command that comes before ``t`` is integrated from its
        own time, not from ``t``)."""
        t_k, pose, v = self._t, self._pose, self._v
        while t_k < t - 1e-12:
            t_k, pose, v = self._step(t_k, pose, v, t)
        return pose

    def rest_pose(self):
        """Where the reference comes to rest once its command ends, in odom (None while idle
        or not placed yet)."""
        if self._t is None or self.anchor is None:
            return None
        t_k, pose, v = self._t, self._pose, self._v
        end = self._t + REST_HORIZON
        while t_k < end - 1e-12:
            if v == ZERO and not (self._target != ZERO and t_k < self._until - 1e-12):
                break
            t_k, pose, v = self._step(t_k, pose, v, end)
        return compose(self.anchor, pose)

    def local_pose_at(self, t):
        """The reference (x, y, yaw) at ``t`` [s] in the local frame (None when idle)."""
        if self._t is None:
            return None
        if t >= self._t:
            return self._predict(t)
        times = np.array([h[0] for h in self._history])
        k = int(np.searchsorted(times, t))
        if k == 0:
            return self._history[0][1].copy()
        (t0, p0), (t1, p1) = self._history[k - 1], self._history[k]
        a = (t - t0) / (t1 - t0) if t1 > t0 else 1.0
        return p0 + a * (p1 - p0)

    def correction(self, t, torso):
        """Velocity (torso frame) that steers ``torso`` (x, y, yaw in odom at ``t``) back onto
        the reference; ZERO when idle or off. The first call after the path started places it
        on ``torso``."""
        p = self.params
        local = self.local_pose_at(t)
        if local is None or not p.enabled:
            return ZERO
        torso = np.asarray(torso, float)
        if self.anchor is None:
            self.anchor = torso.copy()
        ref = compose(self.anchor, local)
        err = relative(torso, ref)            # the reference in the torso frame, yaw wrapped
        dist = math.hypot(err[0], err[1])
        scale = min(1.0, p.max_error / dist) if dist > 0.0 else 1.0
        yaw = min(max(err[2], -p.max_yaw_error), p.max_yaw_error)
        if scale < 1.0 or yaw != err[2]:
            # Give up the error beyond the bounds: move the origin so that the reference lies
            # at the bounded error from the robot.
            kept = compose(torso, np.array([err[0] * scale, err[1] * scale, yaw]))
            self.anchor = compose(kept, relative(local, np.zeros(3)))   # kept = anchor o local
            err = np.array([err[0] * scale, err[1] * scale, yaw])
        # the bounds, grown over start_time after the path started
        grown = min(1.0, (t - self._start) / p.start_time) if p.start_time > 0.0 else 1.0
        grown = max(grown, 0.0)
        max_speed, max_yaw_rate = p.max_speed * grown, p.max_yaw_rate * grown
        v = err[:2] / p.tracking_time
        speed = math.hypot(*v)
        if speed > max_speed:
            v = v * (max_speed / speed)
        w = min(max(err[2] / p.tracking_time, -max_yaw_rate), max_yaw_rate)
        return Velocity(float(v[0]), float(v[1]), float(w))


def corrected(command, correction, limits):
    """The command (Velocity, sanitised) with the tracking ``correction`` added: a component
    the operator commands keeps its sign (a robot ahead of the path slows down, it does not
    walk back), one not commanded takes the correction; then the speed limits."""
    def add(c, d):
        total = c + d
        if c > 0.0:
            return max(total, 0.0)
        if c < 0.0:
            return min(total, 0.0)
        return total

    return Velocity(*clamp_velocity(add(command.vx, correction.vx),
                                    add(command.vy, correction.vy),
                                    add(command.yaw_rate, correction.yaw_rate), limits))
