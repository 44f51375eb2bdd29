"""Robot constants read from this package's config: joint limits, reset pose, leg geometry.

Every other package takes these from here instead of copying numbers.
"""

import functools
import json
from dataclasses import dataclass

import numpy as np
import yaml

from . import names
from .paths import config_path, data_path


@dataclass(frozen=True)
class JointLimit:
    """Limits of one revolute joint: range [rad], speed [rad/s], torque [N m]."""

    lower: float
    upper: float
    velocity: float
    effort: float


@functools.lru_cache(maxsize=None)
def _yaml(name):
    with open(config_path(name)) as f:
        return yaml.safe_load(f)


@functools.lru_cache(maxsize=None)
def source_model():
    """The transcribed EusLisp model (``data/h7_kinematics.json``) as a dict."""
    with open(data_path("h7_kinematics.json")) as f:
        return json.load(f)


def joint_limits():
    """Dict joint name -> JointLimit for the 36 joints (``config/joint_limits.yaml``)."""
    raw = _yaml("joint_limits.yaml")["joints"]
    return {n: JointLimit(**{k: float(v) for k, v in raw[n].items()}) for n in names.JOINT_NAMES}


def joint_limit_arrays(joint_names=names.JOINT_NAMES):
    """(lower, upper, velocity, effort), each an (n,) array in the order of ``joint_names``."""
    lim = joint_limits()
    return tuple(
        np.array([getattr(lim[n], f) for n in joint_names])
        for f in ("lower", "upper", "velocity", "effort")
    )


def reset_pose():
    """Dict joint name -> angle [rad] of the known reset pose (knees bent, soles flat)."""
    pose = {n: 0.0 for n in names.JOINT_NAMES}
    pose.update({k: float(v) for k, v in _yaml("robot.yaml")["reset_pose"].items()})
    return pose


def reset_pose_array(joint_names=names.JOINT_NAMES):
    """The reset pose as an (n,) array [rad] in the order of ``joint_names``."""
    pose = reset_pose()
    return np.array([pose[n] for n in joint_names])


@dataclass(frozen=True)
class LegGeometry:
    """Leg dimensions of the left leg at the zero pose, in the root frame [m].

    The right leg mirrors ``y``. ``hip`` is the common point of the three hip axes,
    ``thigh`` the vector hip -> knee, ``shank`` knee -> ankle (ankle pitch and roll axes
    intersect there), ``ankle_to_sole`` the vector from the ankle to the sole-centre frame
    (``l_sole``) in the foot frame. The sole rectangle is ``sole_length`` x ``sole_width``,
    centred on the sole frame.
    """

    hip: tuple
    thigh: tuple
    shank: tuple
    ankle_to_sole: tuple
    sole_length: float
    sole_width: float

    @property
    def thigh_length(self):
        return float(np.linalg.norm(self.thigh))

    @property
    def shank_length(self):
        return float(np.linalg.norm(self.shank))

    @property
    def max_hip_to_ankle(self):
        """Hip-to-ankle distance with the knee fully stretched [m]."""
        return self.thigh_length + self.shank_length

    def hip_for(self, side):
        """Hip point of leg ``side`` ('l' or 'r') in the root frame, (3,) [m]."""
        h = np.array(self.hip)
        if side == "r":
            h[1] = -h[1]
        return h


@functools.lru_cache(maxsize=None)
def leg_geometry():
    """The H7's LegGeometry, from the source joint origins and config/robot.yaml."""
    origin = {j["name"]: np.array(j["origin"]) for j in source_model()["joints"]}
    sole = _yaml("robot.yaml")["sole"]
    hip = origin["lleg-crotch-p"]
    knee = origin["lleg-knee-p"]
    ankle = origin["lleg-ankle-r"]
    length = sole["heel_behind_ankle"] + sole["toe_ahead_of_ankle"]
    return LegGeometry(
        hip=tuple(hip),
        thigh=tuple(knee - hip),
        shank=tuple(ankle - knee),
        ankle_to_sole=(
            (sole["toe_ahead_of_ankle"] - sole["heel_behind_ankle"]) / 2,
            0.0,
            -sole["ankle_height"],
        ),
        sole_length=length,
        sole_width=sole["width"],
    )


def robot_config():
    """The whole ``config/robot.yaml`` (reset pose, sole, frames, capsules) as a dict."""
    return _yaml("robot.yaml")
