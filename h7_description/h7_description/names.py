"""Names of the H7's joints, links and frames, and how they map to the EusLisp source model.

The source (``data/h7_kinematics.json``, transcribed from ``models/h7-robot.l`` of the EusLisp
model library) uses names such as ``lleg-crotch-y``. The URDF uses ROS-style names: a side prefix
(``l_``/``r_``), the anatomical joint and its axis (``hip_yaw``). ``SOURCE_TO_URDF_JOINT`` and
``SOURCE_TO_URDF_LINK`` give the full mapping; README.md of this package prints it as a table.
"""

SIDES = ("l", "r")

_LEG_JOINTS = {
    "crotch-y": "hip_yaw",
    "crotch-r": "hip_roll",
    "crotch-p": "hip_pitch",
    "knee-p": "knee_pitch",
    "ankle-p": "ankle_pitch",
    "ankle-r": "ankle_roll",
    "toe": "toe_pitch",
}
_LEG_LINKS = {
    "crotch-y": "hip_yaw_link",
    "crotch-r": "hip_roll_link",
    "crotch-p": "thigh_link",
    "knee-p": "shank_link",
    "ankle-p": "ankle_link",
    "ankle-r": "foot_link",
    "toe": "toe_link",
}
_ARM_JOINTS = {
    "shoulder-y": "shoulder_yaw",
    "shoulder-p": "shoulder_pitch",
    "shoulder-r": "shoulder_roll",
    "elbow-p": "elbow_pitch",
    "wrist-y": "wrist_yaw",
    "wrist-r": "wrist_roll",
    "wrist-p": "wrist_pitch",
    "finger1": "finger1",
    "finger2": "finger2",
    "finger3": "finger3",
}
_ARM_LINKS = {
    "shoulder-y": "shoulder_yaw_link",
    "shoulder-p": "shoulder_pitch_link",
    "shoulder-r": "upper_arm_link",
    "elbow-p": "forearm_link",
    "wrist-y": "wrist_yaw_link",
    "wrist-r": "wrist_roll_link",
    "wrist-p": "hand_link",
    "finger1": "finger1_link",
    "finger2": "finger2_link",
    "finger3": "finger3_link",
}


def _build_maps():
    joints = {"head-neck-p": "neck_pitch", "head-neck-y": "neck_yaw"}
    links = {"root": "base_link", "head-neck-p": "neck_link", "head-neck-y": "head_link"}
    for src_side, dst in (("l", "l"), ("r", "r")):
        for src, name in _LEG_JOINTS.items():
            joints[f"{src_side}leg-{src}"] = f"{dst}_{name}"
            links[f"{src_side}leg-{src}"] = f"{dst}_{_LEG_LINKS[src]}"
        for src, name in _ARM_JOINTS.items():
            joints[f"{src_side}arm-{src}"] = f"{dst}_{name}"
            links[f"{src_side}arm-{src}"] = f"{dst}_{_ARM_LINKS[src]}"
    return joints, links


SOURCE_TO_URDF_JOINT, SOURCE_TO_URDF_LINK = _build_maps()

#: Root link of the robot (pelvis and chest are one rigid body on the H7).
BASE_LINK = "base_link"

#: Joint groups in kinematic order (proximal to distal).
LEFT_LEG = tuple(f"l_{n}" for n in _LEG_JOINTS.values())
RIGHT_LEG = tuple(f"r_{n}" for n in _LEG_JOINTS.values())
LEFT_ARM = tuple(f"l_{n}" for n in list(_ARM_JOINTS.values())[:7])
RIGHT_ARM = tuple(f"r_{n}" for n in list(_ARM_JOINTS.values())[:7])
LEFT_FINGERS = ("l_finger1", "l_finger2", "l_finger3")
RIGHT_FINGERS = ("r_finger1", "r_finger2", "r_finger3")
NECK = ("neck_pitch", "neck_yaw")

JOINT_GROUPS = {
    "left_leg": LEFT_LEG,
    "right_leg": RIGHT_LEG,
    "left_arm": LEFT_ARM,
    "right_arm": RIGHT_ARM,
    "neck": NECK,
    "left_fingers": LEFT_FINGERS,
    "right_fingers": RIGHT_FINGERS,
}

#: The 36 actuated joints in the canonical order every package uses for joint arrays:
#: legs, arms, fingers, neck.
JOINT_NAMES = LEFT_LEG + RIGHT_LEG + LEFT_ARM + RIGHT_ARM + LEFT_FINGERS + RIGHT_FINGERS + NECK

#: Leg links per side, hip to toe (the links the self-collision check looks at).
LEG_LINKS = {
    side: tuple(f"{side}_{name}" for name in _LEG_LINKS.values()) for side in SIDES
}

#: Frames without mass fixed to links.
SOLE_FRAMES = {"l": "l_sole", "r": "r_sole"}
ANKLE_FT_FRAMES = {"l": "l_ankle_ft", "r": "r_ankle_ft"}
HAND_FRAMES = {"l": "l_hand", "r": "r_hand"}
IMU_FRAME = "imu_link"
FOOT_LINKS = {"l": "l_foot_link", "r": "r_foot_link"}
TOE_LINKS = {"l": "l_toe_link", "r": "r_toe_link"}
HAND_LINKS = {"l": "l_hand_link", "r": "r_hand_link"}
