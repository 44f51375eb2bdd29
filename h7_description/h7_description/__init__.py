"""The H7 humanoid's description: URDF, joint names and groups, limits, reset pose, loaders.

Every robot constant the other packages use comes from here.
"""

from .attitude import (quaternion_matrix, referenced_base_attitude, tilt_from, tilt_of,
                       yaw_free)
from .loaders import load_pinocchio, load_pybullet
from .model import (
    JointLimit,
    LegGeometry,
    joint_limit_arrays,
    joint_limits,
    leg_geometry,
    reset_pose,
    reset_pose_array,
    robot_config,
    source_model,
)
from .names import (
    ANKLE_FT_FRAMES,
    BASE_LINK,
    FOOT_LINKS,
    HAND_FRAMES,
    HAND_LINKS,
    IMU_FRAME,
    JOINT_GROUPS,
    JOINT_NAMES,
    LEFT_ARM,
    LEFT_FINGERS,
    LEFT_LEG,
    LEG_LINKS,
    NECK,
    RIGHT_ARM,
    RIGHT_FINGERS,
    RIGHT_LEG,
    SOLE_FRAMES,
    SOURCE_TO_URDF_JOINT,
    SOURCE_TO_URDF_LINK,
    TOE_LINKS,
)
from .paths import config_path, data_path, share_dir, urdf_path

__all__ = [
    "ANKLE_FT_FRAMES", "BASE_LINK", "FOOT_LINKS", "HAND_FRAMES", "HAND_LINKS", "IMU_FRAME",
    "JOINT_GROUPS", "JOINT_NAMES", "LEFT_ARM", "LEFT_FINGERS", "LEFT_LEG", "LEG_LINKS", "NECK",
    "RIGHT_ARM", "RIGHT_FINGERS", "RIGHT_LEG", "SOLE_FRAMES", "SOURCE_TO_URDF_JOINT",
    "SOURCE_TO_URDF_LINK", "TOE_LINKS", "JointLimit", "LegGeometry", "config_path", "data_path",
    "joint_limit_arrays", "joint_limits", "leg_geometry", "load_pinocchio", "load_pybullet",
    "reset_pose", "reset_pose_array", "robot_config", "share_dir", "source_model", "urdf_path",
    "quaternion_matrix", "referenced_base_attitude", "tilt_from", "tilt_of", "yaw_free",
]
