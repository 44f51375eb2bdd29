"""Balancer + step adjustment, in-process: the planning-level answer to a push (issue 17,
items 3 and 4) for bench/push.py's ``step_adjustment`` controller.

While the walk plays, the Online Balancer's DCM error (measured minus referenced capture
point relative to the stance sole, from leg kinematics and the IMU) is read every
``CHECK_TICKS``. When it leaves the ankle's reach (step_adjustment.capture_shift), a new trajectory is
generated that connects to the executing one ``LEAD`` [s] later, inside the current step
(connection.connection_state: the swing foot keeps its path, position and velocity, and its
landing moves) or in the double support after a landing (the next landing moves). The landing
goes to the capture point (footprint_planner.step_adjustment, limited for reachability); the
desired ZMP on it stays where the plan had it (inside the moved sole), and the landings after
it and the stop stay. The trajectory is validated; a refused
one is tried again with half the shift (twice), else nothing changes. The walk then continues
from it as the nodes chain trajectories (bench/refusals.Chain at each next connection time).
While the foot swings, the landing is adjusted again (every ``REFINE_PERIOD``) when the DCM
error asks for a move at least ``min_shift`` different from the last, always from the unpushed
plan's landing.

``LEAD`` stands in for the time the system needs to answer (generation takes 7-9 ms of CPU
here; the bench's simulator waits for it).
"""

import copy
import math
import os
import sys
from dataclasses import replace

import numpy as np

from footprint_planner.geometry import FootGeometry
from footprint_planner.limits import StepLimits
from footprint_planner.step_adjustment import (StepAdjustmentSettings, adjusted_landing,
                                                ankle_reach)
from pattern_generator.connection import connection_state
from pattern_generator.errors import PatternGeneratorError
from pattern_generator.footprints import Footprint, other
from pattern_generator.gait import sole_centre_zmp
from pattern_generator.validation import ValidationMargins, validate

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from refusals import Chain  # noqa: E402
from walk_reference import sample_references  # noqa: E402

from h7_bringup.walking_demo import Segment  # noqa: E402

LEAD = 0.02          # [s] from the detection to the connection of the adjusted trajectory
CHECK_TICKS = 5      # [ticks] DCM check period
HALVINGS = 2         # a refused adjustment is tried with half the shift this often
REFINE_PERIOD = 0.05  # [s] an adjusted landing is looked at again this often until it lands
WALK = Segment(30.0, 0.15, 0.0, 0.0, 1.0)


def _inside_sole(point, sole, reach):
    """``point`` (2,) [m, odom] moved into the rectangle of half sizes ``reach`` (2,) [m]
    about ``sole``'s centre (a Footprint), along the sole's axes."""
    c, s = math.cos(sole.yaw), math.sin(sole.yaw)
    rot = np.array([[c, -s], [s, c]])
    local = np.clip(rot.T @ (np.asarray(point, float) - sole.xy), -reach, reach)
    return sole.xy + rot @ local


def _on_grid(t, dt):
    return math.ceil(t / dt - 1e-9) * dt


class StepRecovery:
    """Adjusts the reference of one trial; ``ref`` is the unpushed walk (WalkReference)."""

    def __init__(self, ref, settings=None, walk=WALK):
        self.ref = ref
        self.settings = settings or StepAdjustmentSettings()
        self.walk = walk
        self.limits, self.geometry = StepLimits(), FootGeometry.from_h7()
        self.margins = ValidationMargins()
        self._chain = Chain()
        # The planner's velocity state as in the unpushed walk (it ramps from it).
        tr = ref.trajectories[len(ref.trajectories) // 2]
        self._chain.generate(connection_state(tr), False, walk, tr)
        self._planner = copy.deepcopy(self._chain.planner)
        self.reset()

    def reset(self):
        """Start a trial: the unpushed walk's trajectories, nothing adjusted."""
        self.trajs = list(self.ref.trajectories)
        self.q, self.dq = self.ref.q.copy(), self.ref.dq.copy()
        self.zmp = self.ref.zmp_in_base.copy()
        self.adjusted_landings = []   # (time of the landing [s], shift (2,) [m]), the last
        self._original = {}           # landing time [s] -> the unpushed plan's Footprint
        self._blocked_until = -math.inf
        self._chain.planner = copy.deepcopy(self._planner)

    def _executing(self, t):
        starts = [tr.start_time for tr in self.trajs]
        i = int(np.searchsorted(starts, t + 1e-9, side="right")) - 1
        return i, self.trajs[max(i, 0)]

    def check(self, tick, dcm_error_base):
        """Look at the balancer's DCM error (2,) [m, base-yaw frame] at ``tick``; returns True
        when the reference was changed."""
        t = tick * self.ref.dt
        if tick % CHECK_TICKS or t < self._blocked_until:
            return False
        _, tr = self._executing(t)
        k = int(np.clip(round((t - tr.start_time) / tr.dt), 0, tr.t.size - 1))
        base_yaw = float(tr.root_rpy[k, 2])
        c, s = math.cos(base_yaw), math.sin(base_yaw)
        e = np.array([[c, -s], [s, c]]) @ np.asarray(dcm_error_base, float)
        local = np.asarray(dcm_error_base, float)
        if not np.any(np.abs(local) > ankle_reach(self.geometry, self.settings)):
            return False
        return self._adjust(tick, e)

    def _adjust(self, tick, dcm_error):
        dt_grid = self.trajs[0].dt
        tc = _on_grid(tick * self.ref.dt + LEAD, dt_grid)
        i, traj = self._executing(tc)
        tc = traj.start_time + round((tc - traj.start_time) / dt_grid) * dt_grid
        try:
            conn = connection_state(traj, tc)
        except (ValueError, StopIteration):
            return False            # the first double support of a trajectory, or its stop
        plan = self._plan(traj, conn)
        if plan is None:
            return False
        k0, support, landing_time = plan
        key = round(landing_time, 6)
        old = self._original.setdefault(key, traj.steps[k0].footprint)
        steps = [replace(traj.steps[k0], footprint=old, zmp=None)] + list(traj.steps[k0 + 1:])
        land, shift = adjusted_landing(
            (support.x, support.y, support.yaw), (old.x, old.y, old.yaw), old.side,
            dcm_error, landing_time - tc, self.settings, self.limits, self.geometry)
        last = self.adjusted_landings[-1][1] if (
            self.adjusted_landings and self.adjusted_landings[-1][0] == key) else np.zeros(2)
        if np.hypot(*(shift - last)) < self.settings.min_shift:
            return False
        for _ in range(HALVINGS + 1):
            if np.hypot(*shift) < 1e-4:
                return False
            new = self._generate(conn, steps, shift, land[2] - old.yaw)
            if new is not None:
                break
            shift = shift / 2.0
        else:
            return False
        chain = [new] + self._continue(new, tc + 4.5)
        self.trajs = self.trajs[:i + 1] + chain
        t = self.ref.dt * np.arange(self.ref.n_ticks)
        rows = t >= tc - 1e-9
        q, dq, zmp, _ = sample_references(chain, t[rows])
        self.q[rows], self.dq[rows], self.zmp[rows] = q, dq, zmp
        if self.adjusted_landings and self.adjusted_landings[-1][0] == key:
            self.adjusted_landings[-1] = (key, shift)
        else:
            self.adjusted_landings.append((key, shift))
        self._blocked_until = tc + REFINE_PERIOD
        return True

    def _plan(self, traj, conn):
        """(index of the step whose landing moves, support Footprint, landing time [s]) or
        None when no landing is left to move."""
        if conn.swing is None:
            # In double support the next swing is a whole step away: the pendulum's
            # prediction over that long, with the balancer acting meanwhile, is no guide. The
            # landing is moved once that foot swings.
            return None
        rel = conn.time - traj.start_time
        singles = [ph for ph in traj.timeline.phases if ph.kind == "single"]
        for k, ph in enumerate(singles):
            if ph.end > rel + 1e-9:
                if k + 1 >= len(traj.steps):
                    return None                      # the stopping step
                side = ph.swing_to.side
                return k, conn.feet[other(side)], traj.start_time + ph.end
        return None

    def _generate(self, conn, steps, shift, dyaw):
        """The trajectory from ``conn`` with the first landing of ``steps`` moved by ``shift``
        (2,) [m] and turned by ``dyaw`` [rad], or None when refused. The desired ZMP on that
        foot stays where the plan had it, as far as the moved sole (less the edge margin)
        allows, and the landings after it stay: the reference motion is the plan's, and the
        moved foot widens the support where the pushed robot goes."""
        first = steps[0]
        f = first.footprint
        land = Footprint(f.side, float(f.x + shift[0]), float(f.y + shift[1]),
                         float(f.yaw + dyaw))
        zmp = _inside_sole(sole_centre_zmp(f, self._chain.gen.cfg.zmp_offset_x), land,
                           ankle_reach(self.geometry, self.settings))
        moved = [replace(first, footprint=land, zmp=tuple(zmp))] + list(steps[1:])
        kwargs = self._chain.inputs(self.walk)
        try:
            tr = self._chain.gen.generate(conn, moved, **kwargs)
        except (PatternGeneratorError, ValueError):
            return None
        return tr if validate(tr, self.margins).ok else None

    def _continue(self, traj, until):
        """The walk continued from ``traj`` at each next connection time up to ``until``."""
        out = []
        while traj.next_connection_time is not None and traj.next_connection_time < until:
            conn = connection_state(traj)
            outcome = self._chain.generate(conn, False, self.walk, traj)
            if outcome is None or outcome.best is None:
                break
            traj = outcome.best.trajectory
            out.append(traj)
        return out
