"""teleop_keys.py: the teleop_twist_keyboard layout, speed keys, stop keys, dead-man."""

import pytest

from footprint_planner.errors import InvalidParameter
from footprint_planner.teleop_keys import KeyboardSettings, KeyboardTeleop


@pytest.mark.parametrize("key,expected", [
    ("i", (0.1, 0.0, 0.0)), (",", (-0.1, 0.0, 0.0)), ("j", (0.0, 0.0, 0.2)),
    ("l", (0.0, 0.0, -0.2)), ("u", (0.1, 0.0, 0.2)), ("o", (0.1, 0.0, -0.2)),
    ("m", (-0.1, 0.0, -0.2)), (".", (-0.1, 0.0, 0.2)), ("J", (0.0, 0.1, 0.0)),
    ("L", (0.0, -0.1, 0.0)), ("U", (0.1, 0.1, 0.0)), ("O", (0.1, -0.1, 0.0)),
    ("M", (-0.1, 0.1, 0.0)), (">", (-0.1, -0.1, 0.0)), ("<", (-0.1, 0.0, 0.0)),
])
def test_fp_move_keys(key, expected):
    t = KeyboardTeleop()
    t.press(key, 0.0)
    assert t.twist(0.5) == pytest.approx(expected)


@pytest.mark.parametrize("stop", ["k", "K", " ", "?"])
def test_fp_stop_keys(stop):
    t = KeyboardTeleop()
    t.press("u", 0.0)
    t.press(stop, 0.1)
    assert t.twist(0.2) == (0.0, 0.0, 0.0)


def test_fp_speed_keys_scale_and_clamp():
    t = KeyboardTeleop()
    t.press("q", 0.0)
    assert (t.speed, t.turn) == pytest.approx((0.11, 0.22))
    t.press("x", 0.0)
    assert (t.speed, t.turn) == pytest.approx((0.1, 0.22))
    t.press("c", 0.0)
    assert (t.speed, t.turn) == pytest.approx((0.1, 0.2))
    for _ in range(50):
        t.press("q", 0.0)
    assert (t.speed, t.turn) == (0.25, 0.3)        # max_speed, max_turn
    t.press("i", 0.0)
    assert t.twist(0.0) == (0.25, 0.0, 0.0)         # speed keys keep the direction
    for _ in range(100):
        t.press("z", 0.0)
    assert (t.speed, t.turn) == (0.01, 0.02)


def test_fp_keyboard_dead_man():
    t = KeyboardTeleop(KeyboardSettings(key_timeout=0.5))
    assert t.twist(0.0) == (0.0, 0.0, 0.0)          # no key yet
    t.press("i", 10.0)
    assert t.twist(10.5)[0] == pytest.approx(0.1)
    assert t.twist(10.51) == (0.0, 0.0, 0.0)
    assert t.twist(10.52) == (0.0, 0.0, 0.0)        # stays stopped
    t.press("J", 11.0)
    assert t.twist(11.1) == pytest.approx((0.0, 0.1, 0.0))


@pytest.mark.parametrize("kwargs", [{"speed": 0.5}, {"speed_step": 1.0}, {"key_timeout": 0.0},
                                    {"publish_rate": float("nan")}])
def test_fp_keyboard_settings_rejected(kwargs):
    with pytest.raises(InvalidParameter):
        KeyboardSettings(**kwargs)
