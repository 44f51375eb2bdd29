"""Independent geometry checks for the footprint planner tests (not using the package's code)."""

import math

import numpy as np


def rectangle_corners(x, y, yaw, length, width):
    c, s = math.cos(yaw), math.sin(yaw)
    pts = []
    for dx, dy in ((length / 2, width / 2), (-length / 2, width / 2),
                   (-length / 2, -width / 2), (length / 2, -width / 2)):
        pts.append((x + c * dx - s * dy, y + s * dx + c * dy))
    return np.array(pts)


def rectangles_overlap(a, b, margin):
    """Separating-axis test of two oriented rectangles (4, 2) grown by ``margin`` [m] each side
    of the gap: True if they are closer than ``margin`` along every axis."""
    for poly in (a, b):
        for i in range(4):
            edge = poly[(i + 1) % 4] - poly[i]
            axis = np.array([-edge[1], edge[0]]) / np.linalg.norm(edge)
            pa, pb = a @ axis, b @ axis
            if pa.max() + margin <= pb.min() or pb.max() + margin <= pa.min():
                return False
    return True


def to_frame(base, pose):
    """pose (x, y, yaw) in the frame of base (x, y, yaw)."""
    dx, dy = pose[0] - base[0], pose[1] - base[1]
    c, s = math.cos(base[2]), math.sin(base[2])
    dyaw = (pose[2] - base[2] + math.pi) % (2 * math.pi) - math.pi
    return (c * dx + s * dy, -s * dx + c * dy, dyaw)


def hip_ankle_distance(left, right, geom):
    """Largest horizontal hip-ankle distance [m] with the root midway between the ankles and
    its yaw the mean of the feet yaws (the model of item 4)."""
    def ankle(p):
        return np.array([p[0] - math.cos(p[2]) * geom.ankle_ahead,
                         p[1] - math.sin(p[2]) * geom.ankle_ahead])
    al, ar = ankle(left), ankle(right)
    root = (al + ar) / 2
    dyaw = (left[2] - right[2] + math.pi) % (2 * math.pi) - math.pi
    yaw = right[2] + dyaw / 2
    c, s = math.cos(yaw), math.sin(yaw)
    hl = root + np.array([c * geom.hip_x - s * geom.hip_y, s * geom.hip_x + c * geom.hip_y])
    hr = root + np.array([c * geom.hip_x + s * geom.hip_y, s * geom.hip_x - c * geom.hip_y])
    return max(np.linalg.norm(hl - al), np.linalg.norm(hr - ar))
