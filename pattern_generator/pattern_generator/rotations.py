"""Roll-pitch-yaw rotations over arrays of samples (R = Rz(yaw) Ry(pitch) Rx(roll))."""

import numpy as np


def rpy_to_matrix(rpy):
    """(N, 3) roll, pitch, yaw [rad] -> (N, 3, 3) rotation matrices."""
    r, p, y = rpy[:, 0], rpy[:, 1], rpy[:, 2]
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    m = np.empty((rpy.shape[0], 3, 3))
    m[:, 0, 0] = cy * cp
    m[:, 0, 1] = cy * sp * sr - sy * cr
    m[:, 0, 2] = cy * sp * cr + sy * sr
    m[:, 1, 0] = sy * cp
    m[:, 1, 1] = sy * sp * sr + cy * cr
    m[:, 1, 2] = sy * sp * cr - cy * sr
    m[:, 2, 0] = -sp
    m[:, 2, 1] = cp * sr
    m[:, 2, 2] = cp * cr
    return m


def yaw_to_matrix(yaw):
    """(N,) yaw [rad] -> (N, 3, 3) rotations about z."""
    c, s = np.cos(yaw), np.sin(yaw)
    m = np.zeros((yaw.shape[0], 3, 3))
    m[:, 0, 0] = c
    m[:, 0, 1] = -s
    m[:, 1, 0] = s
    m[:, 1, 1] = c
    m[:, 2, 2] = 1.0
    return m


def matrix_to_rpy(m):
    """(N, 3, 3) -> (N, 3) roll, pitch, yaw [rad] (pitch in (-pi/2, pi/2))."""
    return np.stack([
        np.arctan2(m[:, 2, 1], m[:, 2, 2]),
        np.arcsin(np.clip(-m[:, 2, 0], -1.0, 1.0)),
        np.arctan2(m[:, 1, 0], m[:, 0, 0]),
    ], axis=1)
