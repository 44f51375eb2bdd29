"""The stored trajectory: what the generator sent, checked and in canonical joint order.

A :class:`StoredTrajectory` is immutable; :func:`make_trajectory` builds one from raw arrays
(as the node gets them from a JointTrajectory) and raises
:class:`~trajectory_manager.errors.MalformedTrajectory` naming the failed check.
"""

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np
from h7_description import JOINT_NAMES, joint_limit_arrays, reset_pose_array

from .errors import MalformedTrajectory

N_JOINTS = len(JOINT_NAMES)


@dataclass(frozen=True, eq=False)
class StoredTrajectory:
    """One generated trajectory on its time grid.

    trajectory_id: unique id assigned by the generator.
    start_time [s, sim time]: t0, the connection time t2 it was generated for.
    time_from_start: (N,) [s], strictly increasing, first element 0.
    positions: (N, 36) [rad], velocities: (N, 36) [rad/s], ``h7_description.JOINT_NAMES`` order.
    next_connection_time [s, sim time]: where the next trajectory should take over (mid double
        support after the first step).
    end_time [s, sim time]: end of the motion (the robot stands still from here).
    connected_to: id of the trajectory this one continues ("" = from standing).
    zmp_desired: optional (N, 2) desired ZMP on the same grid, world frame ``odom`` [m].
    root_pose: optional (N, 7) base_link pose on the same grid in ``odom``: x, y, z [m],
        quaternion x, y, z, w.
    """

    trajectory_id: str
    start_time: float
    time_from_start: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    next_connection_time: float
    end_time: float
    connected_to: str = ""
    zmp_desired: Optional[np.ndarray] = None
    root_pose: Optional[np.ndarray] = None

    @property
    def n_samples(self):
        """Number of grid samples N."""
        return int(self.time_from_start.shape[0])

    @property
    def dt(self):
        """Nominal grid step [s] (the first interval; 5 ms from the generator)."""
        return float(self.time_from_start[1] - self.time_from_start[0])

    @property
    def times(self):
        """(N,) absolute sample times [s, sim time]."""
        return self.start_time + self.time_from_start

    @property
    def grid_end(self):
        """Time of the last sample [s, sim time]; after it the final sample is held."""
        return self.start_time + float(self.time_from_start[-1])


def _frozen(array):
    array = np.array(array, dtype=float)  # copy: the stored trajectory owns its data
    array.flags.writeable = False
    return array


def reorder_columns(joint_names, positions, velocities):
    """Reorder (N, n) arrays given in ``joint_names`` order into ``JOINT_NAMES`` order.

    Raises MalformedTrajectory on a wrong joint count, duplicate or unknown names.
    """
    names = list(joint_names)
    if len(names) != N_JOINTS:
        raise MalformedTrajectory("joint_count", len(names), f"expected {N_JOINTS} joints")
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise MalformedTrajectory("duplicate_joint", dup[0])
    index = {n: i for i, n in enumerate(names)}
    unknown = [n for n in names if n not in _CANONICAL_INDEX]
    if unknown:
        raise MalformedTrajectory("unknown_joint", unknown[0])
    order = np.array([index[n] for n in JOINT_NAMES])
    return positions[:, order], velocities[:, order]


_CANONICAL_INDEX = {n: i for i, n in enumerate(JOINT_NAMES)}
_LOWER, _UPPER, _VEL_LIMIT, _ = joint_limit_arrays()
# The range check accepts the reset pose by definition: h7_description's reset pose has
# joints outside their range (l/r_finger3 at 0, range -90..-2 deg), and the manager holds it.
_RESET = reset_pose_array()
_LOWER, _UPPER = np.minimum(_LOWER, _RESET), np.maximum(_UPPER, _RESET)


def _finite_time(name, value):
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise MalformedTrajectory(name, value, "not a number") from None
    if not math.isfinite(value):
        raise MalformedTrajectory(name, value, "not finite")
    return value


def make_trajectory(trajectory_id, start_time, time_from_start, positions, velocities,
                    next_connection_time, end_time, connected_to="", joint_names=JOINT_NAMES,
                    zmp_desired=None, acceptance=None, time_tolerance=1e-6):
    """Check raw arrays and build a :class:`StoredTrajectory`.

    time_from_start: (N,) [s]; positions, velocities: (N, n) [rad, rad/s] in ``joint_names``
    order (any order of the 36 ``JOINT_NAMES``). ``acceptance`` (an AcceptanceParams) sets the
    joint-range margin and velocity factor of the magnitude check (joint ranges widened to
    include the reset pose); None skips that check.
    Raises MalformedTrajectory (check names: ``id``, ``start_time``, ``samples``, ``shape``,
    ``non_finite``, ``joint_count``, ``duplicate_joint``, ``unknown_joint``, ``first_time``,
    ``non_monotonic``, ``next_connection_time``, ``end_time``, ``joint_range``,
    ``joint_velocity``, ``zmp_shape``).
    """
    if not isinstance(trajectory_id, str) or not trajectory_id:
        raise MalformedTrajectory("id", trajectory_id, "empty trajectory_id")
    start_time = _finite_time("start_time", start_time)
    tfs = np.asarray(time_from_start, dtype=float).reshape(-1)
    pos = np.asarray(positions, dtype=float)
    vel = np.asarray(velocities, dtype=float)
    if tfs.shape[0] < 2:
        raise MalformedTrajectory("samples", int(tfs.shape[0]), "need at least 2 points")
    n = tfs.shape[0]
    if pos.ndim != 2 or vel.ndim != 2 or pos.shape[0] != n or vel.shape != pos.shape:
        raise MalformedTrajectory("shape", (tuple(pos.shape), tuple(vel.shape)),
                                  f"expected ({n}, {N_JOINTS}) positions and velocities")
    pos, vel = reorder_columns(joint_names, pos, vel)
    for label, arr in (("time_from_start", tfs), ("positions", pos), ("velocities", vel)):
        bad = ~np.isfinite(arr)
        if bad.any():
            k = int(np.argwhere(bad)[0][0])
            raise MalformedTrajectory("non_finite", label, f"first at sample {k}")
    if abs(tfs[0]) > time_tolerance:
        raise MalformedTrajectory("first_time", float(tfs[0]), "first point must be at 0 s")
    steps = np.diff(tfs)
    if (steps <= 0.0).any():
        k = int(np.argmax(steps <= 0.0))
        raise MalformedTrajectory("non_monotonic", float(tfs[k + 1]), f"at sample {k + 1}")
    grid_end = start_time + float(tfs[-1])
    nct = _finite_time("next_connection_time", next_connection_time)
    end = _finite_time("end_time", end_time)
    if not (start_time < nct <= grid_end + time_tolerance):
        raise MalformedTrajectory("next_connection_time", nct,
                                  f"outside ({start_time}, {grid_end}]")
    if not (start_time < end <= grid_end + time_tolerance):
        raise MalformedTrajectory("end_time", end, f"outside ({start_time}, {grid_end}]")
    if acceptance is not None:
        margin = acceptance.position_limit_margin
        out = (pos < _LOWER - margin) | (pos > _UPPER + margin)
        if out.any():
            k, j = (int(i) for i in np.argwhere(out)[0])
            raise MalformedTrajectory("joint_range", float(pos[k, j]),
                                      f"{JOINT_NAMES[j]} at sample {k}")
        fast = np.abs(vel) > _VEL_LIMIT * acceptance.velocity_limit_factor
        if fast.any():
            k, j = (int(i) for i in np.argwhere(fast)[0])
            raise MalformedTrajectory("joint_velocity", float(vel[k, j]),
                                      f"{JOINT_NAMES[j]} at sample {k}")
    zmp = None
    if zmp_desired is not None:
        zmp = np.asarray(zmp_desired, dtype=float)
        if zmp.shape != (n, 2) or not np.isfinite(zmp).all():
            raise MalformedTrajectory("zmp_shape", tuple(zmp.shape), f"expected finite ({n}, 2)")
        zmp = _frozen(zmp)
    return StoredTrajectory(
        trajectory_id=trajectory_id, start_time=start_time, time_from_start=_frozen(tfs),
        positions=_frozen(pos), velocities=_frozen(vel), next_connection_time=nct,
        end_time=end, connected_to=str(connected_to or ""), zmp_desired=zmp)


def resample_zmp(trajectory, times, zmp_xy):
    """Desired ZMP samples ``zmp_xy`` (M, 2) [m] at absolute ``times`` (M,) [s], linearly
    resampled onto the trajectory's grid: returns an (N, 2) array (held constant outside)."""
    times = np.asarray(times, dtype=float).reshape(-1)
    zmp_xy = np.asarray(zmp_xy, dtype=float)
    if times.shape[0] < 1 or zmp_xy.shape != (times.shape[0], 2):
        raise MalformedTrajectory("zmp_shape", tuple(zmp_xy.shape), "expected (M, 2), M >= 1")
    if not (np.isfinite(times).all() and np.isfinite(zmp_xy).all()):
        raise MalformedTrajectory("non_finite", "zmp")
    if (np.diff(times) < 0.0).any():
        raise MalformedTrajectory("non_monotonic", "zmp times")
    grid = trajectory.times
    return np.stack([np.interp(grid, times, zmp_xy[:, 0]),
                     np.interp(grid, times, zmp_xy[:, 1])], axis=1)


def resample_root(trajectory, times, poses):
    """base_link poses ``poses`` (M, 7) [m, quaternion xyzw] at absolute ``times`` (M,) [s],
    linearly resampled onto the trajectory's grid (quaternions renormalised, signs made
    continuous first): an (N, 7) array (held constant outside)."""
    times = np.asarray(times, dtype=float).reshape(-1)
    poses = np.array(poses, dtype=float)
    if times.shape[0] < 1 or poses.shape != (times.shape[0], 7):
        raise MalformedTrajectory("root_shape", tuple(poses.shape), "expected (M, 7), M >= 1")
    if not (np.isfinite(times).all() and np.isfinite(poses).all()):
        raise MalformedTrajectory("non_finite", "root poses")
    if (np.diff(times) < 0.0).any():
        raise MalformedTrajectory("non_monotonic", "root times")
    quat = poses[:, 3:]
    flip = np.cumprod(np.where(np.sum(quat[1:] * quat[:-1], axis=1) < 0.0, -1.0, 1.0))
    quat[1:] *= flip[:, None]
    grid = trajectory.times
    out = np.stack([np.interp(grid, times, poses[:, i]) for i in range(7)], axis=1)
    norm = np.linalg.norm(out[:, 3:], axis=1, keepdims=True)
    if (norm < 1e-9).any():
        raise MalformedTrajectory("root_quaternion", "zero norm")
    out[:, 3:] /= norm
    return out
