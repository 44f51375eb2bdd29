"""Sole feedback: the tilt measurement, the integrator law, and its effect in PyBullet."""

import math

import numpy as np
import pybullet as p
import pytest

from h7_sim_bridge.config import SimConfig
from h7_sim_bridge.errors import InvalidConfig
from h7_sim_bridge.model_error import ModelError
from h7_sim_bridge.pybullet_backend import PyBulletBackend
from h7_sim_bridge.sole_feedback import SoleFeedback, SoleFeedbackGains, sole_tilt
from online_balancer import BalancerGains


def _rot(roll=0.0, pitch=0.0, yaw=0.0):
    return np.reshape(p.getMatrixFromQuaternion(p.getQuaternionFromEuler((roll, pitch, yaw))),
                      (3, 3))


@pytest.mark.parametrize("roll,pitch", [(0.0, 0.0), (0.1, 0.0), (0.0, -0.2), (0.05, 0.08)])
def test_sole_tilt_is_pitch_and_roll_whatever_the_yaw(roll, pitch):
    for yaw in (0.0, 1.3, -2.9):
        tilt = sole_tilt(_rot(roll, pitch, yaw))
        # R = Rz Ry Rx: world up in the sole frame is (-sin p, cos p sin r, cos p cos r), so
        # the roll is exact and the pitch is exact when the other angle is 0.
        exact_pitch = math.atan2(math.sin(pitch), math.cos(pitch) * math.cos(roll))
        np.testing.assert_allclose(tilt, [exact_pitch, roll], atol=1e-12)
        assert tilt[0] == pytest.approx(pitch, abs=1e-3)


def test_sole_tilt_is_vectorised_over_feet():
    rots = np.stack([_rot(0.1, 0.0), _rot(0.0, 0.2)])
    np.testing.assert_allclose(sole_tilt(rots), [[0.0, 0.1], [0.2, 0.0]], atol=1e-12)


def test_offset_converges_to_gain_times_leak_times_tilt_beyond_the_deadband():
    g = SoleFeedbackGains(gain=20.0, leak_time=0.5, limit=1.0, deadband=0.001)
    fb = SoleFeedback(g)
    rots = np.stack([_rot(0.01, -0.004), np.eye(3)])
    for _ in range(5000):                      # 5 s at 1 kHz, ten leak time constants
        off = fb.update(rots, 1e-3)
    expected_l = -g.gain * g.leak_time * (np.array([-0.004, 0.01]) - np.sign([-0.004, 0.01])
                                          * g.deadband)
    np.testing.assert_allclose(off[0], expected_l, rtol=1e-3)
    np.testing.assert_array_equal(off[1], 0.0)   # the flat foot gets nothing


def test_tilt_inside_the_deadband_and_bad_measurements_change_nothing():
    fb = SoleFeedback()
    for _ in range(1000):
        fb.update(np.stack([_rot(0.0009, -0.0009)] * 2), 1e-3)
    np.testing.assert_array_equal(fb.offset, 0.0)
    fb.update(np.stack([_rot(0.1)] * 2), 1e-3)
    before = fb.offset.copy()
    fb.update(np.full((2, 3, 3), np.nan), 1e-3)
    np.testing.assert_array_equal(fb.offset, before)


def test_offset_is_limited_and_gain_zero_disables():
    fb = SoleFeedback(SoleFeedbackGains(gain=100.0, limit=0.05))
    for _ in range(3000):
        fb.update(np.stack([_rot(0.3, 0.3)] * 2), 1e-3)
    assert np.all(np.abs(fb.offset) <= 0.05 + 1e-15) and np.all(np.abs(fb.offset) > 0.049)
    off = SoleFeedback(SoleFeedbackGains(gain=0.0))
    off.update(np.stack([_rot(0.3)] * 2), 1e-3)
    np.testing.assert_array_equal(off.offset, 0.0)


@pytest.mark.parametrize("field,value", [("gain", -1.0), ("gain", math.nan),
                                         ("leak_time", 0.0), ("limit", math.inf),
                                         ("deadband", -0.1)])
def test_bad_gains_are_rejected(field, value):
    with pytest.raises(InvalidConfig):
        SoleFeedbackGains(**{field: value})


def _hung_in_the_air(gain, roll=0.08, pitch=0.05, ticks=400, model_error=ModelError()):
    """Sole tilts [rad] (2, 2) after ``ticks`` with the base held tilted in the air."""
    b = PyBulletBackend(SimConfig(balancer=BalancerGains(enabled=False),
                                  sole_feedback=SoleFeedbackGains(gain=gain),
                                  model_error=model_error))
    try:
        b.reset(base_position=(0.0, 0.0, 3.0),
                base_orientation=p.getQuaternionFromEuler((roll, pitch, 0.0)))
        pos, orn = p.getBasePositionAndOrientation(b.robot_id, physicsClientId=b.client_id)
        p.createConstraint(b.robot_id, -1, -1, -1, p.JOINT_FIXED, (0, 0, 0), (0, 0, 0), pos,
                           childFrameOrientation=orn, physicsClientId=b.client_id)
        b.step(ticks)
        rot = np.array([np.reshape(p.getMatrixFromQuaternion(o), (3, 3))
                        for o in b.observe().sole_orientations])
        return sole_tilt(rot), b.sole_feedback_offsets
    finally:
        b.close()


def test_feet_of_a_tilted_body_are_turned_flat_on_both_sides():
    """Both ankles, including the right roll joint whose axis is -x, turn the soles flat."""
    tilt_off, _ = _hung_in_the_air(gain=0.0)
    tilt_on, offsets = _hung_in_the_air(gain=20.0)
    assert np.all(np.abs(tilt_off) > 0.04)               # the soles follow the body
    # Left at the leak's steady state: tilt = offset / (gain * leak_time) + deadband.
    assert np.all(np.abs(tilt_on) < 0.013), tilt_on
    assert np.all(np.abs(tilt_on) < 0.2 * np.abs(tilt_off))
    np.testing.assert_allclose(offsets[0], offsets[1], atol=1e-3)   # mirror-symmetric legs


def test_feet_are_turned_flat_through_a_servo_delay_too():
    """With a servo delay the motor targets are set by the servo-side loop every tick; the sole
    feedback runs there and its offsets go through the delay line."""
    tilt_on, offsets = _hung_in_the_air(gain=20.0, model_error=ModelError(servo_delay=0.01))
    assert np.all(np.abs(tilt_on) < 0.013), tilt_on
    assert np.all(np.abs(offsets) > 0.01)


def test_standing_still_is_untouched():
    """A flat standing robot: the feedback never leaves its deadband (no offset at all)."""
    b = PyBulletBackend()
    try:
        for _ in range(10):
            b.step(200)
            np.testing.assert_array_equal(b.sole_feedback_offsets, 0.0)
    finally:
        b.close()
