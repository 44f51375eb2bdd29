"""Cubic Hermite sampling of a stored trajectory at arbitrary times, vectorised.

Between grid samples k and k+1 the position is the cubic that matches both samples' positions
and velocities (C1 across samples), so a 5 ms generator grid gives smooth 1 kHz references and
the splice keeps the generator's velocity continuity. One call samples many query times at once;
the 1 kHz path samples a whole chunk per call and only indexes the result.
"""

from dataclasses import dataclass

import numpy as np

import h7_description as hd

from .errors import InvalidQuery


@dataclass(frozen=True)
class Samples:
    """References at M query times.

    times: (M,) [s, sim time]; positions: (M, 36) [rad]; velocities: (M, 36) [rad/s];
    valid: (M,) bool, False before the trajectory's start (those rows are NaN).
    """

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    valid: np.ndarray


def hermite(time_from_start, positions, velocities, t_rel):
    """Cubic Hermite interpolation on a grid.

    time_from_start: (N,) [s] strictly increasing; positions (N, n), velocities (N, n);
    t_rel: (M,) query times relative to the grid's start [s], inside [tfs[0], tfs[-1]]
    (callers clamp). Returns (positions (M, n), velocities (M, n)).
    """
    tfs = time_from_start
    k = np.clip(np.searchsorted(tfs, t_rel, side="right") - 1, 0, tfs.shape[0] - 2)
    h = (tfs[k + 1] - tfs[k])[:, None]
    s = (t_rel - tfs[k])[:, None] / h
    s2 = s * s
    s3 = s2 * s
    p0, p1 = positions[k], positions[k + 1]
    m0, m1 = velocities[k] * h, velocities[k + 1] * h
    pos = ((2.0 * s3 - 3.0 * s2 + 1.0) * p0 + (s3 - 2.0 * s2 + s) * m0
           + (3.0 * s2 - 2.0 * s3) * p1 + (s3 - s2) * m1)
    vel = ((6.0 * s2 - 6.0 * s) * p0 + (3.0 * s2 - 4.0 * s + 1.0) * m0
           + (6.0 * s - 6.0 * s2) * p1 + (3.0 * s2 - 2.0 * s) * m1) / h
    return pos, vel


def sample_trajectory(trajectory, times):
    """Sample a StoredTrajectory at absolute ``times`` (M,) [s, sim time].

    Before the start: invalid (NaN). Inside: Hermite. After the last sample: the final
    position held with zero velocity (every trajectory ends standing still).
    """
    times = np.asarray(times, dtype=float).reshape(-1)
    if not np.isfinite(times).all():
        raise InvalidQuery("non-finite sample time", times[~np.isfinite(times)][0])
    t_rel = times - trajectory.start_time
    tfs = trajectory.time_from_start
    valid = t_rel >= 0.0
    inside = valid & (t_rel <= tfs[-1])
    n = trajectory.positions.shape[1]
    pos = np.full((times.shape[0], n), np.nan)
    vel = np.full((times.shape[0], n), np.nan)
    if inside.any():
        pos[inside], vel[inside] = hermite(tfs, trajectory.positions, trajectory.velocities,
                                           t_rel[inside])
    after = t_rel > tfs[-1]
    pos[after] = trajectory.positions[-1]
    vel[after] = 0.0
    return Samples(times=times, positions=pos, velocities=vel, valid=valid)


def tick_times(t_from, n_ticks, tick):
    """(n_ticks,) servo tick times t_from + k * tick [s]."""
    if not (np.isfinite(t_from) and np.isfinite(tick) and tick > 0 and n_ticks >= 1):
        raise InvalidQuery("tick window", (t_from, n_ticks, tick))
    return t_from + tick * np.arange(int(n_ticks))


def ceil_to_tick(t, tick):
    """Smallest multiple of ``tick`` >= t (with 1e-9 s slack for float noise) [s]."""
    return float(np.ceil(t / tick - 1e-6) * tick)


def interp_zmp(trajectory, times):
    """Desired ZMP (M, 2) [m, odom] at ``times`` by linear interpolation; NaN without ZMP."""
    times = np.asarray(times, dtype=float).reshape(-1)
    if trajectory.zmp_desired is None:
        return np.full((times.shape[0], 2), np.nan)
    grid = trajectory.times
    z = trajectory.zmp_desired
    return np.stack([np.interp(times, grid, z[:, 0]), np.interp(times, grid, z[:, 1])], axis=1)


def zmp_in_base(trajectory, times):
    """Desired ZMP (M, 3) [m] expressed in the trajectory's own base_link frame at ``times``
    (what the robot's balancer takes: the plan's feet and ZMP relative to its body, free of
    any drift of odom); NaN without desired ZMP or root poses."""
    times = np.asarray(times, dtype=float).reshape(-1)
    if trajectory.zmp_desired is None or trajectory.root_pose is None:
        return np.full((times.shape[0], 3), np.nan)
    grid = trajectory.times
    r = trajectory.root_pose
    pose = np.stack([np.interp(times, grid, r[:, i]) for i in range(7)], axis=1)
    rot = hd.quaternion_matrix(pose[:, 3:])
    world = np.concatenate([interp_zmp(trajectory, times), np.zeros((times.shape[0], 1))],
                           axis=1)
    return np.einsum("kji,kj->ki", rot, world - pose[:, :3])
