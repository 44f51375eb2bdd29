"""The base's attitude against the one its reference gives it: the tilt a fall is judged by.

A torso posture command tilts ``base_link`` on purpose (up to about 18 deg with the generator's
roll and pitch limits together), so "tilted more than 20 deg from upright" would call a robot
that does what it was told a fall. What counts is the tilt *from the referenced attitude*: the
one that puts the referenced stance sole flat on the ground (every planned sole is flat), from
the joint references alone, so a robot's controller and the simulator compute it the same way.

Rotations are (3, 3) matrices, base_link to a gravity-aligned frame (z up); yaw never enters.
"""

import math

import numpy as np


def quaternion_matrix(quaternion_xyzw):
    """Rotations (..., 3, 3) of quaternions (..., 4) in (x, y, z, w) order, normalised first
    (a frame's orientation: its axes as the columns, in the parent frame)."""
    q = np.asarray(quaternion_xyzw, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    r = np.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
        2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
        2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y),
    ], axis=-1)
    return r.reshape(q.shape[:-1] + (3, 3))


def tilt_of(quaternion_xyzw):
    """Angle [rad] between the z axis of a frame with orientation (x, y, z, w) and world up.

    Vectorised: (..., 4) -> (...,); NaN where the quaternion is not one (zero norm or not
    finite), so a sensor's garbage is never read as upright.
    """
    q = np.asarray(quaternion_xyzw, dtype=float)
    n = np.linalg.norm(q, axis=-1)
    valid = np.isfinite(n) & (n > 1e-9)
    safe = np.where(valid, n, 1.0)
    x, y = q[..., 0] / safe, q[..., 1] / safe
    # R[2, 2] of the rotation matrix: the cosine of the tilt.
    tilt = np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0))
    return np.where(valid, tilt, np.nan)


def yaw_free(rotation):
    """``rotation`` with its yaw (heading of its x axis) removed: Rz(-yaw) R."""
    r = np.asarray(rotation, float)
    yaw = math.atan2(r[1, 0], r[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]) @ r


def referenced_base_attitude(sole_positions, sole_rotations):
    """The base attitude (3, 3), yaw removed, that puts the lower of the referenced soles flat.

    sole_positions (2, 3) [m] and sole_rotations (2, 3, 3): each sole frame in base_link, from
    the joint references (forward kinematics). The lower sole is the one further along the
    base's -z; in double support both are flat and either gives the same attitude.
    """
    pos = np.asarray(sole_positions, float)
    rot = np.asarray(sole_rotations, float)
    stance = int(np.argmin(pos[:, 2]))
    return yaw_free(rot[stance].T)


def tilt_from(rotation, reference):
    """Angle [rad] between the z axis of ``rotation`` and that of ``reference`` (both yaw
    removed)."""
    z = yaw_free(rotation)[:, 2] @ yaw_free(reference)[:, 2]
    return math.acos(max(-1.0, min(1.0, float(z))))
