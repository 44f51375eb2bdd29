"""Planar (SE(2)) pose arithmetic and the H7 foot/hip geometry the planner needs.

Poses are ``(..., 3)`` arrays ``(x [m], y [m], yaw [rad])``; every function broadcasts over the
leading axes, so a batch of N landings is one call.
"""

from dataclasses import dataclass

import numpy as np

from h7_description import leg_geometry


def wrap_angle(angle):
    """Angle(s) wrapped to [-pi, pi) [rad]."""
    return (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def rotate(x, y, yaw):
    """Rotate the vector(s) (x, y) by ``yaw`` [rad]; returns (x', y')."""
    c, s = np.cos(yaw), np.sin(yaw)
    return c * x - s * y, s * x + c * y


def compose(base, rel):
    """Pose ``rel`` (expressed in the frame of ``base``) expressed in base's parent frame."""
    base = np.asarray(base, dtype=float)
    rel = np.asarray(rel, dtype=float)
    dx, dy = rotate(rel[..., 0], rel[..., 1], base[..., 2])
    return np.stack(
        [base[..., 0] + dx, base[..., 1] + dy, wrap_angle(base[..., 2] + rel[..., 2])], axis=-1
    )


def relative(base, pose):
    """Pose ``pose`` (parent frame) expressed in the frame of ``base``."""
    base = np.asarray(base, dtype=float)
    pose = np.asarray(pose, dtype=float)
    dx, dy = rotate(pose[..., 0] - base[..., 0], pose[..., 1] - base[..., 1], -base[..., 2])
    return np.stack([dx, dy, wrap_angle(pose[..., 2] - base[..., 2])], axis=-1)


@dataclass(frozen=True)
class FootGeometry:
    """What the planner needs of the H7 legs, all from ``h7_description.leg_geometry()`` [m].

    ``neutral_width`` is the distance between the sole centres when the feet stand side by side
    under the hips (2 x hip y offset = 0.176 m); ``sole_length`` x ``sole_width`` the sole
    rectangle centred on the sole frame; ``ankle_ahead`` how far the sole centre is ahead of
    the ankle (x of ``ankle_to_sole``); ``hip_x``, ``hip_y`` the left hip point in the root
    frame (the right mirrors y); ``max_hip_to_ankle`` the stretched-leg length.
    """

    neutral_width: float
    sole_length: float
    sole_width: float
    ankle_ahead: float
    hip_x: float
    hip_y: float
    max_hip_to_ankle: float

    @classmethod
    def from_h7(cls):
        g = leg_geometry()
        return cls(
            neutral_width=2.0 * float(g.hip[1]),
            sole_length=float(g.sole_length),
            sole_width=float(g.sole_width),
            ankle_ahead=float(g.ankle_to_sole[0]),
            hip_x=float(g.hip[0]),
            hip_y=float(g.hip[1]),
            max_hip_to_ankle=float(g.max_hip_to_ankle),
        )

    def ankle_xy(self, sole):
        """Ankle point(s) under sole pose(s) ``sole`` (..., 3) -> (..., 2) [m]."""
        sole = np.asarray(sole, dtype=float)
        dx, dy = rotate(self.ankle_ahead, 0.0, sole[..., 2])
        return np.stack([sole[..., 0] - dx, sole[..., 1] - dy], axis=-1)

    def sole_corners(self, sole):
        """Corners of the sole rectangle(s) at pose(s) ``sole`` (..., 3) -> (..., 4, 2) [m]."""
        sole = np.asarray(sole, dtype=float)
        hl, hw = self.sole_length / 2.0, self.sole_width / 2.0
        cx = np.array([hl, -hl, -hl, hl])
        cy = np.array([hw, hw, -hw, -hw])
        yaw = sole[..., 2][..., None]
        rx, ry = rotate(cx, cy, yaw)
        return np.stack([sole[..., 0][..., None] + rx, sole[..., 1][..., None] + ry], axis=-1)
