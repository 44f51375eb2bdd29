"""Leg odometry: where the two soles really are, from the robot's own sensors (ROS-free).

A walking plan is made in ``odom``; the robot's feet drift away from it (they slip, land a few
millimetres off, turn a little). ``LegOdometry`` estimates the soles' poses in ``odom`` from
what a real H7 measures, with no ground-truth pose in the loop:

- **joint encoders** (``/joint_states``): forward kinematics of the URDF gives each sole's pose
  in ``base_link``;
- **IMU attitude** (``/imu``, the IMU's own gravity-referenced roll/pitch filter; its yaw is
  used only with ``yaw_source = "imu"``): the base's orientation in ``odom``;
- **sole force sensors** (``/l_sole/wrench``, ``/r_sole/wrench``): which sole carries the
  robot.

The model: the **stance sole** (the loaded one) stays where it is on the flat ground
(``ground_height``) while it carries the robot; the base and the other sole follow from it
through the kinematics and the IMU's orientation: ``p_base = p_stance - R_wb p_bs``,
``p_other = p_base + R_wb p_bo`` (``p_bs``, ``p_bo``: the soles in ``base_link``; ``R_wb``:
the base's orientation). When the other sole takes over (its normal force exceeds the
stance's by ``switch_margin`` and ``contact_force``: hysteresis, so the impact's flicker does
not toggle it), its estimated pose at that instant is chained as the new stance, put flat on
the ground. That is all the filtering there is: the IMU's attitude is already filtered; the
encoders are used as measured.

The base's yaw (``yaw_source``):

- ``"kinematics"``: the stance sole keeps its yaw, so the base's yaw is that of the
  stance sole seen through the legs; a stance sole that turns on the floor is not seen;
- ``"imu"`` (default): the IMU's yaw, offset so that it agrees with the kinematics at the first
  sample; the stance sole's yaw then follows the IMU (a stance sole that turns is seen), and
  the IMU's yaw drift (a real gyro's, about 1e-4 rad/s) goes into the estimate. A turn the
  legs do not explain is taken about the centre of the soles' normal forces: the stance
  sole's origin in single support, between the feet in double support (where a robot turned
  on both feet turns).

What no proprioceptive estimate sees: a stance sole that **slides** (or a robot carried away
as a whole) keeps its estimated position. The estimate then drifts from the truth by that
slip; what it does follow is every landing's offset from the plan (the legs measure it).

Frames and units: ``odom`` (REP-103, z up); positions [m], angles [rad], quaternions
(x, y, z, w); forces [N] (the normal force along the sole frame's z). A planar sole pose is
``(x, y, yaw)``.
"""

import dataclasses
import math

import numpy as np

import h7_description as hd

from .errors import InvalidParameter, TrajectoryManagerError
from .kinematic_tree import KinematicTree

SIDES = ("l", "r")
#: Frames of the URDF the estimate uses (h7_description.SOLE_FRAMES, BASE_LINK, IMU_FRAME).
SOLE_FRAMES = {"l": "l_sole", "r": "r_sole"}
BASE_FRAME, IMU_FRAME = "base_link", "imu_link"
YAW_SOURCES = ("kinematics", "imu")


class InvalidMeasurement(TrajectoryManagerError):
    """A measurement the estimator cannot use (wrong shape, not finite)."""


@dataclasses.dataclass(frozen=True)
class OdometryParams:
    """Settings of the leg odometry (SI).

    - ``contact_force`` [N]: a sole carrying less never becomes the stance sole;
    - ``switch_margin`` [N]: the other sole becomes the stance when its normal force exceeds
      the stance's by this much (hysteresis);
    - ``yaw_source``: ``"kinematics"`` or ``"imu"`` (module docstring);
    - ``ground_height`` [m]: z of the flat floor in odom;
    - ``initial_x``, ``initial_y`` [m], ``initial_yaw`` [rad]: the base's pose in odom at the
      first sample (the generator's start pose: the origin, facing +x);
    - ``enabled``: the node runs the estimate and publishes /walking/measured_soles;
    - ``publish_period`` [s, sim time]: the node takes a /joint_states sample into the
      estimate and publishes /walking/measured_soles at most this often (a double support
      lasts 0.14 s or more: many samples to change stance in).
    """

    enabled: bool = True
    publish_period: float = 0.01
    contact_force: float = 50.0
    switch_margin: float = 20.0
    yaw_source: str = "imu"
    ground_height: float = 0.0
    initial_x: float = 0.0
    initial_y: float = 0.0
    initial_yaw: float = 0.0

    def validate(self):
        """Raise InvalidParameter for a value out of range."""
        if self.yaw_source not in YAW_SOURCES:
            raise InvalidParameter("odometry.yaw_source", self.yaw_source,
                                   f"one of {YAW_SOURCES}")
        if not (math.isfinite(self.publish_period) and self.publish_period > 0.0):
            raise InvalidParameter("odometry.publish_period", self.publish_period,
                                   "a finite number > 0")
        for name in ("contact_force", "switch_margin"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise InvalidParameter(f"odometry.{name}", v, "a finite number >= 0")
        for name in ("ground_height", "initial_x", "initial_y", "initial_yaw"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise InvalidParameter(f"odometry.{name}", v, "finite")
        return self


@dataclasses.dataclass(frozen=True)
class SoleEstimate:
    """One estimate, at ``time`` [s].

    - ``stance``: ``"l"`` or ``"r"``, the sole assumed fixed on the ground;
    - ``soles``: side -> (x, y, yaw) planar pose of that sole in odom [m, m, rad];
    - ``sole_positions`` (2, 3) [m] and ``sole_rotations`` (2, 3, 3): the full poses in odom,
      rows in ``SIDES`` order;
    - ``base_position`` (3,) [m], ``base_rotation`` (3, 3): base_link in odom;
    - ``landings``: how many times the stance changed so far.
    """

    time: float
    stance: str
    soles: dict
    sole_positions: np.ndarray
    sole_rotations: np.ndarray
    base_position: np.ndarray
    base_rotation: np.ndarray
    landings: int


def matrix_to_quat(rot):
    """Quaternion (x, y, z, w), w >= 0, of a rotation matrix (3, 3)."""
    m = np.asarray(rot, float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0.0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + m[i, i] - m[j, j] - m[k, k], 1e-300))
        q = [0.0, 0.0, 0.0, (m[k, j] - m[j, k]) / s]
        q[i] = s / 4
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
    q = np.array(q)
    return q if q[3] >= 0.0 else -q


def yaw_of(rot):
    """Yaw [rad] of a rotation matrix: the heading of its x axis in the xy plane."""
    return math.atan2(rot[1, 0], rot[0, 0])


def rot_z(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _tilt(rot):
    """The roll/pitch part of ``rot``: Rz(-yaw) rot (ZYX angles: yaw removed)."""
    return rot_z(-yaw_of(rot)) @ rot


class SoleKinematics:
    """Forward kinematics of the two soles and the IMU in ``base_link`` from joint positions.

    Args:
        urdf_text: the H7 URDF (``h7_description.urdf_path()``'s text).
        joint_names: the order of the joint arrays given to ``solve`` (default: the URDF's
            moving joints).
    """

    def __init__(self, urdf_text, joint_names=None):
        self.tree = KinematicTree(urdf_text)
        self.joint_names = tuple(joint_names or self.tree.moving_names)
        where = {n: k for k, n in enumerate(self.joint_names)}
        parent_of = {j.child: j for j in self.tree.joints}
        # Every joint between base_link and the three frames, each chain base -> frame as
        # (index into the joint list); per joint its origin (xyz, R) and, if it moves, the
        # column of q and the axis' cross-product matrices (Rodrigues: R(q) = I + sin q K
        # + (1 - cos q) K^2), so that one sample is a handful of batched numpy operations.
        joints, index, self._chains = [], {}, {}
        for frame in (*SOLE_FRAMES.values(), IMU_FRAME):
            chain, link = [], frame
            while link != BASE_FRAME:
                if link not in parent_of:
                    raise InvalidMeasurement(f"{frame} is not below {BASE_FRAME} in the URDF")
                j = parent_of[link]
                if j.name not in index:
                    index[j.name] = len(joints)
                    joints.append(j)
                chain.append(index[j.name])
                link = j.parent
            self._chains[frame] = chain[::-1]
        self._xyz = np.array([j.xyz for j in joints], float)
        self._rot = np.array([hd.quaternion_matrix(j.quat) for j in joints])
        moving = [k for k, j in enumerate(joints) if j.type in ("revolute", "continuous")]
        missing = [joints[k].name for k in moving if joints[k].name not in where]
        if missing or any(j.type == "prismatic" for j in joints):
            raise InvalidMeasurement(f"leg joints missing from joint_names: {missing}")
        self._moving = np.array(moving, int)
        self._columns = np.array([where[joints[k].name] for k in moving], int)
        axes = np.array([joints[k].axis for k in moving], float).reshape(-1, 3)
        kx = np.zeros((axes.shape[0], 3, 3))
        kx[:, 0, 1], kx[:, 0, 2], kx[:, 1, 2] = -axes[:, 2], axes[:, 1], -axes[:, 0]
        kx[:, 1, 0], kx[:, 2, 0], kx[:, 2, 1] = axes[:, 2], -axes[:, 1], axes[:, 0]
        self._k = kx
        self._k2 = kx @ kx
        # Homogeneous transforms of the joints' origins, plus one identity (padding) at the
        # end; the chains padded to one length, so that composing them is L batched products.
        n = len(joints)
        self._origin = np.tile(np.eye(4), (n + 1, 1, 1))
        self._origin[:n, :3, :3] = self._rot
        self._origin[:n, :3, 3] = self._xyz
        self._frames = tuple(self._chains)
        length = max(len(c) for c in self._chains.values())
        self._padded = np.full((len(self._frames), length), n, int)
        for i, frame in enumerate(self._frames):
            self._padded[i, :len(self._chains[frame])] = self._chains[frame]

    def solve(self, q):
        """{frame: (position (3,), rotation (3, 3))} of l_sole, r_sole, imu_link in base_link
        for joint positions ``q`` [rad] (in ``joint_names`` order)."""
        angle = np.asarray(q, float)[self._columns]
        m = self._origin.copy()
        m[self._moving, :3, :3] = self._rot[self._moving] @ (
            np.eye(3) + np.sin(angle)[:, None, None] * self._k
            + (1.0 - np.cos(angle))[:, None, None] * self._k2)
        t = m[self._padded[:, 0]]
        for step in range(1, self._padded.shape[1]):
            t = t @ m[self._padded[:, step]]
        return {frame: (t[i, :3, 3].copy(), t[i, :3, :3].copy())
                for i, frame in enumerate(self._frames)}


class LegOdometry:
    """The sole estimate, updated sample by sample (module docstring).

    Args:
        kinematics: SoleKinematics of the robot.
        params: OdometryParams (validated here; raises InvalidParameter).
    """

    def __init__(self, kinematics, params=None):
        self.kin = kinematics
        self.params = (params or OdometryParams()).validate()
        self._stance = None           # side
        self._stance_pos = None       # (3,) [m] in odom
        self._stance_yaw = None       # [rad]
        self._imu_yaw_offset = 0.0    # odom yaw - IMU yaw [rad]
        self.landings = 0
        self.last = None

    def reset(self):
        """Forget the estimate: the next sample starts again from the initial pose."""
        self._stance = None
        self.landings = 0
        self.last = None

    def update(self, time, q, imu_orientation, normal_forces):
        """Take one sample and return the SoleEstimate.

        Args:
            time: sample time [s].
            q: joint positions [rad] in the kinematics' ``joint_names`` order.
            imu_orientation: (4,) xyzw of ``imu_link`` in the IMU's world frame (its roll and
                pitch gravity-referenced; its yaw used only with ``yaw_source = "imu"``).
            normal_forces: (2,) [N] the normal force on the left and right sole.
        Raises:
            InvalidMeasurement: a value that is not finite, or a zero quaternion.
        """
        q = np.asarray(q, float)
        quat = np.asarray(imu_orientation, float).reshape(-1)
        forces = np.asarray(normal_forces, float).reshape(-1)
        if (q.shape != (len(self.kin.joint_names),) or quat.shape != (4,)
                or forces.shape != (2,)):
            raise InvalidMeasurement(f"shapes q {q.shape}, imu {quat.shape}, forces "
                                     f"{forces.shape}: expected ({len(self.kin.joint_names)},),"
                                     " (4,), (2,)")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(quat))
                and np.all(np.isfinite(forces)) and np.linalg.norm(quat) > 1e-6):
            raise InvalidMeasurement("a joint position, the IMU orientation or a sole force is "
                                     "not finite (or the quaternion is zero)")
        p = self.params
        fk = self.kin.solve(q)
        p_imu_b, r_imu_b = fk[IMU_FRAME]
        r_world_imu = hd.quaternion_matrix(quat)
        r_wb_imu = r_world_imu @ r_imu_b.T            # base orientation as the IMU sees it
        sole_b = {s: fk[SOLE_FRAMES[s]] for s in SIDES}
        if self._stance is None:
            self._start(fk, r_wb_imu, forces)
        else:
            self._maybe_switch(r_wb_imu, sole_b, forces)
        r_wb = self._base_rotation(r_wb_imu, sole_b[self._stance][1])
        p_bs, r_bs = sole_b[self._stance]
        if p.yaw_source == "imu" and self.last is not None:
            self._pivot(yaw_of(r_wb @ r_bs), forces)
        base = self._stance_pos - r_wb @ p_bs
        pos = np.array([base + r_wb @ sole_b[s][0] for s in SIDES])
        rot = np.array([r_wb @ sole_b[s][1] for s in SIDES])
        pos[SIDES.index(self._stance)] = self._stance_pos
        if p.yaw_source == "imu":
            self._stance_yaw = yaw_of(r_wb @ r_bs)
        soles = {s: (float(pos[i, 0]), float(pos[i, 1]), yaw_of(rot[i]))
                 for i, s in enumerate(SIDES)}
        soles[self._stance] = (float(self._stance_pos[0]), float(self._stance_pos[1]),
                               float(self._stance_yaw))
        self.last = SoleEstimate(float(time), self._stance, soles, pos, rot, base, r_wb,
                                 self.landings)
        return self.last

    # -- the model --------------------------------------------------------------------------
    def _base_rotation(self, r_wb_imu, r_bs):
        """Base orientation in odom: the IMU's roll/pitch; the yaw from the IMU (offset) or
        the one that gives the stance sole its kept yaw."""
        tilt = _tilt(r_wb_imu)
        if self.params.yaw_source == "imu":
            return rot_z(yaw_of(r_wb_imu) + self._imu_yaw_offset) @ tilt
        # yaw such that yaw_of(Rz(y) tilt r_bs) == stance yaw
        return rot_z(self._stance_yaw - yaw_of(tilt @ r_bs)) @ tilt

    def _pivot(self, stance_yaw, forces):
        """A turn of the feet on the floor that the legs do not explain (the IMU's yaw moved the
        stance sole's by ``d``): with both soles loaded the robot turns about the centre of
        their normal forces, not about the stance sole's origin, so the stance sole is turned
        about that point by ``d`` (with one sole loaded the point is that sole: no change)."""
        d = math.remainder(stance_yaw - self._stance_yaw, 2.0 * math.pi)
        k = SIDES.index(self._stance)
        f = np.clip(np.asarray(forces, float), 0.0, None)
        if d == 0.0 or f[1 - k] < self.params.contact_force or f.sum() <= 0.0:
            return
        other = self.last.sole_positions[1 - k]
        pivot = (f[k] * self._stance_pos + f[1 - k] * other) / f.sum()
        rel = rot_z(d) @ (self._stance_pos - pivot)
        self._stance_pos = np.array([pivot[0] + rel[0], pivot[1] + rel[1],
                                     self.params.ground_height])

    def _start(self, fk, r_wb_imu, forces):
        p = self.params
        tilt = _tilt(r_wb_imu)
        r_wb = rot_z(p.initial_yaw) @ tilt
        self._imu_yaw_offset = p.initial_yaw - yaw_of(r_wb_imu)
        self._stance = SIDES[int(np.argmax(forces))]
        p_bs, r_bs = fk[SOLE_FRAMES[self._stance]]
        sole = np.array([p.initial_x, p.initial_y, 0.0]) + r_wb @ p_bs
        self._stance_pos = np.array([sole[0], sole[1], p.ground_height])
        self._stance_yaw = yaw_of(r_wb @ r_bs)

    def _maybe_switch(self, r_wb_imu, sole_b, forces):
        p = self.params
        k = SIDES.index(self._stance)
        other = SIDES[1 - k]
        if not (forces[1 - k] > p.contact_force
                and forces[1 - k] > forces[k] + p.switch_margin):
            return
        r_wb = self._base_rotation(r_wb_imu, sole_b[self._stance][1])
        base = self._stance_pos - r_wb @ sole_b[self._stance][0]
        new = base + r_wb @ sole_b[other][0]
        self._stance = other
        self._stance_pos = np.array([new[0], new[1], p.ground_height])
        self._stance_yaw = yaw_of(r_wb @ sole_b[other][1])
        self.landings += 1
