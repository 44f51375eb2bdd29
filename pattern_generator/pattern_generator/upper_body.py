"""Named upper-body postures (arm presets, paper section 4.5) and payloads as point masses.

Angles are in radians for the UPPER_BODY_JOINTS of generator.py (arms, fingers, neck); a preset
lists only the joints it moves, the rest stay at the reset pose. A preset may also have a
periodic part (PERIODIC, Figure 10's bottle swing): ``preset_motion(name)`` gives the callable
that ``PatternGenerator.generate(..., upper_body_motion=...)`` adds to the preset's target, a
function of absolute time so that consecutive trajectories continue the same oscillation.
"""

import numpy as np

import h7_description as h7

from .errors import PatternGeneratorError
from .generator import UPPER_BODY_JOINTS, UPPER_COLUMNS
from .multibody_zmp import PointMass

#: Shoulder/elbow pitch: negative raises the arm (forearm) forward (axes +y, arm hanging).
PRESETS = {
    "arms_down": {},
    "arms_forward": {"l_shoulder_pitch": -1.2, "r_shoulder_pitch": -1.2,
                     "l_elbow_pitch": -0.3, "r_elbow_pitch": -0.3},
    "right_hand_raised": {"r_shoulder_pitch": -2.6, "r_elbow_pitch": -0.4},
    "carrying": {"l_shoulder_pitch": -0.6, "r_shoulder_pitch": -0.6,
                 "l_elbow_pitch": -1.0, "r_elbow_pitch": -1.0},
    # The carrying posture with the right arm swinging a bottle (PERIODIC below).
    "shake_bottle": {"l_shoulder_pitch": -0.6, "r_shoulder_pitch": -0.6,
                     "l_elbow_pitch": -1.0, "r_elbow_pitch": -1.0},
}

#: Periodic parts of presets: joint -> (amplitude [rad], frequency [Hz]); the joint moves by
#: amplitude * sin(2 pi frequency t) around the preset's angle, t = absolute (sim) time [s].
PERIODIC = {
    "shake_bottle": {"r_shoulder_pitch": (0.3, 1.0)},
}


class UnknownPreset(PatternGeneratorError):
    """An arm posture name that is not in PRESETS."""


class InvalidPayload(PatternGeneratorError):
    """A payload with a non-finite or out-of-range mass or position, or an unknown link."""


def preset_target(name):
    """(22,) upper-body joint target [rad] of the named preset, clipped to the joint ranges."""
    if name not in PRESETS:
        raise UnknownPreset(f"unknown arm posture {name!r}; known: {sorted(PRESETS)}")
    q = h7.reset_pose_array()
    for joint, value in PRESETS[name].items():
        q[h7.JOINT_NAMES.index(joint)] = value
    lower, upper, _, _ = h7.joint_limit_arrays()
    return np.clip(q, lower, upper)[UPPER_COLUMNS]


def preset_motion(name):
    """The periodic part of the named preset: callable(t (N,) absolute [s]) -> (N, 22) [rad]
    offsets of the UPPER_BODY_JOINTS, or None when the preset is a fixed posture."""
    if name not in PRESETS:
        raise UnknownPreset(f"unknown arm posture {name!r}; known: {sorted(PRESETS)}")
    terms = PERIODIC.get(name)
    if not terms:
        return None
    columns = [(UPPER_BODY_JOINTS.index(j), float(a), float(f)) for j, (a, f) in terms.items()]

    def motion(t):
        t = np.asarray(t, float)
        out = np.zeros((t.size, len(UPPER_BODY_JOINTS)))
        for col, amplitude, frequency in columns:
            out[:, col] = amplitude * np.sin(2.0 * np.pi * frequency * t)
        return out

    return motion


def payload_point_mass(model, link, mass, com, max_mass):
    """PointMass of ``mass`` [kg] at ``com`` (3,) [m] in ``link``'s frame; None when mass is 0."""
    com = np.asarray(com, float)
    if not (np.isfinite(mass) and 0.0 <= mass <= max_mass):
        raise InvalidPayload(f"payload mass must be in [0, {max_mass}] kg, got {mass}")
    if com.shape != (3,) or not np.all(np.isfinite(com)) or np.linalg.norm(com) > 1.0:
        raise InvalidPayload(f"payload position must be 3 finite values within 1 m, got {com}")
    try:
        body = model.body_index(link)
    except KeyError:
        raise InvalidPayload(f"payload link {link!r} is not a link of the H7") from None
    if mass == 0.0:
        return None
    return PointMass(body, com, float(mass))


__all__ = ["PRESETS", "PERIODIC", "UPPER_BODY_JOINTS", "preset_target", "preset_motion",
           "payload_point_mass", "UnknownPreset", "InvalidPayload"]
