"""Vectorised forward kinematics of the whole H7 over many samples at once.

The kinematic tree, masses, centres of mass and inertias are read from the H7 URDF of
``h7_description`` (the same file Pinocchio and PyBullet load); tests check the result
against Pinocchio. Forward kinematics of N samples is a loop over the 37 bodies with numpy
operations on (N, 3) and (N, 3, 3) arrays, never a loop over samples.
"""

import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

import h7_description as h7


@dataclass(frozen=True)
class Body:
    """One rigid link: its joint, parent body and inertial parameters (link frame, SI)."""

    name: str
    parent: int          # index of the parent body, -1 for the root
    joint: str           # name of the joint moving it ('' for the root)
    joint_index: int     # column of the joint in h7_description.JOINT_NAMES, -1 for the root
    origin: np.ndarray   # (3,) joint origin in the parent link frame [m]
    axis: np.ndarray     # (3,) unit joint axis in the link frame
    mass: float          # [kg]
    com: np.ndarray      # (3,) centre of mass in the link frame [m]
    inertia: np.ndarray  # (3, 3) inertia about the COM, link axes [kg m^2]


@dataclass(frozen=True)
class RobotModel:
    """The H7 as a list of bodies in topological order plus frames fixed to them."""

    bodies: tuple
    frames: dict  # frame name -> (body index, (3,) offset in the body frame)

    @property
    def masses(self):
        return np.array([b.mass for b in self.bodies])

    @property
    def total_mass(self):
        return float(self.masses.sum())

    def body_index(self, name):
        for i, b in enumerate(self.bodies):
            if b.name == name:
                return i
        raise KeyError(name)


def _vec(text, default="0 0 0"):
    return np.array([float(v) for v in (text or default).split()])


@functools.lru_cache(maxsize=None)
def load_robot_model(urdf=None):
    """Parse the H7 URDF into a RobotModel (cached). Fixed links become frames."""
    root = ET.parse(urdf or h7.urdf_path()).getroot()
    links = {}
    for link in root.findall("link"):
        inertial = link.find("inertial")
        mass, com, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
        if inertial is not None:
            mass = float(inertial.find("mass").get("value"))
            o = inertial.find("origin")
            com = _vec(o.get("xyz") if o is not None else None)
            i = inertial.find("inertia")
            g = {k: float(i.get(k, 0.0)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            inertia = np.array([[g["ixx"], g["ixy"], g["ixz"]],
                                [g["ixy"], g["iyy"], g["iyz"]],
                                [g["ixz"], g["iyz"], g["izz"]]])
        links[link.get("name")] = (mass, com, inertia)
    children = {}
    for j in root.findall("joint"):
        children.setdefault(j.find("parent").get("link"), []).append(j)
    col = {n: i for i, n in enumerate(h7.JOINT_NAMES)}
    bodies, frames = [], {}
    mass, com, inertia = links[h7.BASE_LINK]
    bodies.append(Body(h7.BASE_LINK, -1, "", -1, np.zeros(3), np.zeros(3), mass, com, inertia))
    stack = [(h7.BASE_LINK, 0)]
    while stack:
        link, index = stack.pop(0)
        for j in children.get(link, []):
            child = j.find("child").get("link")
            o = j.find("origin")
            if o is not None and np.any(_vec(o.get("rpy")) != 0):
                raise ValueError(f"joint {j.get('name')}: rotated joint frames are not supported")
            xyz = _vec(o.get("xyz") if o is not None else None)
            if j.get("type") == "fixed":
                frames[child] = (index, xyz)
                continue
            axis = _vec(j.find("axis").get("xyz"))
            m, c, inertia = links[child]
            bodies.append(Body(child, index, j.get("name"), col[j.get("name")], xyz,
                               axis / np.linalg.norm(axis), m, c, inertia))
            stack.append((child, len(bodies) - 1))
    return RobotModel(tuple(bodies), frames)


def _rotate_columns(cols, axis, q):
    """Columns of rot @ R(axis, q): cols is a list of 3 (N, 3) arrays, axis (3,) unit, q (N,)."""
    k = int(np.argmax(np.abs(axis)))
    if abs(abs(axis[k]) - 1.0) < 1e-12:
        # Principal axis: two columns mix, far cheaper than a batched 3x3 matmul.
        s = (np.sin(q) * np.sign(axis[k]))[:, None]
        c = np.cos(q)[:, None]
        a, b = (k + 1) % 3, (k + 2) % 3
        out = [None, None, None]
        out[k] = cols[k]
        out[a] = c * cols[a] + s * cols[b]
        out[b] = c * cols[b] - s * cols[a]
        return out
    kx = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    s, c = np.sin(q)[:, None, None], np.cos(q)[:, None, None]
    r = np.eye(3) + s * kx + (1 - c) * (kx @ kx)
    rot = np.stack(cols, axis=2) @ r
    return [rot[:, :, 0], rot[:, :, 1], rot[:, :, 2]]


def forward_kinematics(model, root_pos, root_rot, q, bodies=None):
    """Poses of the bodies for N samples.

    root_pos: (N, 3) base_link position in odom [m]; root_rot: (N, 3, 3) its rotation;
    q: (N, 36) joint angles [rad] in h7_description.JOINT_NAMES order.
    ``bodies`` (optional): indices of the bodies wanted, in topological order, each one's
    parent either the root or earlier in the list; the root is always included first.
    Returns (pos (N, B, 3), rot (N, B, 3, 3)) in odom, B = all bodies or 1 + len(bodies).
    """
    sel = list(range(len(model.bodies))) if bodies is None else [0] + [b for b in bodies
                                                                       if b != 0]
    n = q.shape[0]
    slot = {b: i for i, b in enumerate(sel)}
    pos = np.empty((n, len(sel), 3))
    rot = np.empty((n, len(sel), 3, 3))
    cols = {0: [np.ascontiguousarray(root_rot[:, :, j]) for j in range(3)]}
    pos[:, 0] = root_pos
    rot[:, 0] = root_rot
    for i in sel[1:]:
        b = model.bodies[i]
        pc = cols[b.parent]
        o = b.origin
        pos[:, slot[i]] = pos[:, slot[b.parent]] + pc[0] * o[0] + pc[1] * o[1] + pc[2] * o[2]
        c = _rotate_columns(pc, b.axis, q[:, b.joint_index])
        cols[i] = c
        rot[:, slot[i]] = np.stack(c, axis=2)
    return pos, rot


def leg_bodies(model):
    """Indices of the bodies of both legs (hip yaw link to toe), topological order."""
    names = set(h7.LEG_LINKS["l"]) | set(h7.LEG_LINKS["r"])
    return [i for i, b in enumerate(model.bodies) if b.name in names]


def frame_positions(model, pos, rot, frame):
    """Position (N, 3) [m] of a fixed frame (e.g. 'l_sole') from forward_kinematics output."""
    body, offset = model.frames[frame]
    return pos[:, body] + rot[:, body] @ offset


def com_positions(model, pos, rot, bodies=None):
    """Centres of mass (N, B, 3) [m] in odom of every body (or of ``bodies``, matching a
    forward_kinematics(..., bodies) result)."""
    sel = range(len(model.bodies)) if bodies is None else [0] + [b for b in bodies if b != 0]
    coms = np.stack([model.bodies[i].com for i in sel])  # (B, 3)
    return pos + (rot * coms[None, :, None, :]).sum(-1)
