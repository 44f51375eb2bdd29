"""A walk generated ahead and played straight into the simulator, for in-process benches.

The planner, generator and validation cores are chained as the nodes chain them
(bench/refusals.py's Chain): every trajectory connects to the previous one at its next
connection time, the last one runs into its stop. The result is sampled at the servo rate
with the manager's Hermite sampling, with the desired ZMP expressed in the referenced
base_link frame (what the trajectory manager streams to the robot's balancer). Nothing
measured goes back into planning, exactly as in the system today, so a bench that plays this
reference and the system's references are the same motion.
"""

import os
import sys
from dataclasses import dataclass

import numpy as np

from pattern_generator.connection import connection_state
from pattern_generator.generator import standing_state
from trajectory_manager.sampling import hermite

import h7_description as hd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from refusals import Chain  # noqa: E402

from h7_bringup.walking_demo import Segment  # noqa: E402


@dataclass(frozen=True)
class WalkReference:
    """Servo-rate reference from time 0 (the reset pose held until ``start``).

    dt [s]; q, dq: (M, 36) [rad, rad/s]; zmp_in_base: (M, 3) [m], NaN before the walk;
    support: (M,) 0 double, 1 left, 2 right; trajectories: the generated ones.
    """

    dt: float
    q: np.ndarray
    dq: np.ndarray
    zmp_in_base: np.ndarray
    support: np.ndarray
    trajectories: tuple

    @property
    def n_ticks(self):
        return self.q.shape[0]

    def single_support_starts(self):
        """Ticks where a single support begins."""
        s = self.support
        return np.flatnonzero((s[1:] != 0) & (s[:-1] == 0)) + 1


def walk_reference(vx=0.15, vy=0.0, wz=0.0, step_cycle=1.0, walk_time=10.0, start=1.0,
                   tail=3.0, dt=1e-3, segments=None):
    """Generate and sample a walk of ``walk_time`` [s] at the command (vx, vy [m/s], wz
    [rad/s], step_cycle [s]) starting from standing at ``start`` [s], plus ``tail`` [s] of
    standing after the stop. ``segments``: a sequence of walking_demo Segments walked one
    after the other instead (each from the first connection at or after its start)."""
    chain = Chain()
    if segments is None:
        segments = (Segment(walk_time, vx, vy, wz, step_cycle),)
    ends = start + np.cumsum([seg.duration for seg in segments])
    stop = Segment(1.0)
    conn, executing, trajs = standing_state(start), None, []
    while True:
        walking = conn.time < ends[-1]
        seg = segments[int(np.searchsorted(ends, conn.time, side="right"))] if walking \
            else stop
        outcome = chain.generate(conn, executing is None, seg, executing)
        if outcome is None or outcome.best is None or outcome.degraded:
            first = None if outcome is None or not outcome.attempts else outcome.attempts[0]
            raise RuntimeError(f"walk reference refused at {conn.time:.3f} s: "
                               f"{None if first is None else (first.failure, first.detail)}")
        traj = outcome.best.trajectory
        trajs.append(traj)
        executing = traj
        if traj.next_connection_time is None or not walking:
            break
        conn = connection_state(traj)
    end = trajs[-1].end_time + tail
    t = dt * np.arange(int(round(end / dt)) + 1)
    q, dq, zmp, support = sample_references(trajs, t)
    return WalkReference(dt, q, dq, zmp, support, tuple(trajs))


def trajectory_samples(trajs, t):
    """For each trajectory of the chain ``trajs`` (each starting where the one before is
    left): (trajectory, rows (M,) bool of the times ``t`` (M,) [s] it plays, their time into
    it [s] clipped to its duration, the nearest sample index of each)."""
    starts = np.array([tr.start_time for tr in trajs])
    seg_of = np.searchsorted(starts, t, side="right") - 1
    for k, tr in enumerate(trajs):
        rows = seg_of == k
        rel = np.clip(t[rows] - tr.start_time, 0.0, tr.duration)
        yield tr, rows, rel, np.clip(np.round(rel / tr.dt).astype(int), 0, tr.t.size - 1)


def sample_references(trajs, t):
    """The servo references of the chain ``trajs`` (each starting where the one before is
    left) at times ``t`` (M,) [s]: q, dq (M, 36), zmp_in_base (M, 3) (NaN before the first,
    the reset pose there), support (M,); after the last one its final pose is held."""
    q = np.tile(hd.reset_pose_array(), (t.size, 1))
    dq = np.zeros_like(q)
    zmp = np.full((t.size, 3), np.nan)
    support = np.zeros(t.size, dtype=np.int8)
    for tr, rows, rel, i in trajectory_samples(trajs, t):
        q[rows], dq[rows] = hermite(tr.t - tr.t[0], tr.q, tr.qd, rel)
        dq[rows & (t > tr.end_time)] = 0.0
        world = np.concatenate([tr.zmp_desired[i], np.zeros((i.size, 1))], axis=1)
        zmp[rows] = np.einsum("kji,kj->ki", tr.root_rot[i], world - tr.root_pos[i])
        support[rows] = tr.support[i]
    return q, dq, zmp, support
