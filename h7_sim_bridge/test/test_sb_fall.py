"""Fall criteria."""

import math

import numpy as np
import pytest

from h7_sim_bridge import FallThresholds, InvalidConfig, check_fall

UP = (0, 0, 0, 1.0)


def _tilted(deg):
    a = math.radians(deg) / 2
    return (math.sin(a), 0.0, 0.0, math.cos(a))


def test_standing_is_not_a_fall():
    s = check_fall(0.54, 0.543, UP, ("l_foot_link", "r_toe_link"))
    assert not s.fallen and s.reasons == ()
    assert s.root_drop == pytest.approx(0.003)


def test_root_drop_threshold():
    assert not check_fall(0.543 - 0.149, 0.543, UP).fallen
    s = check_fall(0.543 - 0.151, 0.543, UP)
    assert s.fallen and "below standing height" in s.reasons[0]


def test_tilt_threshold():
    assert not check_fall(0.543, 0.543, _tilted(19.5)).fallen
    assert check_fall(0.543, 0.543, _tilted(20.5)).fallen


def test_other_link_on_ground_is_a_fall():
    s = check_fall(0.543, 0.543, UP, ("l_foot_link", "l_hand_link"))
    assert s.fallen and "l_hand_link" in s.reasons[0]


def test_leg_self_collision_optional():
    pairs = (("l_shank_link", "r_shank_link"),)
    assert not check_fall(0.543, 0.543, UP, (), pairs).fallen
    th = FallThresholds(leg_self_collision_is_fall=True)
    assert check_fall(0.543, 0.543, UP, (), pairs, th).fallen


def test_bad_thresholds_raise():
    with pytest.raises(InvalidConfig, match="-1"):
        FallThresholds(max_root_drop=-1.0)
    with pytest.raises(InvalidConfig, match="nan"):
        FallThresholds(max_tilt=float("nan"))


def _rot_x(deg):
    a = math.radians(deg)
    return np.array([[1.0, 0.0, 0.0], [0.0, math.cos(a), -math.sin(a)],
                     [0.0, math.sin(a), math.cos(a)]])


def test_tilt_from_the_referenced_attitude():
    """A root rolled 25 deg where its references roll it 18 deg (a torso posture) stands; 25
    deg against -5 deg referenced is a fall, reported with both angles."""
    assert check_fall(0.543, 0.543, _tilted(25.0)).fallen
    s = check_fall(0.543, 0.543, _tilted(25.0), reference_attitude=_rot_x(18.0))
    assert not s.fallen
    assert s.tilt == pytest.approx(math.radians(25.0))
    assert s.tilt_error == pytest.approx(math.radians(7.0))
    s = check_fall(0.543, 0.543, _tilted(25.0), reference_attitude=_rot_x(-5.0))
    assert s.fallen and "30.0 deg from its reference (25.0 deg from upright)" in s.reasons[0]
