"""Degrade, don't drop: a milder plan when the commanded one cannot be walked (ROS-free).

When the trajectory generated for a plan fails validation (or its generation fails), the
robot would finish what it executes and stand. Instead the generator tries milder plans
within the remaining budget and keeps the best valid one, marked with what was given up:

1. ``command_scaled``: every step's displacement and turn relative to its support foot
   scaled by ``s`` in (0, 1) towards the side-by-side stance (``s = 0`` steps in place),
   ``s`` found by bisection (the largest valid ``s`` tried);
2. ``longer_cycle``: the walking steps' cycles stretched by ``cycle_factor`` (at most
   ``max_step_cycle``), at the smallest scale tried;
3. ``posture_deferred``: on top of that the torso posture and the arm target of the executing
   trajectory kept (the new ones wait for the next update).

Only when none is valid within the budget is the update refused, as before. The search only
calls ``attempt(relaxation)`` (generate + validate) and reads ``clock()``, so tests drive it
without rclpy and with fake time.

Frames and units: footprints in odom [m, rad]; times [s] (the plan's landing times, sim time);
the budget in the clock's seconds (wall time in the node).
"""

import math
import time
from dataclasses import dataclass, field

import h7_description as h7

from .footprints import Footprint, other, wrap_angle

#: Reasons of a degraded update (what was given up), mildest first.
REASONS = ("command_scaled", "longer_cycle", "posture_deferred")


@dataclass(frozen=True)
class DegradeSettings:
    """How hard the generator looks for a milder plan (SI; node parameters ``degrade.*``)."""

    #: false: refuse on the first invalid trajectory (the behaviour before degradation).
    enabled: bool = True
    #: Wall time from the start of the search within which every attempt must end [s]: an
    #: attempt starts only if, as long as the longest one so far, it ends within it. In
    #: lockstep the manager holds simulated time up to its generation_wait_timeout (2 s wall,
    #: from the request) for the answer; an attempt takes 0.03-0.15 s CPU, and 0.5-0.8 s wall
    #: on a machine loaded 14x its cores.
    budget: float = 1.2
    #: Bisection attempts on the command scale (the largest valid scale is within
    #: 2^-bisections of the largest valid one on the tried grid).
    bisections: int = 3
    #: Factor on the walking steps' cycles of the longer-cycle attempt [-] ...
    cycle_factor: float = 1.5
    #: ... which never exceeds this cycle [s] (the planner's largest step cycle).
    max_step_cycle: float = 2.0

    def validate(self):
        """Raise ValueError unless every value is usable; returns self."""
        if not (math.isfinite(self.budget) and self.budget >= 0.0 and self.bisections >= 0
                and math.isfinite(self.cycle_factor) and self.cycle_factor >= 1.0
                and math.isfinite(self.max_step_cycle) and self.max_step_cycle > 0.0):
            raise ValueError("degrade: budget >= 0, bisections >= 0, cycle_factor >= 1 and "
                             "max_step_cycle > 0 required")
        return self


@dataclass(frozen=True)
class Relaxation:
    """A milder version of the commanded plan: ``scale`` [-] of the step displacements and
    turns kept, walking cycles times ``cycle_factor`` [-], torso posture and arm target of
    the executing trajectory kept (``posture_deferred``)."""

    scale: float = 1.0
    cycle_factor: float = 1.0
    posture_deferred: bool = False

    @property
    def nominal(self):
        return self.scale == 1.0 and self.cycle_factor == 1.0 and not self.posture_deferred

    @property
    def reason(self):
        """The most far-reaching thing given up ("" for the nominal plan)."""
        if self.posture_deferred:
            return "posture_deferred"
        if self.cycle_factor != 1.0:
            return "longer_cycle"
        if self.scale != 1.0:
            return "command_scaled"
        return ""

    def given_up(self):
        """What was given up, for a log line or a diagnostic value."""
        out = []
        if self.scale != 1.0:
            out.append(f"command scaled to {self.scale:.3g}")
        if self.cycle_factor != 1.0:
            out.append(f"step cycle x{self.cycle_factor:.3g}")
        if self.posture_deferred:
            out.append("torso posture and arm move deferred")
        return ", ".join(out)


@dataclass
class Attempt:
    """One try: the relaxation, the trajectory (or None if generation failed), the failure
    (check name, or "generation_failed"), and its detail."""

    relaxation: Relaxation
    trajectory: object = None
    result: object = None
    failure: str = ""
    detail: str = ""
    validation_time: float = 0.0        # [s] wall

    @property
    def ok(self):
        return not self.failure


@dataclass
class Outcome:
    """The search's answer: ``best`` (the valid Attempt kept, or None: refuse) and every
    attempt in order (the first is the nominal plan)."""

    best: object
    attempts: list = field(default_factory=list)

    @property
    def degraded(self):
        return self.best is not None and not self.best.relaxation.nominal


def neutral_width():
    """Distance between the sole centres when the H7 stands with its feet side by side [m]
    (the hip spacing; footprint_planner's FootGeometry.neutral_width)."""
    return 2.0 * abs(float(h7.leg_geometry().hip[1]))


def scale_plan(plan, feet, scale, width=None):
    """The plan [(Footprint, landing_time)] with every landing's pose relative to its support
    foot (the previous landing, or the standing foot of ``feet`` {'l', 'r': Footprint} for
    the first) moved to ``scale`` of the way from the side-by-side pose (0, +-width, 0)
    [m, rad] to the planned one; landing times unchanged. ``scale`` 1 returns the plan."""
    if scale == 1.0 or not plan:
        return list(plan)
    width = neutral_width() if width is None else width
    planned = support = feet[other(plan[0][0].side)]   # the plan's support, and the new one
    out = []
    for fp, landing in plan:
        c, s = math.cos(planned.yaw), math.sin(planned.yaw)
        dx, dy = fp.x - planned.x, fp.y - planned.y
        rel = (c * dx + s * dy, -s * dx + c * dy, float(wrap_angle(fp.yaw - planned.yaw)))
        n = (0.0, width if fp.side == "l" else -width, 0.0)
        rx, ry, ryaw = (n[i] + scale * (rel[i] - n[i]) for i in range(3))
        c, s = math.cos(support.yaw), math.sin(support.yaw)
        new = Footprint(fp.side, support.x + c * rx - s * ry, support.y + s * rx + c * ry,
                        float(wrap_angle(support.yaw + ryaw)))
        out.append((new, landing))
        planned, support = fp, new
    return out


def stretch_plan(plan, cycles, t2, ds_share, factor, max_cycle):
    """The plan with its walking steps' cycles (``cycles``, as online.step_cycles recovers them
    from the landing times, t2 and the double-support share [-]) multiplied by ``factor`` and
    capped at ``max_cycle`` [s] (never shortened); the last landing (the stopping step) keeps
    its recovered cycle. Landing k = landing k-1 + d T_(k-1) / 2 + (1 - d / 2) T_k, t2 for
    k = 0 (the planner's timing)."""
    new = [c if k == len(cycles) - 1 else max(c, min(c * factor, max_cycle))
           for k, c in enumerate(cycles)]
    out, landing, prev = [], t2, None
    for (fp, _), cycle in zip(plan, new):
        landing += (1.0 - ds_share / 2.0) * cycle + (0.0 if prev is None else
                                                     ds_share * prev / 2.0)
        out.append((fp, landing))
        prev = cycle
    return out


def relaxed_plan(plan, feet, cycles, t2, ds_share, relaxation, max_step_cycle):
    """The plan [(Footprint, landing_time)] made milder by ``relaxation``: scaled
    (scale_plan, from the stance ``feet``), then its walking ``cycles`` [s] stretched
    (stretch_plan, capped at ``max_step_cycle`` [s]); ``ds_share`` [-], ``t2`` [s]."""
    out = scale_plan(plan, feet, relaxation.scale)
    if relaxation.cycle_factor != 1.0:
        out = stretch_plan(out, cycles, t2, ds_share, relaxation.cycle_factor, max_step_cycle)
    return out


def search(attempt, settings=DegradeSettings(), clock=time.monotonic, too_late=None):
    """Try the nominal plan, then milder ones (module docstring) while ``clock()`` is within
    ``settings.budget`` of the start and ``too_late()`` (default: never) is false, for example
    once simulated time has reached t2; ``attempt(Relaxation) -> Attempt``. Returns an Outcome
    whose ``best`` is the nominal attempt if valid, else the valid attempt of the mildest
    relaxation found, else None."""
    start = clock()
    first = attempt(Relaxation())
    longest = [clock() - start]
    out = Outcome(first if first.ok else None, [first])
    if first.ok or not settings.enabled:
        return out

    def within_budget():
        return (clock() - start + longest[0] <= settings.budget
                and not (too_late is not None and too_late()))

    def run(relaxation):
        t0 = clock()
        a = attempt(relaxation)
        longest[0] = max(longest[0], clock() - t0)
        out.attempts.append(a)
        return a

    # 1. Bisection on the command scale: the largest valid scale on the dyadic grid.
    lo, hi, best = 0.0, 1.0, None
    for _ in range(settings.bisections):
        if not within_budget():
            break
        s = (lo + hi) / 2.0
        a = run(Relaxation(scale=s))
        if a.ok:
            best, lo = a, s
        else:
            hi = s
    if best is not None or not within_budget():
        out.best = best
        return out
    # 2. and 3.: at the smallest scale tried (nothing larger was valid).
    smallest = hi if settings.bisections else 1.0
    # (Never all the way to stepping in place: a plan that is not walkable even at the
    # smallest scale is no command a planner within its limits makes; refuse it.)
    for relaxation in (Relaxation(smallest, settings.cycle_factor),
                       Relaxation(smallest, settings.cycle_factor, True)):
        if not within_budget():
            return out
        a = run(relaxation)
        if a.ok:
            out.best = a
            return out
    return out
