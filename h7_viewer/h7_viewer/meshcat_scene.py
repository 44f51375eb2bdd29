"""The browser view's drawing: the H7's URDF shapes, its footprints and ZMPs in meshcat.

ROS-free: ``MeshcatScene`` takes a ``meshcat.Visualizer`` and a ``trajectory_manager.scene``
``Scene``, builds the robot from the URDF's visual boxes, cylinders and spheres (with their
materials' colours) once, and ``draw()`` puts every link at its pose in ``odom`` from the
scene's last sample, the footprints of the latest plan (left blue, right red) and the desired
(green) and measured (orange) ZMP on the floor. Meshcat's frame is ``odom`` (z up, as REP-103).
"""

import dataclasses
import xml.etree.ElementTree as ET

import numpy as np

import h7_description as hd
from trajectory_manager.scene import COLOURS

#: Meshcat paths.
ROBOT, FOOTPRINTS, ZMP = "h7", "footprints", "zmp"
#: Footprints drawn at most (a plan has three steps; spare ones are hidden).
MAX_FOOTPRINTS = 6
#: The camera looks at the robot from its front left, this far [m] and this high [m].
CAMERA_OFFSET = (2.0, 1.5, 0.5)


@dataclasses.dataclass(frozen=True)
class ViewSettings:
    """Parameters of the browser view node (config/meshcat_view.yaml).

    rate: redraws at most this often [Hz, wall].
    follow: the camera follows the robot.
    url_file: where the page's address is written ("" = nowhere).
    """

    rate: float = 30.0
    follow: bool = True
    url_file: str = ""

    def validate(self):
        if not self.rate > 0:
            raise ValueError(f"rate {self.rate!r} must be > 0 Hz")
        return self


@dataclasses.dataclass(frozen=True)
class Visual:
    """One URDF visual: ``kind`` box/cylinder/sphere, ``size`` [m] (box: x, y, z; cylinder:
    radius, length; sphere: radius), origin in its link, RGBA colour."""

    link: str
    kind: str
    size: tuple
    xyz: tuple
    rpy: tuple
    rgba: tuple


def urdf_visuals(urdf_text, default_rgba=(0.6, 0.6, 0.65, 1.0)):
    """[Visual] of a URDF's box, cylinder and sphere visuals (meshes are skipped)."""
    root = ET.fromstring(urdf_text)
    colours = {}
    for m in root.iter("material"):
        c = m.find("color")
        if m.get("name") and c is not None:
            colours[m.get("name")] = tuple(float(v) for v in c.get("rgba").split())
    out = []
    for link in root.findall("link"):
        for vis in link.findall("visual"):
            geom = vis.find("geometry")
            if geom is None:
                continue
            origin = vis.find("origin")
            xyz = tuple(float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None
                                           else "0 0 0").split())
            rpy = tuple(float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None
                                           else "0 0 0").split())
            mat = vis.find("material")
            rgba = default_rgba
            if mat is not None:
                c = mat.find("color")
                rgba = (tuple(float(v) for v in c.get("rgba").split()) if c is not None
                        else colours.get(mat.get("name"), default_rgba))
            for kind, keys in (("box", ("size",)), ("cylinder", ("radius", "length")),
                               ("sphere", ("radius",))):
                g = geom.find(kind)
                if g is not None:
                    size = tuple(float(v) for k in keys for v in g.get(k).split())
                    out.append(Visual(link.get("name"), kind, size, xyz, rpy, rgba))
    return out


def pose_matrix(xyz, quat):
    """4x4 homogeneous matrix from a position [m] and a quaternion (x, y, z, w)."""
    m = np.eye(4)
    m[:3, :3] = hd.quaternion_matrix(quat)
    m[:3, 3] = xyz
    return m


def _rgb_int(rgba):
    r, g, b = (int(round(255 * c)) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


class MeshcatScene:
    """Draws a Scene into a meshcat Visualizer; see the module docstring."""

    def __init__(self, vis, scene):
        import meshcat.geometry as g
        import meshcat.transformations as tf

        self.vis, self.scene = vis, scene
        self._g, self._tf = g, tf
        self.visuals = urdf_visuals(scene.urdf_text)
        self.frames_drawn = 0
        self._footprints_shown = None

    def build(self):
        """Create every object once (robot shapes, footprint slots, ZMP spheres)."""
        g, tf = self._g, self._tf
        for k, v in enumerate(self.visuals):
            if v.kind == "box":
                geom = g.Box(list(v.size))
                fix = np.eye(4)
            elif v.kind == "cylinder":
                geom = g.Cylinder(v.size[1], v.size[0])
                fix = tf.rotation_matrix(np.pi / 2, [1, 0, 0])  # meshcat's cylinders are y-up
            else:
                geom = g.Sphere(v.size[0])
                fix = np.eye(4)
            mat = g.MeshLambertMaterial(color=_rgb_int(v.rgba), opacity=v.rgba[3])
            node = self.vis[ROBOT][v.link][f"visual_{k}"]
            node.set_object(geom, mat)
            node.set_transform(tf.translation_matrix(v.xyz) @ tf.euler_matrix(
                *v.rpy, axes="sxyz") @ fix)
        s = self.scene
        for k in range(MAX_FOOTPRINTS):
            self.vis[FOOTPRINTS][str(k)].set_property("visible", False)
        for key in ("zmp_desired", "zmp_measured"):
            self.vis[ZMP][key].set_object(
                g.Sphere(s.params.zmp_diameter / 2),
                g.MeshLambertMaterial(color=_rgb_int(COLOURS[key])))
            self.vis[ZMP][key].set_property("visible", False)

    def draw(self):
        """Move everything to the scene's last sample; False if there is none yet."""
        poses = self.scene.link_poses()
        if not poses:
            return False
        for link, (xyz, quat) in poses.items():
            self.vis[ROBOT][link].set_transform(pose_matrix(xyz, quat))
        self._draw_footprints()
        s = self.scene
        for key in ("zmp_desired", "zmp_measured"):
            if key in s._zmp:
                x, y = s._zmp[key]
                self.vis[ZMP][key].set_transform(self._tf.translation_matrix(
                    (x, y, s.params.zmp_diameter / 2)))
                self.vis[ZMP][key].set_property("visible", True)
        self.frames_drawn += 1
        return True

    def _draw_footprints(self):
        fps = tuple(self.scene._footprints[:MAX_FOOTPRINTS])
        if fps == self._footprints_shown:
            return
        g, s = self._g, self.scene
        thick = s.params.sole_thickness
        for k in range(MAX_FOOTPRINTS):
            node = self.vis[FOOTPRINTS][str(k)]
            if k < len(fps):
                side, xyz, quat = fps[k]
                node.set_object(g.Box([s.sole_length, s.sole_width, thick]),
                                g.MeshLambertMaterial(color=_rgb_int(COLOURS[side]),
                                                      opacity=0.8, transparent=True))
                node.set_transform(pose_matrix((xyz[0], xyz[1], xyz[2] + thick / 2), quat))
                node.set_property("visible", True)
            else:
                node.set_property("visible", False)
        self._footprints_shown = fps

    def follow_camera(self, target_xyz):
        """Aim the browser's camera at ``target_xyz`` from CAMERA_OFFSET (meshcat's camera sits
        in a y-up frame under /Cameras/default)."""
        tf = self._tf
        x, y, z = target_xyz
        self.vis["/Cameras/default"].set_transform(tf.translation_matrix((x, y, z)))
        ox, oy, oz = CAMERA_OFFSET
        # The camera object's own position is given in three.js' y-up frame.
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [ox, oz, -oy])
