"""The URDF's kinematic tree as parent -> child transforms (ROS-free, numpy only).

What ``robot_state_publisher`` does for a ROS system, for the bag and the live views: from a
URDF and joint positions, the transform of every joint's child link in its parent link's frame
(``T = T_origin * motion(q)``), ready for ``tf2_msgs/TFMessage``. Fixed joints go to
``/tf_static`` once; moving joints to ``/tf`` every sample; the root's pose in ``odom`` comes
from odometry.

Quaternions are ``(x, y, z, w)`` (ROS order), translations [m], angles [rad].
"""

import dataclasses
import math
import xml.etree.ElementTree as ET

import numpy as np

from .recorder_errors import InvalidUrdf

MOVING_TYPES = ("revolute", "continuous", "prismatic")


def quat_from_rpy(roll, pitch, yaw):
    """URDF ``rpy`` (fixed axes X, then Y, then Z) -> quaternion (x, y, z, w)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return np.array([
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ])


def quat_multiply(a, b):
    """Hamilton product ``a * b`` of (..., 4) quaternions (x, y, z, w)."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, float), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, float), -1, 0)
    return np.stack([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ], axis=-1)


@dataclasses.dataclass(frozen=True)
class UrdfJoint:
    """One URDF joint: ``xyz`` [m] and ``quat`` (x, y, z, w) of its origin in the parent link,
    unit ``axis`` in the joint frame."""

    name: str
    type: str
    parent: str
    child: str
    xyz: tuple
    quat: tuple
    axis: tuple = (1.0, 0.0, 0.0)


def _floats(text, n, what):
    try:
        values = tuple(float(v) for v in (text or "").split())
    except ValueError:
        values = ()
    if len(values) != n:
        raise InvalidUrdf(f"{what}: expected {n} numbers, got {text!r}")
    return values


class KinematicTree:
    """The joints of a URDF, split into fixed and moving ones.

    Args:
        urdf_text: the URDF (XML text).
    Raises:
        InvalidUrdf: not XML, no robot, a joint without parent/child, bad numbers, no single root.
    """

    def __init__(self, urdf_text):
        try:
            root = ET.fromstring(urdf_text)
        except ET.ParseError as e:
            raise InvalidUrdf(f"not XML: {e}") from e
        if root.tag != "robot":
            raise InvalidUrdf(f"root element is <{root.tag}>, not <robot>")
        self.links = tuple(link.get("name") for link in root.findall("link"))
        joints = []
        for j in root.findall("joint"):
            name, jtype = j.get("name"), j.get("type")
            parent, child = j.find("parent"), j.find("child")
            if parent is None or child is None:
                raise InvalidUrdf(f"joint {name!r} lacks <parent> or <child>")
            origin = j.find("origin")
            xyz = _floats(origin.get("xyz", "0 0 0") if origin is not None else "0 0 0", 3,
                          f"joint {name!r} origin xyz")
            rpy = _floats(origin.get("rpy", "0 0 0") if origin is not None else "0 0 0", 3,
                          f"joint {name!r} origin rpy")
            axis_el = j.find("axis")
            axis = _floats(axis_el.get("xyz") if axis_el is not None else "1 0 0", 3,
                           f"joint {name!r} axis")
            norm = math.sqrt(sum(a * a for a in axis))
            if jtype in MOVING_TYPES and norm <= 0.0:
                raise InvalidUrdf(f"joint {name!r} has a zero axis")
            joints.append(UrdfJoint(name, jtype, parent.get("link"), child.get("link"), xyz,
                                    tuple(quat_from_rpy(*rpy)),
                                    tuple(a / norm for a in axis) if norm > 0 else axis))
        children = {j.child for j in joints}
        roots = [link for link in self.links if link not in children]
        if len(roots) != 1:
            raise InvalidUrdf(f"expected one root link, found {roots}")
        self.root = roots[0]
        self.joints = tuple(joints)
        self.fixed = tuple(j for j in joints if j.type not in MOVING_TYPES)
        self.moving = tuple(j for j in joints if j.type in MOVING_TYPES)
        self._xyz = np.array([j.xyz for j in self.moving]).reshape(-1, 3)
        self._quat = np.array([j.quat for j in self.moving]).reshape(-1, 4)
        self._axis = np.array([j.axis for j in self.moving]).reshape(-1, 3)
        self._prismatic = np.array([j.type == "prismatic" for j in self.moving], bool)

    @property
    def moving_names(self):
        return tuple(j.name for j in self.moving)

    def index_of(self, joint_names):
        """For each moving joint, its index in ``joint_names`` (KeyError names the missing)."""
        where = {n: k for k, n in enumerate(joint_names)}
        missing = [n for n in self.moving_names if n not in where]
        if missing:
            raise KeyError(f"joint positions missing for {missing}")
        return np.array([where[n] for n in self.moving_names], int)

    def static_transforms(self):
        """[(parent, child, xyz (3,), quat (4,))] of the fixed joints."""
        return [(j.parent, j.child, np.array(j.xyz), np.array(j.quat)) for j in self.fixed]

    def moving_transforms(self, q):
        """[(parent, child, xyz (3,), quat (4,))] of the moving joints at positions ``q``
        ((n_moving,) [rad or m], in ``moving_names`` order)."""
        q = np.asarray(q, float).reshape(-1)
        if q.shape[0] != len(self.moving):
            raise ValueError(f"q has {q.shape[0]} values, the tree {len(self.moving)} joints")
        half = np.where(self._prismatic, 0.0, q) / 2
        motion = np.concatenate([self._axis * np.sin(half)[:, None],
                                 np.cos(half)[:, None]], axis=1)
        quat = quat_multiply(self._quat, motion)
        # A prismatic joint moves its child along the axis rotated into the parent frame.
        xyz = self._xyz.copy()
        if self._prismatic.any():
            for k in np.flatnonzero(self._prismatic):
                xyz[k] += _rotate(self._quat[k], self._axis[k] * q[k])
        return [(j.parent, j.child, xyz[k], quat[k]) for k, j in enumerate(self.moving)]


def _rotate(quat, v):
    x, y, z, w = quat
    u = np.array([x, y, z])
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)
