"""Hand-made trajectories for tests and demos: standing legs (reset pose) and one arm joint that
makes a smooth raise-and-lower bump. The motion is a function of absolute time, so trajectories
sampled from it at different start times connect exactly (same position and velocity at t2).
"""

import numpy as np
from h7_description import JOINT_NAMES, reset_pose_array

from .store import make_trajectory

DEFAULT_JOINT = "r_shoulder_pitch"


def arm_bump(times, motion_start, motion_duration, amplitude, joint=DEFAULT_JOINT):
    """Positions (M, 36) [rad] and velocities (M, 36) [rad/s] at absolute ``times`` (M,) [s].

    The joint follows reset + amplitude * sin^2(pi (t - motion_start) / motion_duration) inside
    [motion_start, motion_start + motion_duration] and rests at the reset pose outside (zero
    velocity at both ends, C1 everywhere).
    """
    times = np.asarray(times, dtype=float).reshape(-1)
    j = JOINT_NAMES.index(joint)
    pos = np.tile(reset_pose_array(), (times.shape[0], 1))
    vel = np.zeros_like(pos)
    phase = np.clip((times - motion_start) / motion_duration, 0.0, 1.0)
    inside = (phase > 0.0) & (phase < 1.0)
    pos[:, j] += amplitude * np.sin(np.pi * phase) ** 2
    vel[:, j] = np.where(inside, amplitude * np.pi / motion_duration
                         * np.sin(2.0 * np.pi * phase), 0.0)
    return pos, vel


def arm_bump_arrays(start_time, duration, motion_start, motion_duration, amplitude=0.3,
                    dt=0.005, joint=DEFAULT_JOINT):
    """Grid arrays of an arm-bump trajectory: (time_from_start (N,), positions, velocities)."""
    n = int(round(duration / dt)) + 1
    tfs = dt * np.arange(n)
    pos, vel = arm_bump(start_time + tfs, motion_start, motion_duration, amplitude, joint)
    return tfs, pos, vel


def arm_bump_trajectory(trajectory_id, start_time, duration=1.0, motion_start=None,
                        motion_duration=0.6, amplitude=0.3, next_connection_time=None,
                        connected_to="", dt=0.005, joint=DEFAULT_JOINT):
    """A StoredTrajectory of the arm bump on [start_time, start_time + duration] [s].

    motion_start defaults to start_time; next_connection_time to the middle of the trajectory.
    """
    motion_start = start_time if motion_start is None else motion_start
    tfs, pos, vel = arm_bump_arrays(start_time, duration, motion_start, motion_duration,
                                    amplitude, dt, joint)
    nct = start_time + 0.5 * duration if next_connection_time is None else next_connection_time
    return make_trajectory(trajectory_id, start_time, tfs, pos, vel, nct,
                           start_time + float(tfs[-1]), connected_to)
