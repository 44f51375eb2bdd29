"""Measured ZMP from the two sole wrenches (vectorised over samples).

Each sole wrench is the ground reaction (force ``f`` [N], torque ``tau`` [N m]) about the sole
frame's origin, in the sole frame. Moved to the world frame about the world origin
(``f_w = R f``, ``tau_w = R tau + p x f_w``) and summed over the feet, the ZMP on the ground
plane ``z = h`` is the point where the horizontal moment vanishes:

    p_x = (-tau_y + h f_x) / f_z,   p_y = (tau_x + h f_y) / f_z,   p_z = h

(the moment about (0, 0, h) is ``tau - (0, 0, h) x f``). With too little vertical force the
ZMP is undefined: then ``valid`` is False and the point returned is the midpoint of the two
sole origins on the ground plane (finite, never NaN).
"""

import numpy as np

import h7_description as hd

from .errors import InvalidReference


def cross(a, b):
    """Cross product of (..., 3) arrays (np.cross is slow for the small arrays of one tick)."""
    a1, a2, a3 = a[..., 0], a[..., 1], a[..., 2]
    b1, b2, b3 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a2 * b3 - a3 * b2, a3 * b1 - a1 * b3, a1 * b2 - a2 * b1], axis=-1)


def wrench_in_world(sole_position, sole_orientation, force, torque):
    """Sole wrenches moved to the world frame about the world origin.

    ``sole_position`` (..., 3) [m], ``sole_orientation`` (..., 4) xyzw, ``force`` (..., 3) [N]
    and ``torque`` (..., 3) [N m] in the sole frame -> (force_w, torque_w), each (..., 3).
    """
    r = hd.quaternion_matrix(sole_orientation)
    f_w = (r @ np.asarray(force, dtype=float)[..., None])[..., 0]
    t_w = (r @ np.asarray(torque, dtype=float)[..., None])[..., 0]
    t_w = t_w + cross(np.asarray(sole_position, dtype=float), f_w)
    return f_w, t_w


def measured_zmp(sole_positions, sole_orientations, forces, torques, ground_height=0.0,
                 min_normal_force=10.0):
    """ZMP in the world frame from the sole wrenches of both feet.

    Shapes: ``sole_positions`` (..., 2, 3) [m] and ``sole_orientations`` (..., 2, 4) (x, y, z, w)
    of the sole frames in the world; ``forces`` (..., 2, 3) [N] and ``torques`` (..., 2, 3)
    [N m] in each sole frame about its origin. ``ground_height`` [m]; the ZMP is valid when
    the total vertical force exceeds ``min_normal_force`` [N].

    Returns ``(zmp, valid)``: (..., 3) [m] in the world frame and (...,) bool.
    """
    p = np.asarray(sole_positions, dtype=float)
    f = np.asarray(forces, dtype=float)
    t = np.asarray(torques, dtype=float)
    if p.shape[-2:] != (2, 3) or f.shape != p.shape or t.shape != p.shape:
        raise InvalidReference(
            f"measured_zmp wants (..., 2, 3) arrays, got {p.shape}, {f.shape}, {t.shape}")
    f_w, t_w = wrench_in_world(p, sole_orientations, f, t)
    f_sum = f_w.sum(axis=-2)
    t_sum = t_w.sum(axis=-2)
    fz = f_sum[..., 2]
    valid = np.isfinite(fz) & (fz > min_normal_force)
    safe_fz = np.where(valid, fz, 1.0)
    h = float(ground_height)
    zx = (-t_sum[..., 1] + h * f_sum[..., 0]) / safe_fz
    zy = (t_sum[..., 0] + h * f_sum[..., 1]) / safe_fz
    mid = p.mean(axis=-2)
    zmp = np.stack([np.where(valid, zx, mid[..., 0]), np.where(valid, zy, mid[..., 1]),
                    np.full_like(fz, h)], axis=-1)
    return zmp, valid


def sole_cop(force, torque, min_normal_force=10.0):
    """Centre of pressure of one sole in its own frame, (..., 2) [m], and (...,) validity.

    ``force`` (..., 3) [N], ``torque`` (..., 3) [N m] about the sole origin (on the sole plane).
    """
    f = np.asarray(force, dtype=float)
    t = np.asarray(torque, dtype=float)
    valid = f[..., 2] > min_normal_force
    fz = np.where(valid, f[..., 2], 1.0)
    cop = np.stack([-t[..., 1] / fz, t[..., 0] / fz], axis=-1)
    return np.where(valid[..., None], cop, 0.0), valid
