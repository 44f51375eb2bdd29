"""The state a trajectory hands over at its connection time (paper section 2.3)."""

import numpy as np

from .footprints import Footprint
from .trajectory import ConnectionState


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

    The connection happens at mid double support, with both feet planted: the feet of the
    state are where the trajectory has them, the next swing foot is the one of its second
    step, and the plan it had for that step is Figure 3b's P.
    """
    if time is None:
        time = traj.next_connection_time
    if time is None:
        raise ValueError("the trajectory ends in a stop: there is nothing to connect to")
    k = traj.index_at(time)
    dt = traj.dt
    rel = time - traj.start_time
    phase = None
    for ph in traj.timeline.phases:
        if ph.kind == "double" and ph.start - 1e-9 <= rel < ph.end - 1e-9:
            phase = ph
    if phase is None:
        raise ValueError(f"t={time} is not in a double support of the trajectory")
    feet = {s: Footprint(s, float(p[k, 0]), float(p[k, 1]), float(p[k, 3]))
            for s, p in traj.soles.items()}
    step_index = next(i for i, st in enumerate(traj.steps)
                      if traj.timeline.phases and _landed_before(traj, i, rel)) + 1
    nxt = traj.steps[step_index] if step_index < len(traj.steps) else None
    pos, vel, acc = _derivatives(traj.root_pos, k, dt)
    rpy, rate, racc = _derivatives(np.unwrap(traj.root_rpy, axis=0), k, dt)
    q, qd, qdd = _derivatives(traj.q, k, dt)
    return ConnectionState(
        time=float(time), root_pos=pos, root_vel=vel, root_acc=acc, root_rpy=rpy,
        root_rpy_rate=rate, root_rpy_acc=racc, q=q, qd=qd, qdd=qdd, feet=feet,
        next_swing=(nxt.footprint.side if nxt is not None else traj.steps[-1].footprint.side),
        ds_elapsed=rel - phase.ramp_start, ds_duration=phase.ramp_end - phase.ramp_start,
        previous_next_landing=nxt.footprint if nxt is not None else None,
        trajectory_id=traj.trajectory_id, upper_body_goal=traj.upper_body_target,
        planned_q=traj.q[k:],
        upper_body_wave=None if traj.upper_body_wave is None else traj.upper_body_wave[k:])


def _landed_before(traj, i, rel):
    """True if step i's swing foot has landed at relative time rel (its single support ended)."""
    singles = [ph for ph in traj.timeline.phases if ph.kind == "single"]
    return singles[i].end <= rel + 1e-9 and (i + 1 >= len(singles) or singles[i + 1].start
                                             > rel - 1e-9)
