"""teleop_joy.py: the paper's joystick mapping, clamps, bad axes, edges, dead-man."""

import math

import pytest

from footprint_planner.errors import InvalidParameter
from footprint_planner.teleop_joy import JoyLimits, JoyMapping, JoyTeleop

N_BUTTONS = 12


def joy(fwd=0.0, side=0.0, twist=0.0, thrust=0.0, pressed=()):
    return [side, fwd, twist, thrust], [1 if i in pressed else 0 for i in range(N_BUTTONS)]


def test_fp_axes_to_velocity():
    t = JoyTeleop()
    out = t.update(*joy(fwd=1.0, side=-1.0, twist=1.0), now=0.0)
    assert out.twist == pytest.approx((0.25, -0.1, 0.3))
    assert t.update(*joy(fwd=-1.0), now=0.1).twist == pytest.approx((-0.1, 0.0, 0.0))
    # the dead zone, rescaled: 0.05 -> 0, 0.525 -> half speed
    assert t.update(*joy(fwd=0.05, twist=-0.525), now=0.2).twist == pytest.approx(
        (0.0, 0.0, -0.15))


def test_fp_bad_axes_are_zero_or_clamped():
    t = JoyTeleop()
    out = t.update([math.nan, 7.0, -math.inf, 0.0], [0] * N_BUTTONS, 0.0)
    assert out.twist == pytest.approx((0.25, 0.0, 0.0))        # 7 clamped to full forward
    assert len(out.warnings) == 2 and "nan" in out.warnings[0]
    out = t.update([0.0, 0.5], [], 0.1)                          # short axes and buttons
    assert out.twist[0] == pytest.approx(0.25 * (0.5 - 0.05) / 0.95)
    assert any("axis 2 missing" in w for w in out.warnings)
    assert any("button" in w for w in out.warnings)


def test_fp_joy_dead_man():
    t = JoyTeleop(limits=JoyLimits(joy_timeout=0.5))
    assert t.twist(0.0) == (0.0, 0.0, 0.0)
    t.update(*joy(fwd=1.0), now=1.0)
    assert t.twist(1.4) == pytest.approx((0.25, 0.0, 0.0))
    assert t.twist(1.51) == (0.0, 0.0, 0.0)


def test_fp_enable_button():
    t = JoyTeleop(JoyMapping(button_enable=0))
    assert t.update(*joy(fwd=1.0), now=0.0).twist == (0.0, 0.0, 0.0)
    assert t.update(*joy(fwd=1.0, pressed=(0,)), now=0.1).twist[0] == pytest.approx(0.25)


def test_fp_thrust_lever_and_buttons_set_torso_posture():
    t = JoyTeleop()
    out = t.update(*joy(thrust=0.5, pressed=(3,)), now=0.0)         # pitch button held
    assert out.torso_posture == pytest.approx((0.0, 0.15, 0.0))
    out = t.update(*joy(thrust=-1.0), now=0.1)                       # released: kept
    assert out.torso_posture is None and t.torso == pytest.approx((0.0, 0.15, 0.0))
    out = t.update(*joy(thrust=-1.0, pressed=(2, 4)), now=0.2)       # roll + yaw
    assert out.torso_posture == pytest.approx((-0.1, 0.15, -0.3))
    out = t.update(*joy(pressed=(5,)), now=0.3)                      # reset
    assert out.torso_posture == (0.0, 0.0, 0.0)


def test_fp_buttons_select_arm_presets_on_press():
    t = JoyTeleop()
    assert t.arm == "arms_down"
    assert t.update(*joy(pressed=(7,)), now=0.0).arm_posture == "arms_forward"
    assert t.update(*joy(pressed=(7,)), now=0.1).arm_posture is None      # held: no repeat
    assert t.update(*joy(pressed=(8,)), now=0.2).arm_posture == "right_hand_raised"
    assert t.update(*joy(pressed=(9,)), now=0.3).arm_posture == "carrying"
    assert t.update(*joy(pressed=(6,)), now=0.4).arm_posture == "arms_down"


def test_fp_two_buttons_change_the_step_cycle_within_limits():
    t = JoyTeleop()
    assert t.update(*joy(pressed=(11,)), now=0.0).step_cycle == pytest.approx(1.1)
    assert t.update(*joy(pressed=(11,)), now=0.1).step_cycle is None       # held
    for k in range(20):
        t.update(*joy(), now=0.2 + k * 0.02)
        t.update(*joy(pressed=(11,)), now=0.21 + k * 0.02)
    assert t.step_cycle == 2.0
    for k in range(30):
        t.update(*joy(), now=1.0 + k * 0.02)
        t.update(*joy(pressed=(10,)), now=1.01 + k * 0.02)
    assert t.step_cycle == 0.7


@pytest.mark.parametrize("cls,kwargs", [(JoyMapping, {"axis_forward": -2}),
                                        (JoyMapping, {"twist_sign": 0.5}),
                                        (JoyLimits, {"deadzone": 1.0}),
                                        (JoyLimits, {"step_cycle": 3.0}),
                                        (JoyLimits, {"joy_timeout": 0.0})])
def test_fp_joy_parameters_rejected(cls, kwargs):
    with pytest.raises(InvalidParameter):
        cls(**kwargs)
