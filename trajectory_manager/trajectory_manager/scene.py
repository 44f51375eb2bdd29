"""What a 3D view needs, derived from the walking topics (ROS-free): tf, the URDF and markers.

A bag or a live stream of the project's topics holds joint angles and the root pose, not
transforms. ``Scene`` turns them into what rviz and Foxglove draw, as message dicts for the
mcap ``ros2`` dynamic encoder (``recorder.encoder_for``):

- ``/tf`` (tf2_msgs/msg/TFMessage): ``odom -> base_link`` from ``/odom`` and every moving joint
  of the URDF from ``/joint_states``, for each sample where both carry the same stamp (the sim
  bridge publishes them on the same tick), at most every ``tf_period``;
- ``/tf_static`` (TFMessage): the URDF's fixed joints (sole, IMU, hand, F/T frames), once;
- ``/robot_description`` (std_msgs/msg/String): the URDF text, once (latched);
- ``/walking/markers`` (visualization_msgs/msg/MarkerArray, frame ``odom``): the latest
  footprint plan drawn as soles coloured per foot, the desired and the measured ZMP, and the
  support polygon (hull of the soles loaded above ``contact_force``), at most every
  ``marker_period``.

The message times are simulated time [ns]; every derived message is stamped with the sample
it comes from. Inputs are duck-typed message objects (rclpy's or a bag reader's): see ``feed``.
"""

import collections
import dataclasses
import struct

import numpy as np

from .kinematic_tree import KinematicTree, quat_multiply
from .recorder_errors import RecorderError

WORLD_FRAME = "odom"
TF_TOPIC, TF_STATIC_TOPIC = "/tf", "/tf_static"
DESCRIPTION_TOPIC = "/robot_description"
MARKERS_TOPIC = "/walking/markers"
TF_TYPE = "tf2_msgs/msg/TFMessage"
STRING_TYPE = "std_msgs/msg/String"
MARKERS_TYPE = "visualization_msgs/msg/MarkerArray"
#: Derived topic -> type, and the ones a late subscriber must still get (latched).
DERIVED_TOPICS = {TF_TOPIC: TF_TYPE, TF_STATIC_TOPIC: TF_TYPE, DESCRIPTION_TOPIC: STRING_TYPE,
                  MARKERS_TOPIC: MARKERS_TYPE}
LATCHED_TOPICS = (TF_STATIC_TOPIC, DESCRIPTION_TOPIC)
#: Topics the scene reads.
INPUT_TOPICS = ("/joint_states", "/odom", "/walking/footprints", "/zmp/desired",
                "/zmp/measured", "/l_sole/wrench", "/r_sole/wrench")

#: The markers show the ZMPs and sole forces of the last this long before they are due [s]:
#: the 100 Hz desired ZMP's period plus a 200 Hz sample.
MARKER_INPUT_LEAD = 0.015

# visualization_msgs/Marker constants.
CUBE, SPHERE, LINE_STRIP = 1, 2, 4
ADD, DELETEALL = 0, 3
#: RGBA colours: left sole blue, right sole red (rviz's habit for left/right), desired ZMP
#: green, measured ZMP orange, support polygon white.
COLOURS = {"l": (0.2, 0.45, 1.0, 0.7), "r": (1.0, 0.3, 0.25, 0.7),
           "zmp_desired": (0.1, 0.9, 0.2, 1.0), "zmp_measured": (1.0, 0.6, 0.0, 1.0),
           "support_polygon": (1.0, 1.0, 1.0, 1.0)}


#: Field metadata of a setting that is not a node parameter (walking_common.parameters).
CODE_ONLY = {"parameter": False}


@dataclasses.dataclass(frozen=True)
class SceneParams:
    """How often and how the scene is drawn.

    tf_period: /tf at most this often [s, sim time] (0: every paired sample).
    marker_period: /walking/markers at most this often [s, sim time].
    pair_tolerance: /joint_states and /odom stamps this close make one sample [s].
    pair_window: samples of each kept while waiting for the other's (a loaded machine may
        deliver several /joint_states before the /odom of the first) [messages].
    contact_force: a sole with more vertical force is in the support polygon [N].
    sole_thickness: drawn thickness of a footprint [m].
    zmp_diameter: drawn diameter of a ZMP point [m].
    line_width: width of the support polygon's line [m].

    The nodes that draw the scene take ``tf_period``, ``marker_period`` and
    ``contact_force`` as parameters; the rest are fixed in code (``CODE_ONLY``).
    """

    tf_period: float = 0.02
    marker_period: float = 0.04
    pair_tolerance: float = dataclasses.field(default=5e-4, metadata=CODE_ONLY)
    pair_window: int = dataclasses.field(default=64, metadata=CODE_ONLY)
    contact_force: float = 50.0
    sole_thickness: float = dataclasses.field(default=0.005, metadata=CODE_ONLY)
    zmp_diameter: float = dataclasses.field(default=0.03, metadata=CODE_ONLY)
    line_width: float = dataclasses.field(default=0.005, metadata=CODE_ONLY)

    def __post_init__(self):
        for name in ("tf_period", "pair_tolerance"):
            if not getattr(self, name) >= 0:
                raise RecorderError(f"{name} {getattr(self, name)!r} must be >= 0 s")
        for name in ("marker_period", "sole_thickness", "zmp_diameter", "line_width"):
            if not getattr(self, name) > 0:
                raise RecorderError(f"{name} {getattr(self, name)!r} must be > 0")
        if int(self.pair_window) < 1:
            raise RecorderError(f"pair_window {self.pair_window!r} must be >= 1")
        if not self.contact_force > 0:
            raise RecorderError(f"contact_force {self.contact_force!r} must be > 0 N")


@dataclasses.dataclass(frozen=True)
class Derived:
    """One derived message: ``message`` is a dict for the ros2 dynamic encoder."""

    topic: str
    type_name: str
    message: dict
    time_ns: int


def time_msg(ns):
    ns = max(int(ns), 0)
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def stamp_ns(header):
    """``header.stamp`` of a message object [ns]."""
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _transform(parent, child, xyz, quat, ns):
    return {"header": {"stamp": time_msg(ns), "frame_id": parent}, "child_frame_id": child,
            "transform": {"translation": {"x": float(xyz[0]), "y": float(xyz[1]),
                                          "z": float(xyz[2])},
                          "rotation": {"x": float(quat[0]), "y": float(quat[1]),
                                       "z": float(quat[2]), "w": float(quat[3])}}}


def _rotate(quat, v):
    u = np.asarray(quat[:3], float)
    return np.asarray(v, float) + 2.0 * np.cross(u, np.cross(u, v) + quat[3] * np.asarray(v))


def _cdr_string(buf, text):
    data = text.encode("utf-8") + b"\0"
    buf += b"\0" * (-len(buf) % 4)
    buf += struct.pack("<I", len(data)) + data


def encode_tf(message):
    """CDR (little-endian) bytes of a TFMessage dict as ``_transform`` builds them.

    The same bytes as mcap_ros2's dynamic serializer makes from the ros2msg definition
    (test_scene checks it), about 50 times faster: /tf is the largest message a live view
    encodes, 50 times a second. Alignment is relative to the data after the 4-byte
    encapsulation header, as CDR wants.
    """
    body = bytearray(struct.pack("<I", len(message["transforms"])))
    for t in message["transforms"]:
        h = t["header"]
        body += b"\0" * (-len(body) % 4)
        body += struct.pack("<iI", h["stamp"]["sec"], h["stamp"]["nanosec"])
        _cdr_string(body, h["frame_id"])
        _cdr_string(body, t["child_frame_id"])
        body += b"\0" * (-len(body) % 8)
        tr, r = t["transform"]["translation"], t["transform"]["rotation"]
        body += struct.pack("<7d", tr["x"], tr["y"], tr["z"], r["x"], r["y"], r["z"], r["w"])
    return b"\x00\x01\x00\x00" + bytes(body)


def convex_hull(points):
    """Counter-clockwise hull of (N, 2) points (Andrew's monotone chain); (M, 2)."""
    pts = sorted(set(map(tuple, np.asarray(points, float).reshape(-1, 2))))
    if len(pts) <= 2:
        return np.array(pts).reshape(-1, 2)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


class Scene:
    """Derived view topics from the walking topics; see the module docstring.

    Args:
        urdf_text: the robot's URDF (h7_description's for the H7).
        sole_frames: {'l': frame, 'r': frame} of the sole centres (URDF links).
        sole_size: (length, width) of a sole [m].
        params: SceneParams.
    """

    def __init__(self, urdf_text, sole_frames, sole_size, params=SceneParams()):
        self.urdf_text = urdf_text
        self.tree = KinematicTree(urdf_text)
        self.sole_frames = dict(sole_frames)
        for frame in self.sole_frames.values():
            if frame not in self.tree.links:
                raise RecorderError(f"sole frame {frame!r} is not a link of the URDF")
        self.sole_length, self.sole_width = float(sole_size[0]), float(sole_size[1])
        self.params = params
        self._static = {link: (j.parent, np.array(j.xyz), np.array(j.quat))
                        for j in self.tree.fixed for link in (j.child,)}
        self._started = False
        self._js_wait = collections.OrderedDict()    # ns -> (n_moving,) q, unpaired
        self._odom_wait = collections.OrderedDict()  # ns -> (xyz, quat), unpaired
        self._index = None       # joint name order -> tree order
        self._names = None
        self._last_tf = None
        self._last_markers = None
        self._moving = None      # last moving transforms {child: (parent, xyz, quat)}
        self._root = None        # (xyz, quat) of the root in odom at the last tf
        self._footprints = []    # [(side, xyz, quat)]
        self._zmp = {}           # 'zmp_desired'/'zmp_measured' -> (x, y)
        self._fz = {}            # side -> vertical force [N]
        self.skipped_joint_states = 0

    # -- inputs -------------------------------------------------------------------------------

    def wants(self, topic, ns):
        """False if a message of ``topic`` stamped ``ns`` cannot change any output, so that a
        node need not deserialize it: joint states and root poses between two /tf samples,
        ZMPs and wrenches long before the next markers. ``ns`` None: True."""
        if ns is None or self._last_tf is None:
            return True
        p = self.params
        if topic in ("/joint_states", "/odom"):
            return ns >= self._last_tf + (p.tf_period - p.pair_tolerance) * 1e9
        if topic in ("/zmp/desired", "/zmp/measured", "/l_sole/wrench", "/r_sole/wrench"):
            return ns >= self._last_markers + (p.marker_period - MARKER_INPUT_LEAD) * 1e9
        return True

    def feed(self, topic, msg):
        """Take one message of INPUT_TOPICS (others are ignored); returns [Derived]."""
        if topic == "/joint_states":
            return self.on_joint_states(stamp_ns(msg.header), list(msg.name), msg.position)
        if topic == "/odom":
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            return self.on_odom(stamp_ns(msg.header), (p.x, p.y, p.z), (q.x, q.y, q.z, q.w))
        if topic == "/walking/footprints":
            poses = []
            for ps in msg.poses:
                side = ps.header.frame_id[:1].lower()
                if side in ("l", "r"):
                    p, q = ps.pose.position, ps.pose.orientation
                    poses.append((side, (p.x, p.y, p.z), (q.x, q.y, q.z, q.w)))
            self._footprints = poses
            return []
        if topic in ("/zmp/desired", "/zmp/measured"):
            key = "zmp_desired" if topic.endswith("desired") else "zmp_measured"
            self._zmp[key] = (float(msg.point.x), float(msg.point.y))
            return []
        if topic in ("/l_sole/wrench", "/r_sole/wrench"):
            self._fz[topic[1]] = float(msg.wrench.force.z)
            return []
        return []

    def on_joint_states(self, ns, names, positions):
        """Measured joint positions [rad] by name at sim time ``ns``; returns [Derived]."""
        if names != self._names:
            try:
                self._index = self.tree.index_of(names)
            except KeyError:
                self.skipped_joint_states += 1
                return []
            self._names = list(names)
        q = np.asarray(positions, float)
        if q.shape[0] != len(names) or not np.all(np.isfinite(q)):
            self.skipped_joint_states += 1
            return []
        return self._pair(int(ns), self._js_wait, self._odom_wait, q[self._index], True)

    def on_odom(self, ns, xyz, quat):
        """Root (``base_link``) pose in ``odom`` [m], quaternion (x, y, z, w); [Derived]."""
        q = np.asarray(quat, float)
        n = np.linalg.norm(q)
        if not (np.all(np.isfinite(xyz)) and np.isfinite(n) and n > 0):
            return []
        return self._pair(int(ns), self._odom_wait, self._js_wait,
                          (np.asarray(xyz, float), q / n), False)

    # -- outputs ------------------------------------------------------------------------------

    def static_messages(self, ns):
        """``/robot_description`` and ``/tf_static`` stamped ``ns``."""
        tf = [_transform(p, c, xyz, quat, ns) for p, c, xyz, quat in
              self.tree.static_transforms()]
        return [Derived(DESCRIPTION_TOPIC, STRING_TYPE, {"data": self.urdf_text}, int(ns)),
                Derived(TF_STATIC_TOPIC, TF_TYPE, {"transforms": tf}, int(ns))]

    def _pair(self, ns, mine, other, value, is_joints):
        """Match a sample with the other topic's of the same stamp (either may come first)."""
        tol = self.params.pair_tolerance * 1e9
        match = next((k for k in reversed(other) if abs(k - ns) <= tol), None)
        if match is None:
            mine[ns] = value
            while len(mine) > self.params.pair_window:
                mine.popitem(last=False)
            return []
        partner = other.pop(match)
        # older unpaired samples of the other topic will not be matched any more
        for k in [k for k in other if k < match]:
            del other[k]
        q, (xyz, quat) = (value, partner) if is_joints else (partner, value)
        return self._emit(max(ns, match), q, xyz, quat)

    def _emit(self, ns, q, root_xyz, root_quat):
        out = []
        if not self._started:
            self._started = True
            out += self.static_messages(ns)
        if self._last_tf is not None and ns <= self._last_tf:
            return out
        if self._last_tf is not None and ns - self._last_tf < self.params.tf_period * 1e9 - 1:
            return out
        self._last_tf = ns
        transforms = self.tree.moving_transforms(q)
        self._moving = {c: (p, xyz, quat) for p, c, xyz, quat in transforms}
        self._root = (root_xyz, root_quat)
        tf = [_transform(WORLD_FRAME, self.tree.root, root_xyz, root_quat, ns)]
        tf += [_transform(p, c, xyz, quat, ns) for p, c, xyz, quat in transforms]
        out.append(Derived(TF_TOPIC, TF_TYPE, {"transforms": tf}, ns))
        if self._last_markers is None or (
                ns - self._last_markers >= self.params.marker_period * 1e9 - 1):
            self._last_markers = ns
            out.append(Derived(MARKERS_TOPIC, MARKERS_TYPE, self.markers(ns), ns))
        return out

    def link_pose(self, link):
        """(xyz, quat) of ``link`` in ``odom`` at the last /tf sample (None before one)."""
        if self._root is None:
            return None
        chain = []
        while link != self.tree.root:
            edge = self._moving.get(link) or self._static.get(link)
            if edge is None:
                return None
            chain.append(edge)
            link = edge[0]
        xyz, quat = self._root
        for _, e_xyz, e_quat in reversed(chain):
            xyz = xyz + _rotate(quat, e_xyz)
            quat = quat_multiply(quat, e_quat)
        return xyz, quat

    def link_poses(self):
        """{link: (xyz (3,), quat (4,))} of every link in ``odom`` at the last /tf sample
        ({} before one)."""
        if self._root is None:
            return {}
        poses = {self.tree.root: self._root}
        for j in self.tree.joints:  # URDF order; fall back to chains for out-of-order trees
            edge = self._moving.get(j.child) or self._static.get(j.child)
            parent = poses.get(edge[0])
            if parent is None:
                pose = self.link_pose(j.child)
            else:
                pose = (parent[0] + _rotate(parent[1], edge[1]),
                        quat_multiply(parent[1], edge[2]))
            if pose is not None:
                poses[j.child] = pose
        return poses

    def support_polygon(self):
        """(M, 2) hull of the loaded soles' corners in ``odom`` [m] (empty: none loaded)."""
        corners = []
        hl, hw = self.sole_length / 2, self.sole_width / 2
        for side, frame in self.sole_frames.items():
            if self._fz.get(side, 0.0) <= self.params.contact_force:
                continue
            pose = self.link_pose(frame)
            if pose is None:
                continue
            for cx, cy in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)):
                corners.append((pose[0] + _rotate(pose[1], (cx, cy, 0.0)))[:2])
        return convex_hull(corners) if corners else np.zeros((0, 2))

    def markers(self, ns):
        """The MarkerArray dict at sim time ``ns`` (everything redrawn: DELETEALL first)."""
        header = {"stamp": time_msg(ns), "frame_id": WORLD_FRAME}
        p = self.params
        out = [{"header": header, "ns": "", "id": 0, "action": DELETEALL}]

        def marker(ns_name, mid, mtype, xyz, quat, scale, colour, points=()):
            return {"header": header, "ns": ns_name, "id": mid, "type": mtype, "action": ADD,
                    "pose": {"position": {"x": float(xyz[0]), "y": float(xyz[1]),
                                          "z": float(xyz[2])},
                             "orientation": {"x": float(quat[0]), "y": float(quat[1]),
                                             "z": float(quat[2]), "w": float(quat[3])}},
                    "scale": {"x": float(scale[0]), "y": float(scale[1]),
                              "z": float(scale[2])},
                    "color": dict(zip("rgba", map(float, colour))),
                    "points": [{"x": float(a), "y": float(b), "z": 0.001} for a, b in points]}

        for k, (side, xyz, quat) in enumerate(self._footprints):
            centre = (xyz[0], xyz[1], xyz[2] + p.sole_thickness / 2)
            out.append(marker("footprints", k, CUBE, centre, quat,
                              (self.sole_length, self.sole_width, p.sole_thickness),
                              COLOURS[side]))
        for k, key in enumerate(("zmp_desired", "zmp_measured")):
            if key in self._zmp:
                x, y = self._zmp[key]
                out.append(marker(key, 0, SPHERE, (x, y, p.zmp_diameter / 2), (0, 0, 0, 1),
                                  (p.zmp_diameter,) * 3, COLOURS[key]))
        hull = self.support_polygon()
        if hull.shape[0] >= 2:
            loop = np.vstack([hull, hull[:1]])
            out.append(marker("support_polygon", 0, LINE_STRIP, (0, 0, 0), (0, 0, 0, 1),
                              (p.line_width, 0, 0), COLOURS["support_polygon"], loop))
        return {"markers": out}


def h7_scene(params=SceneParams()):
    """The Scene of the H7 (URDF, sole frames and size from h7_description)."""
    import h7_description as hd

    with open(hd.urdf_path(), encoding="utf-8") as f:
        urdf = f.read()
    g = hd.leg_geometry()
    return Scene(urdf, hd.SOLE_FRAMES, (g.sole_length, g.sole_width), params)
