"""The footprint planner: three landings from the desired torso motion (paper section 4.2).

``FootprintPlanner.plan(stance, command, previous_first_landing=None, standing=False)`` returns
a Plan with

* walking on (non-zero command): the commanded step, one more with the same command and the
  stopping step (the last landing puts the feet side by side at the neutral width);
* zero command while walking: the stopping step, towards where the commanded path comes to
  rest when it is followed (command_track); a closing step before it when that rest is
  beyond the stopping step's reach (``tracking.closing_step``);
* zero command while standing: no footprints.

How a command becomes a step (support-foot frame, ``s`` = +1 for a left swing): the nominal
torso sits half the neutral width beside the support foot; it moves by the step's torso
displacement (vx T, dy, dyaw), translation along the mid-step heading; the landing is half the
neutral width beside the moved torso. ``dy`` = 2 vy T and ``dyaw`` = 2 yaw_rate T (limited to
``max_turn_per_step``) go to the foot on that side only: a step to the left or a left turn is
taken by the left foot; if the right foot is next, its step has dy = dyaw = 0 (it lands beside
and parallel to the support foot) and the motion happens on the next step. A turn faster than
``max_turn_per_step`` per two steps gives the excess, up to ``max_yaw_inward``, to the other
foot as a toe-in. Over two steps the torso moves (2 vx T, 2 vy T, 2 yaw_rate T): the commanded
velocity, within those limits.

Each landing is then limited (``limits.clamp_landing``); the first landing of a plan that
continues a previous one is also kept within ``first_landing_max_shift`` [m] and
``first_landing_max_yaw_shift`` [rad] of that plan's first landing P (Figure 3b: Q -> Q'). The
reachability limits take precedence: Q' is the feasible point farthest from P on P -> Q'.
"""

import logging
import math

import numpy as np

from .command import (CommandConditioner, CommandLimits, is_zero, sanitize_step_cycle,
                      sanitize_velocity)
from .command_track import CommandTrack, TrackingParams, corrected, torso_pose
from .errors import InvalidStance
from .footprint import Footprint, Plan, Stance, other_side, side_sign
from .geometry import FootGeometry, compose, relative, wrap_angle
from .limits import (StepLimits, clamp_landing, is_feasible, largest_feasible_on_segment,
                     validate_limits)
from .timing import GaitTiming, landing_times

_log = logging.getLogger(__name__)

#: P farther than this from its clamped self [m] means the stance differs from what the
#: previous plan predicted (only reported, the clamped P is used).
P_MISMATCH_TOLERANCE = 1e-6
#: Slack of the final check of a whole plan [m, rad] (rounding of the odom round trip).
FINAL_TOLERANCE = 1e-7


class FootprintPlanner:
    """Plans footprints; keeps the command state (velocity ramp, step cycle) between plans."""

    def __init__(self, step_limits=None, timing=None, command_limits=None, geometry=None,
                 tracking=None):
        self.step_limits = step_limits or StepLimits()
        self.timing = timing or GaitTiming()
        self.command_limits = command_limits or CommandLimits()
        self.geometry = geometry or FootGeometry.from_h7()
        validate_limits(self.step_limits, self.geometry)
        self.conditioner = CommandConditioner(self.command_limits)
        # Following the commanded path (command_track); None: the command as a velocity only.
        self.track = CommandTrack(self.command_limits,
                                  tracking or TrackingParams(tracking_time=0.0))
        self._step_cycle = self.timing.default_step_cycle

    def reconfigure(self, step_limits, timing, command_limits, tracking=None):
        """New limits (validated first; raises InvalidParameter), keeping the command state."""
        validate_limits(step_limits, self.geometry)
        self.step_limits, self.timing, self.command_limits = step_limits, timing, command_limits
        self.conditioner.limits = self.track.limits = command_limits
        if tracking is not None:
            self.track.params = tracking
        self._step_cycle = min(max(self._step_cycle, timing.min_step_cycle),
                               timing.max_step_cycle)

    @property
    def step_cycle(self):
        """The step cycle [s] in force (last valid commanded one, or the default)."""
        return self._step_cycle

    def reset(self):
        """Forget the velocity state (the robot stands still)."""
        self.conditioner.reset()

    # -- steps ------------------------------------------------------------------------------

    def nominal_step(self, velocity, side, cycle):
        """Landing of foot ``side`` relative to the support foot (3,) for one step of ``cycle``
        [s] at ``velocity`` (module docstring), before any limit."""
        s = side_sign(side)
        dx = velocity.vx * cycle
        dy = 2.0 * velocity.vy * cycle if velocity.vy * s > 0.0 else 0.0
        two_steps = 2.0 * velocity.yaw_rate * cycle
        turn = self.step_limits.max_turn_per_step
        if velocity.yaw_rate * s > 0.0:   # the opening foot: toe out
            dyaw = min(max(two_steps, -turn), turn)
        else:
            # The other foot closes what the opening step could not take, as a toe-in.
            excess = min(max(abs(two_steps) - turn, 0.0), self.step_limits.max_yaw_inward)
            dyaw = math.copysign(excess, velocity.yaw_rate)
        half = s * self.geometry.neutral_width / 2.0
        torso = compose(np.array([0.0, half, 0.0]),
                        np.array([*_rotated(dx, dy, dyaw / 2.0), dyaw]))
        return compose(torso, np.array([0.0, half, 0.0]))

    def stop_step(self, side):
        """The stopping landing relative to the support foot: side by side, parallel."""
        return np.array([0.0, side_sign(side) * self.geometry.neutral_width, 0.0])

    def _stop_steps(self, stance):
        """The landings of a stop, each relative to the support before it: the stopping step
        (side by side and parallel) moved so that the feet's mid-point and mean yaw go towards
        where the commanded path comes to rest (command_track), by at most max_stop_shift /
        max_stop_turn; with ``closing_step`` and a rest farther than that, first a step of the
        foot that swings next to beside the rest (within the step limits), then the stopping
        step from it."""
        side = stance.swing_side
        p = self.track.params
        rest = self.track.rest_pose() if p.enabled else None
        if rest is None:
            return [self.stop_step(side)]
        support = np.array(stance.support.as_tuple())
        stop, short = self._toward_rest(support, side, rest)
        if not (p.closing_step and short):
            return [stop]
        beside = compose(rest, np.array([0.0, side_sign(side) * self.geometry.neutral_width
                                         / 2.0, 0.0]))
        closing = self._limit(relative(support, beside), side)
        after, _ = self._toward_rest(compose(support, closing), other_side(side), rest)
        return [closing, after]

    def _toward_rest(self, support, side, rest):
        """The stopping landing of foot ``side`` relative to ``support`` (3,) moved towards
        ``rest`` (3,) [m, m, rad, odom] (see _stop_steps), and whether the bounds cut it."""
        p = self.track.params
        nominal = self.stop_step(side)
        landing = np.array([2.0 * rest[0] - support[0], 2.0 * rest[1] - support[1],
                            support[2] + 2.0 * float(wrap_angle(rest[2] - support[2]))])
        shift = relative(support, landing) - nominal
        dist = math.hypot(shift[0], shift[1])
        short = (dist > p.max_stop_shift + FINAL_TOLERANCE
                 or abs(shift[2]) > p.max_stop_turn + FINAL_TOLERANCE)
        if dist > p.max_stop_shift:
            shift[:2] *= p.max_stop_shift / dist
        shift[2] = min(max(shift[2], -p.max_stop_turn), p.max_stop_turn)
        return nominal + shift, short

    def _limit(self, rel, side):
        return clamp_landing(rel[None, :], side_sign(side), self.step_limits, self.geometry)[0]

    def _limit_first(self, rel_q, side, support, previous, warnings, info):
        """Figure 3b: keep the first landing near the previous plan's P (support frame)."""
        lim = self.step_limits
        s = side_sign(side)
        rel_q = self._limit(rel_q, side)
        rel_p_raw = relative(support, np.array([previous.x, previous.y, previous.yaw]))
        rel_p = self._limit(rel_p_raw, side)
        if np.max(np.abs(rel_p - rel_p_raw)) > P_MISMATCH_TOLERANCE:
            warnings.append(
                f"previous first landing P=({previous.x:.4f}, {previous.y:.4f}, "
                f"{previous.yaw:.4f}) is not reachable from this stance; using the nearest "
                "reachable landing instead")
        shift = rel_q[:2] - rel_p[:2]
        dist = math.hypot(*shift)
        if dist > lim.first_landing_max_shift:
            shift = shift * (lim.first_landing_max_shift / dist)
        dyaw = float(wrap_angle(rel_q[2] - rel_p[2]))
        dyaw = min(max(dyaw, -lim.first_landing_max_yaw_shift), lim.first_landing_max_yaw_shift)
        target = np.array([rel_p[0] + shift[0], rel_p[1] + shift[1], rel_p[2] + dyaw])
        out = largest_feasible_on_segment(rel_p[None, :], target[None, :], s, lim,
                                          self.geometry)[0]
        info["first_landing_limited"] = bool(np.max(np.abs(out - rel_q)) > 1e-12)
        return out

    # -- the plan ---------------------------------------------------------------------------

    def plan(self, stance, command, previous_first_landing=None, standing=False):
        """Plan the footprints from ``stance`` (Stance at t2) for ``command`` (Command).

        ``previous_first_landing``: Footprint P the previous, connected plan had for the foot
        that swings next (Figure 3b), or None. ``standing``: the robot stands still at t2 (no
        velocity to continue; a zero command gives an empty plan). Raises InvalidStance if
        ``stance`` is not a valid Stance. Bad commands are clamped or rejected (warnings)."""
        if not isinstance(stance, Stance):
            raise InvalidStance(f"stance must be a Stance, got {type(stance).__name__}")
        warnings = []
        velocity, w = sanitize_velocity(command.vx, command.vy, command.yaw_rate,
                                        self.command_limits)
        warnings += w
        walked_cycle = self._step_cycle
        cycle, w = sanitize_step_cycle(command.step_cycle, self.timing, self._step_cycle)
        warnings += w
        self._step_cycle = cycle
        for msg in warnings:
            _log.debug(msg)
        if standing:
            self.conditioner.reset()
        t2 = float(stance.time)
        stop = self.timing.stop_step_duration
        if is_zero(velocity):
            self.conditioner.reset()
            if standing:
                self.track.reset()
                return Plan((), tuple(warnings), (), (), cycle, {"kind": "none"})
            # A closing step keeps the cycle the walk had: a change of cycle in the last
            # steps costs the generator ZMP accuracy, which a stop does not need to pay.
            steps = self._stop_steps(stance)
            return self._assemble(stance, [], steps, [walked_cycle] * (len(steps) - 1) + [stop],
                                  warnings, cycle, {"kind": "stop"})
        correction = self.track.correction(t2, torso_pose(stance.left.as_tuple(),
                                                          stance.right.as_tuple()))
        velocity = corrected(velocity, correction, self.command_limits)
        # A new step cycle starts with the second step. The first is the step the executing
        # trajectory already planned (its second), and the torso's position and velocity at
        # t2 carry that step's timing: retimed, its desired ZMP cannot be followed from them
        # (0.6-2.2 mm mean model ZMP error, 10-20 mm at t2, for changes within 0.7-2.0 s).
        first = cycle if standing else walked_cycle
        velocities = self.conditioner.step_velocities(t2, velocity, [first, cycle])
        previous = self._usable_previous(previous_first_landing, stance, standing, warnings)
        return self._assemble(stance, velocities, None, [first, cycle, stop], warnings, cycle,
                              {"kind": "walk", "tracking": correction.as_tuple()}, previous)

    def _usable_previous(self, previous, stance, standing, warnings):
        if previous is None or standing:
            return None
        values = (previous.x, previous.y, previous.yaw)
        if not all(math.isfinite(float(v)) for v in values):
            warnings.append(f"previous first landing {values!r} is not finite: ignored")
            return None
        if previous.side != stance.swing_side:
            warnings.append(f"previous first landing is for foot {previous.side!r} but "
                            f"{stance.swing_side!r} swings next: ignored")
            return None
        return previous

    def _assemble(self, stance, velocities, fixed_rel, durations, warnings, cycle, info,
                  previous=None):
        """Chain the steps from the stance, limit each, and stamp the landing times."""
        support = np.array(stance.support.as_tuple())
        side = stance.swing_side
        poses, sides = [], []
        steps = list(velocities) + [None]
        if fixed_rel is not None:
            steps = [None] * len(fixed_rel)
        for k, velocity in enumerate(steps):
            if fixed_rel is not None:
                rel = self._limit(fixed_rel[k], side)
            elif velocity is None:
                rel = self._limit(self.stop_step(side), side)
            else:
                rel = self.nominal_step(velocity, side, durations[k])
                if k == 0 and previous is not None:
                    rel = self._limit_first(rel, side, support, previous, warnings, info)
                else:
                    rel = self._limit(rel, side)
            landing = compose(support, rel)
            poses.append(landing)
            sides.append(side)
            support, side = landing, other_side(side)
        supports = [np.array(stance.support.as_tuple())] + poses[:-1]
        rel_all = relative(np.array(supports), np.array(poses))
        signs = np.array([side_sign(s) for s in sides])
        feasible = is_feasible(rel_all, signs, self.step_limits, self.geometry, FINAL_TOLERANCE)
        if not (np.all(np.isfinite(poses)) and np.all(feasible)):
            # Cannot happen with validated limits; never hand out an unreachable landing.
            _log.error("planned landings %r failed the limit check; planning a stop", poses)
            warnings.append("internal: planned landings failed the limit check; stop planned")
            return self._assemble(stance, [], [self.stop_step(stance.swing_side)],
                                  [self.timing.stop_step_duration], warnings, cycle,
                                  {"kind": "stop"})
        times = landing_times(stance.time, durations, self.timing.double_support_ratio)
        footprints = tuple(
            Footprint(sd, float(p[0]), float(p[1]), float(p[2]), float(t))
            for sd, p, t in zip(sides, poses, times))
        vel = tuple(v.as_tuple() for v in velocities)
        return Plan(footprints, tuple(warnings), vel, tuple(float(d) for d in durations),
                    float(cycle), info)


def _rotated(x, y, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return c * x - s * y, s * x + c * y
