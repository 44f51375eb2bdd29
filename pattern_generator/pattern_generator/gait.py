"""The walking timeline: support phases, desired ZMP and swing-foot motion on a sample grid.

Times here are relative to the trajectory's start (its connection time t2 = 0).
"""

from dataclasses import dataclass

import numpy as np

from .errors import InvalidFootprint
from .footprints import Footprint, Step, other, wrap_angle
from .profiles import smoothstep5

DOUBLE, LEFT_SUPPORT, RIGHT_SUPPORT = 0, 1, 2
#: [s] A landing moved with less than this left before the vertical landing begins moves over
#: the rest of the swing instead (sole_trajectories).
LATE_MOVE = 0.05


@dataclass(frozen=True)
class Phase:
    """A support phase [start, end) [s]. In double support the desired ZMP moves from
    ``zmp_from`` to ``zmp_to`` (2,) [m] along smoothstep5 over [ramp_start, ramp_end]; in single
    support ``support`` ('l'/'r') carries the robot while ``swing`` moves from ``swing_from``
    to ``swing_to`` (Footprints)."""

    kind: str
    start: float
    end: float
    zmp_from: np.ndarray
    zmp_to: np.ndarray
    ramp_start: float = None
    ramp_end: float = None
    support: str = None
    swing_from: Footprint = None
    swing_to: Footprint = None
    swing_path: np.ndarray = None       # a swing under way at the start (SwingUnderWay.path)
    swing_planned_to: Footprint = None  # the landing that path goes to


@dataclass(frozen=True)
class Timeline:
    """The phases of a trajectory and the derived times [s] (relative to its start)."""

    phases: tuple
    duration: float
    next_connection: float  # mid double support after the first step (None if it stops)
    mid_double_support: tuple  # times of the knots of torso posture, after the start
    feet_at_knots: tuple       # ({'l': Footprint, 'r': Footprint}, ...) at those knots


def sole_centre_zmp(fp, offset_x):
    """Desired ZMP point (2,) [m] of a footprint: its sole centre moved ``offset_x`` forward."""
    return np.array([fp.x + offset_x * np.cos(fp.yaw), fp.y + offset_x * np.sin(fp.yaw)])


def _q(t, dt):
    """Round a duration to the sample grid (so that connection times fall on samples)."""
    return round(t / dt) * dt


def stopping_step(footprint, cfg, previous_single_support=0.0):
    """The stopping Step onto ``footprint``: single support cfg.stopping_single_support [s],
    or cfg.stopping_swing_share of the walking step's before it if longer."""
    ss = max(cfg.stopping_single_support,
             _q(cfg.stopping_swing_share * previous_single_support, cfg.dt))
    return Step(footprint, ss, cfg.stopping_zmp_transfer)


def build_timeline(feet, next_swing, steps, cfg, ds_elapsed=None, ds_duration=None,
                   standing_zmp=None, swing=None, ds_zmp_from=None):
    """Phases for ``steps`` starting with ``feet`` = {'l': Footprint, 'r': Footprint} planted.

    Connecting at mid double support: ``ds_elapsed`` [s] of a double support of
    ``ds_duration`` [s] have passed (the desired ZMP is moving from the ``next_swing`` foot to
    the other). Starting from standing (``ds_elapsed`` None): the ZMP first moves from between
    the feet (or from ``standing_zmp`` (2,) [m], the standing robot's COM projection, which is
    where its ZMP is) to the support foot during cfg.start_double_support.

    Connecting inside a step: ``swing`` (trajectory.SwingUnderWay) is the single support under
    way; the first phase is its remainder (it starts ``swing.elapsed`` before 0 and keeps its
    duration), and ``steps[0]`` gives the landing, which may differ from ``swing.landing``,
    and the double support after it. ``ds_zmp_from`` (2,) [m]: where the desired ZMP of the
    double support under way started (default: the next swing foot's), e.g. the standing
    robot's COM projection inside a start from standing.
    """
    dt = cfg.dt
    if not steps:
        raise InvalidFootprint("no steps to generate")
    feet = dict(feet)
    side = next_swing
    for k, st in enumerate(steps):
        if st.footprint.side != side:
            raise InvalidFootprint(f"step {k} lands the '{st.footprint.side}' foot but the "
                                   f"'{side}' foot is the one to swing")
        side = other(side)
    off = cfg.zmp_offset_x
    # Where the desired ZMP sits while each foot supports (Step.zmp, else the sole centre).
    zmp_at = {s: sole_centre_zmp(feet[s], off) for s in ("l", "r")}
    phases = []
    support = other(next_swing)
    p_support = zmp_at[support]
    if swing is not None:
        if swing.side != next_swing:
            raise InvalidFootprint(f"the '{swing.side}' foot swings, not '{next_swing}'")
        t = 0.0
    elif ds_elapsed is None:
        t = _q(cfg.start_double_support, dt)
        mid = 0.5 * (sole_centre_zmp(feet["l"], 0.0) + sole_centre_zmp(feet["r"], 0.0))
        if standing_zmp is not None:
            mid = np.asarray(standing_zmp, float)
        phases.append(Phase("double", 0.0, t, mid, p_support, 0.0, t))
    else:
        remaining = _q(ds_duration - ds_elapsed, dt)
        if remaining <= 0:
            raise InvalidFootprint(f"connection after the end of double support "
                                   f"({ds_elapsed} of {ds_duration} s)")
        p_from = zmp_at[next_swing] if ds_zmp_from is None else np.asarray(ds_zmp_from, float)
        phases.append(Phase("double", 0.0, remaining, p_from, p_support,
                            remaining - _q(ds_duration, dt), remaining))
        t = remaining
    knots, knot_feet = [], []
    next_connection = None
    for k, st in enumerate(steps):
        last = k == len(steps) - 1
        side = st.footprint.side
        support = other(side)
        p_support = zmp_at[support]
        if k == 0 and swing is not None:
            start, end = -_q(swing.elapsed, dt), _q(swing.duration, dt) - _q(swing.elapsed, dt)
            if end < 2 * dt:
                raise InvalidFootprint(f"connection {swing.elapsed} s into a "
                                       f"{swing.duration} s single support: it has ended")
            phases.append(Phase("single", start, end, p_support, p_support, support=support,
                                swing_from=swing.lift_off, swing_to=st.footprint,
                                swing_path=swing.path, swing_planned_to=swing.landing))
            t = end
        else:
            ss = _q(st.single_support, dt)
            phases.append(Phase("single", t, t + ss, p_support, p_support, support=support,
                                swing_from=feet[side], swing_to=st.footprint))
            t += ss
        feet[side] = st.footprint
        zmp_at[side] = (sole_centre_zmp(st.footprint, off) if st.zmp is None
                        else np.asarray(st.zmp, float))
        if not last:
            ds = _q(st.double_support, dt)
            p_next = zmp_at[side]
            phases.append(Phase("double", t, t + ds, p_support, p_next, t, t + ds))
            knots.append(t + _q(ds / 2, dt))
            knot_feet.append(dict(feet))
            if k == 0:
                next_connection = t + _q(ds / 2, dt)
            t += ds
        else:
            transfer = _q(cfg.stopping_zmp_transfer, dt)
            centre = 0.5 * (sole_centre_zmp(feet["l"], 0.0) + sole_centre_zmp(feet["r"], 0.0))
            # The stopping step lasts cfg.stopping_step_duration from the mid double support
            # before it; what its single support and ZMP transfer leave is rest.
            if len(phases) >= 2:
                before = phases[-2]
                stop_start = (before.ramp_start + before.ramp_end) / 2
            else:                      # a stop landed by the swing under way: from lift-off
                stop_start = phases[0].start
            end = max(t + transfer + max(dt, _q(cfg.stopping_min_rest, dt)),
                      _q(stop_start + cfg.stopping_step_duration, dt))
            if len(steps) == 1 and ds_elapsed is None and swing is None:
                end = t + _q(cfg.stopping_step_duration, dt)
            phases.append(Phase("double", t, end, p_support, centre, t, t + transfer))
            knots.append(end)
            knot_feet.append(dict(feet))
            t = end
    return Timeline(tuple(phases), t, next_connection, tuple(knots), tuple(knot_feet))


def sample_times(timeline, dt):
    """Sample grid (N,) [s] covering the timeline, both ends included."""
    n = int(round(timeline.duration / dt)) + 1
    return dt * np.arange(n)


def desired_zmp(timeline, t):
    """Desired ZMP (N, 2) [m] and support state (N,) (DOUBLE, LEFT_SUPPORT, RIGHT_SUPPORT)."""
    zmp = np.empty((t.size, 2))
    support = np.zeros(t.size, dtype=np.int8)
    for ph in timeline.phases:
        m = (t >= ph.start - 1e-9) & (t < ph.end - 1e-9)
        if ph is timeline.phases[-1]:
            m |= t >= ph.end - 1e-9
        if ph.kind == "single":
            zmp[m] = ph.zmp_from
            support[m] = LEFT_SUPPORT if ph.support == "l" else RIGHT_SUPPORT
        else:
            s = smoothstep5((t[m] - ph.ramp_start) / (ph.ramp_end - ph.ramp_start))[:, None]
            zmp[m] = ph.zmp_from + s * (ph.zmp_to - ph.zmp_from)
    return zmp, support


def sole_trajectories(timeline, feet0, t, cfg):
    """Sole poses per side: dict side -> (N, 4) array of x, y, z [m], yaw [rad] in odom.

    The swing foot lifts and lands vertically for cfg.swing_vertical_share of single support,
    moves horizontally along smoothstep5 in between, and rises to cfg.swing_height along
    64 s^3 (1 - s)^3, so it leaves and touches the ground flat with zero velocity and
    acceleration. A swing under way at the start (Phase.swing_path) follows that path, plus
    the move of its landing (swing_to - swing_planned_to in x, y, yaw) along smoothstep5 from
    the start to the beginning of the vertical landing (to the touch-down when that leaves
    less than LATE_MOVE): position, velocity and acceleration stay those of the path at the
    connection.
    """
    out = {}
    for side in ("l", "r"):
        f = feet0[side]
        pose = np.tile([f.x, f.y, 0.0, f.yaw], (t.size, 1))
        for ph in timeline.phases:
            if ph.kind != "single" or ph.swing_to.side != side:
                continue
            a, b = ph.swing_from, ph.swing_to
            after = t >= ph.end - 1e-9
            pose[after] = [b.x, b.y, 0.0, b.yaw]
            m = (t > ph.start) & (t < ph.end - 1e-9)
            v = cfg.swing_vertical_share
            if ph.swing_path is not None:
                pose[m] = _moved_swing(ph, t[m], v, cfg.dt)
                continue
            s = (t[m] - ph.start) / (ph.end - ph.start)
            sh = smoothstep5((s - v) / (1.0 - 2.0 * v))
            dyaw = float(wrap_angle(b.yaw - a.yaw))
            pose[m, 0] = a.x + sh * (b.x - a.x)
            pose[m, 1] = a.y + sh * (b.y - a.y)
            pose[m, 2] = cfg.swing_height * 64.0 * s ** 3 * (1.0 - s) ** 3
            pose[m, 3] = a.yaw + sh * dyaw
        out[side] = pose
    return out


def _moved_swing(ph, t, vertical_share, dt):
    """Sole poses (M, 4) of a swing under way (Phase.swing_path, sampled every ``dt`` [s]
    from 0) at times t [s] before its landing, with the landing moved to ph.swing_to."""
    path = np.asarray(ph.swing_path, float)
    i = np.clip(np.round(t / dt).astype(int), 0, path.shape[0] - 1)
    out = path[i].copy()
    a, b = ph.swing_planned_to, ph.swing_to
    delta = np.array([b.x - a.x, b.y - a.y, float(wrap_angle(b.yaw - a.yaw))])
    if np.any(delta != 0.0):
        horizontal_end = ph.start + (1.0 - vertical_share) * (ph.end - ph.start)
        if horizontal_end < LATE_MOVE:
            # Too late for the vertical landing: the move takes the rest of the swing and
            # still ends with zero velocity and acceleration at the touch-down.
            horizontal_end = ph.end
        sh = smoothstep5(t / horizontal_end)[:, None]
        out[:, [0, 1, 3]] += sh * delta
    return out
