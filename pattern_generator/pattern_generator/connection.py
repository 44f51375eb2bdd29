"""The state a trajectory hands over at its connection time (paper section 2.3)."""

import math
from dataclasses import replace

import numpy as np

from .footprints import Footprint
from .trajectory import ConnectionState, SwingUnderWay


def _derivatives(x, k, dt):
    """Value, first and second derivative of samples x (N, ...) at interior index k."""
    if 0 < k < x.shape[0] - 1:
        v = (x[k + 1] - x[k - 1]) / (2 * dt)
        a = (x[k + 1] - 2 * x[k] + x[k - 1]) / (dt * dt)
    else:
        v = np.zeros_like(x[k])
        a = np.zeros_like(x[k])
    return x[k].copy(), v, a


def connection_state(traj, time=None):
    """ConnectionState of ``traj`` at ``time`` (default: its next_connection_time).

    The paper's connection happens at mid double support, with both feet planted: the feet of
    the state are where the trajectory has them, the next swing foot is the one of its second
    step, and the plan it had for that step is Figure 3b's P. A ``time`` inside a single
    support connects inside that step: the state carries the swing under way
    (SwingUnderWay: its lift-off, planned landing and the swing sole's path to it), the swing
    foot is the next swing and its planned landing is P.
    """
    if time is None:
        time = traj.next_connection_time
    if time is None:
        raise ValueError("the trajectory ends in a stop: there is nothing to connect to")
    k = traj.index_at(time)
    rel = time - traj.start_time
    phase = None
    for ph in traj.timeline.phases:
        if ph.start - 1e-9 <= rel < ph.end - 1e-9:
            phase = ph
    if phase is not None and phase.kind == "single":
        return _inside_step(traj, time, k, rel, phase)
    if phase is None:
        raise ValueError(f"t={time} is not in a double support of the trajectory")
    feet = {s: Footprint(s, float(p[k, 0]), float(p[k, 1]), float(p[k, 3]))
            for s, p in traj.soles.items()}
    # The step after the last landed one (the first step in the double support before it).
    step_index = next((i for i, st in enumerate(traj.steps)
                       if traj.timeline.phases and _landed_before(traj, i, rel)), -1) + 1
    nxt = traj.steps[step_index] if step_index < len(traj.steps) else None
    return ConnectionState(
        **_motion_at(traj, time, k), feet=feet,
        next_swing=(nxt.footprint.side if nxt is not None else traj.steps[-1].footprint.side),
        ds_elapsed=rel - phase.ramp_start, ds_duration=phase.ramp_end - phase.ramp_start,
        ds_zmp_from=np.array(phase.zmp_from, float),
        previous_next_landing=nxt.footprint if nxt is not None else None)


def _motion_at(traj, time, k):
    """The ConnectionState fields of ``traj``'s motion at sample ``k`` (time ``time`` [s]):
    root and joints with their derivatives, and the plan the next trajectory may continue."""
    dt = traj.dt
    pos, vel, acc = _derivatives(traj.root_pos, k, dt)
    rpy, rate, racc = _derivatives(np.unwrap(traj.root_rpy, axis=0), k, dt)
    q, qd, qdd = _derivatives(traj.q, k, dt)
    return dict(
        time=float(time), root_pos=pos, root_vel=vel, root_acc=acc, root_rpy=rpy,
        root_rpy_rate=rate, root_rpy_acc=racc, q=q, qd=qd, qdd=qdd,
        trajectory_id=traj.trajectory_id, upper_body_goal=traj.upper_body_target,
        planned_q=traj.q[k:],
        upper_body_wave=None if traj.upper_body_wave is None else traj.upper_body_wave[k:],
        zmp_shift=_remaining_shift(traj, k))


def _remaining_shift(traj, k):
    """``traj.zmp_shift`` from sample ``k`` up to its last non-zero sample, or None."""
    if traj.zmp_shift is None:
        return None
    rest = traj.zmp_shift[k:]
    nonzero = np.flatnonzero(np.any(rest != 0.0, axis=1))
    return rest[:nonzero[-1] + 1].copy() if nonzero.size else None


def _inside_step(traj, time, k, rel, phase):
    """connection_state at sample ``k`` inside the single support ``phase``."""
    dt = traj.dt
    side = phase.swing_to.side
    support = phase.support
    p = traj.soles[support]
    feet = {support: Footprint(support, float(p[k, 0]), float(p[k, 1]), float(p[k, 3])),
            side: phase.swing_from}
    land = k + int(round((phase.end - rel) / dt))
    swing = SwingUnderWay(side=side, elapsed=rel - phase.start,
                          duration=phase.end - phase.start, lift_off=phase.swing_from,
                          landing=phase.swing_to, path=traj.soles[side][k:land + 1].copy())
    return ConnectionState(**_motion_at(traj, time, k), feet=feet, next_swing=side,
                           previous_next_landing=phase.swing_to, swing=swing)


def _landed_before(traj, i, rel):
    """True if step i's swing foot has landed at relative time rel (its single support ended)."""
    singles = [ph for ph in traj.timeline.phases if ph.kind == "single"]
    return singles[i].end <= rel + 1e-9 and (i + 1 >= len(singles) or singles[i + 1].start
                                             > rel - 1e-9)


def _wrap(angle):
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def anchored_to(conn, side, x, y, yaw):
    """``conn`` moved rigidly in the ground plane so that its sole ``side`` is at the measured
    (``x`` [m], ``y`` [m], ``yaw`` [rad]) in odom; returns (ConnectionState, (dx, dy, dyaw)):
    the moved state and the correction (the moved sole minus the planned one, odom [m, m,
    rad]).

    This is how a measured sole is reconciled with the executing trajectory's continuity: the
    transform (a turn about z by dyaw and a shift) moves the root's position, velocity and
    acceleration, its yaw, the planted feet and the previous plan's next landing (Figure 3b's
    P) together. It changes none of the joint positions, velocities and accelerations, so the
    new trajectory continues the executing one exactly in what the robot executes (its joints),
    and its root, ZMP and footprints are planned in odom relative to where the sole really is:
    the next landings correct the drift. Roll, pitch and their rates are about the yawed
    frame and do not change.
    """
    foot = conn.feet[side]
    dyaw = _wrap(float(yaw) - foot.yaw)
    c, s = math.cos(dyaw), math.sin(dyaw)
    rot = np.array([[c, -s], [s, c]])
    shift = np.array([x, y], float) - rot @ np.array([foot.x, foot.y])

    def point(v):
        out = np.array(v, float)
        out[:2] = rot @ out[:2] + shift
        return out

    def vector(v):
        out = np.array(v, float)
        out[:2] = rot @ out[:2]
        return out

    def footprint(f):
        if f is None:
            return None
        px, py = rot @ np.array([f.x, f.y]) + shift
        return Footprint(f.side, float(px), float(py), float(f.yaw + dyaw))

    rpy = np.array(conn.root_rpy, float)
    rpy[2] += dyaw
    swing = conn.swing
    if swing is not None:
        path = np.array(swing.path, float)
        path[:, :2] = path[:, :2] @ rot.T + shift
        path[:, 3] += dyaw
        swing = replace(swing, lift_off=footprint(swing.lift_off),
                        landing=footprint(swing.landing), path=path)
    moved = replace(conn, root_pos=point(conn.root_pos), root_vel=vector(conn.root_vel),
                    root_acc=vector(conn.root_acc), root_rpy=rpy,
                    feet={k: footprint(f) for k, f in conn.feet.items()},
                    previous_next_landing=footprint(conn.previous_next_landing), swing=swing,
                    ds_zmp_from=(None if conn.ds_zmp_from is None
                                 else rot @ np.asarray(conn.ds_zmp_from, float) + shift),
                    zmp_shift=(None if conn.zmp_shift is None
                               else np.asarray(conn.zmp_shift, float) @ rot.T))
    return moved, (float(x - foot.x), float(y - foot.y), dyaw)
